#version 120
// Sky dome centred on the eye, axes parallel to the world's: the vertex is the view direction.
// Drawn after the opaque scene at the far plane (depth 1, z = w), so only the pixels that the
// scene left uncovered pay for it. Its colour is computed per vertex (the dome's stacks are
// spaced so that the gradient is linear between them); per pixel, asin and pow over every pixel
// cost llvmpipe ~9 ms a four-channel frame. GRID (the calibration pattern) draws its lines per
// pixel from v_dir.
uniform vec3 u_zenith;
uniform vec3 u_horizon;
uniform vec3 u_fog_color;
varying vec3 v_dir;
varying vec3 v_sky;
const float PI = 3.14159265;
void main() {
  v_dir = gl_Vertex.xyz;
  vec3 d = normalize(gl_Vertex.xyz);
  float elevation = asin(clamp(d.z, -1.0, 1.0));
  // Below the horizon (and on it) the fog's colour, above a gradient to the zenith.
  v_sky = elevation > 1e-6 ? mix(u_horizon, u_zenith, pow(elevation / (0.5 * PI), 0.6)) : u_fog_color;
  vec4 p = gl_ModelViewProjectionMatrix * gl_Vertex;
  gl_Position = p.xyww;
}
