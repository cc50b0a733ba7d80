#version 120
// Terrain and bodies: world-space sun light. u_model places the object in the world.
// The light is computed here, per vertex, and interpolated: per pixel (normalize, dot) it cost
// llvmpipe ~2 ms of a 640x360 four-channel frame (31 against 29 ms, with a material mask), and
// on diffuse light over the map's full-resolution vertex normals the difference does not show.
// Back faces are lit as front faces: every body and the terrain cull them. The fog stays per pixel
// (lit.frag): a flat stretch of ground is a few large ROAM triangles, across which it would be
// badly wrong in a thick fog.
uniform mat4 u_model;
uniform vec3 u_sun_dir;       // unit, toward the sun, world frame
uniform float u_ambient;      // sky light (0.35 by day)
uniform float u_sun_light;    // direct sunlight (0.65 by day, 0 with the sun down)
varying vec3 v_world;
varying vec4 v_color;
varying float v_light;
void main() {
  vec4 world = u_model * gl_Vertex;
  v_world = world.xyz;
  vec3 n = normalize(mat3(u_model[0].xyz, u_model[1].xyz, u_model[2].xyz) * gl_Normal);
  v_light = u_ambient + u_sun_light * max(dot(n, u_sun_dir), 0.0);
  v_color = gl_Color;
  gl_Position = gl_ModelViewProjectionMatrix * gl_Vertex;
}
