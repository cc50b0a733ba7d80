#version 120
// Gradient sky from the horizon colour to the zenith (sky.vert); below the horizon the fog
// colour. With GRID defined (pattern mode): the horizon (yellow) and lines every 10 degrees of
// azimuth and elevation.
varying vec3 v_dir;
varying vec3 v_sky;
const float PI = 3.14159265;
void main() {
  vec3 c = v_sky;
#ifdef GRID
  vec3 d = normalize(v_dir);
  float elevation = asin(clamp(d.z, -1.0, 1.0));
  float step10 = PI / 18.0;
  float azimuth = atan(d.y, d.x);
  float e = abs(fract(elevation / step10 + 0.5) - 0.5) / max(fwidth(elevation / step10), 1e-6);
  float a = abs(fract(azimuth / step10 + 0.5) - 0.5) / max(fwidth(azimuth / step10), 1e-6);
  if (abs(azimuth) > 3.0) a = 1e3;  // atan's seam behind the eye
  float line = 1.0 - clamp(min(a, e) - 0.5, 0.0, 1.0);
  c = mix(c, vec3(1.0), line * 0.8);
  float h = abs(elevation) / max(fwidth(elevation), 1e-6);
  c = mix(c, vec3(1.0, 0.9, 0.1), 1.0 - clamp(h - 1.0, 0.0, 1.0));
#endif
  gl_FragColor = vec4(c, 1.0);
}
