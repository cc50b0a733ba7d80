#version 120
// The instrument overlay: flat colour in the overlay camera's orthographic frame.
varying vec4 v_color;
void main() {
  v_color = gl_Color;
  gl_Position = gl_ModelViewProjectionMatrix * gl_Vertex;
}
