#version 120
// Terrain and bodies: world-space lighting and fog. u_model places the object in the world.
uniform mat4 u_model;
varying vec3 v_world;
varying vec3 v_normal;
varying vec4 v_color;
void main() {
  vec4 world = u_model * gl_Vertex;
  v_world = world.xyz;
  v_normal = mat3(u_model[0].xyz, u_model[1].xyz, u_model[2].xyz) * gl_Normal;
  v_color = gl_Color;
  gl_Position = gl_ModelViewProjectionMatrix * gl_Vertex;
}
