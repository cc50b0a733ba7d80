#version 120
// Sky dome centred on the eye, axes parallel to the world's: the vertex is the view direction.
varying vec3 v_dir;
void main() {
  v_dir = gl_Vertex.xyz;
  gl_Position = gl_ModelViewProjectionMatrix * gl_Vertex;
}
