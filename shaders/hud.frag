#version 120
// Flat colour, alpha blended over the scene (the panel behind the dials is translucent).
varying vec4 v_color;
void main() { gl_FragColor = v_color; }
