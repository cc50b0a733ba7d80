#version 120
// Lit surfaces: the colour, lit by lit.vert's light and fogged. Compiled in variants, by
// defines after the #version line, never by uniform branches: llvmpipe runs both sides of a
// branch on a uniform (measured: 5-15 ms a four-channel frame for the grid and texture branches).
//   MATERIAL  colour from the material image u_material over the terrain extent u_extent
//   DETAIL    the ground's fine detail near the eye (below)
//   GRID      the calibration pattern's world-fixed grid instead of the colour
//   RUT_MASK  the terrain where ruts are drawn: discarded over the rut mesh's cells
//   RUT_SHADE the rut mesh: v_color.a = 0.5 + height change / 0.2 m
uniform vec3 u_eye;           // eye position, world frame
uniform vec3 u_fog_color;
uniform float u_fog_density;  // 1/m
uniform sampler2D u_material; // unit 0
uniform vec4 u_extent;        // origin x, origin y, size x, size y
// Ruts (render/rut_patches.hpp): the terrain skips the cells the fine rut mesh draws instead.
uniform sampler2D u_rut_mask; // unit 1, over the window u_rut_window: origin x, y, side (m)
uniform vec4 u_rut_window;
varying vec3 v_world;
varying vec4 v_color;
varying float v_light;

#ifdef GRID
float grid_line(vec2 p, float spacing, float width_px) {
  vec2 c = p / spacing;
  vec2 fw = max(fwidth(c), vec2(1e-6));
  vec2 d = abs(fract(c - 0.5) - 0.5) / fw;
  // Lines closer than a few pixels apart (far off) fade out instead of aliasing into a moire.
  float fade = clamp(1.5 - 4.0 * max(fw.x, fw.y), 0.0, 1.0);
  return fade * (1.0 - clamp(min(d.x, d.y) - 0.5 * width_px + 0.5, 0.0, 1.0));
}

vec3 grid_colour() {
  vec3 c = vec3(0.18, 0.18, 0.20);
  c = mix(c, vec3(0.75), grid_line(v_world.xy, 1.0, 1.0));
  c = mix(c, vec3(1.0), grid_line(v_world.xy, 10.0, 2.5));
  vec2 axis = abs(v_world.xy) / max(fwidth(v_world.xy), vec2(1e-6));
  c = mix(c, vec3(1.0, 0.1, 0.1), 1.0 - clamp(axis.y - 1.5, 0.0, 1.0));  // x axis (y = 0)
  c = mix(c, vec3(0.1, 1.0, 0.1), 1.0 - clamp(axis.x - 1.5, 0.0, 1.0));  // y axis (x = 0)
  return c;
}
#endif

#ifdef DETAIL
// The ground's detail close to the eye: value noise in two octaves (12 cm and 1 m cells, world
// fixed) brightening and darkening the colour, by how much depending on the material. Computed,
// not sampled: on llvmpipe a texture fetch costs ~9 ms a four-channel frame, this ~4 ms
// (rejected: a tiling RGBA pattern texture and a weight texture over the mask). Both octaves fade
// out with distance (lit.vert) before they would alias at the ground's grazing angle.
// Hash without sine (after Dave Hoskins' hash12): exact enough in fp32 over a few km of map.
float hash12(vec2 p) {
  vec3 p3 = fract(vec3(p.xyx) * 0.1031);
  p3 += dot(p3, p3.yzx + 33.33);
  return fract((p3.x + p3.y) * p3.z);
}
float value_noise(vec2 p) {
  vec2 i = floor(p);
  vec2 f = p - i;
  vec2 u = f * f * (3.0 - 2.0 * f);
  return mix(mix(hash12(i), hash12(i + vec2(1.0, 0.0)), u.x), mix(hash12(i + vec2(0.0, 1.0)), hash12(i + vec2(1.0, 1.0)), u.x), u.y);
}
// Amplitudes (fine, coarse) by the material's colour in the mask (the renderer is handed colours,
// not surface names): grey is asphalt (fine grain; faint on bright paint or concrete), green is
// grass (blades and tufts), the earth colours gravel and sand (light: coarse grain) or mud (dark:
// clods). Smooth in the colour, so that the mask's filtering blends them at a border.
vec2 detail_amplitude(vec3 c) {
  float hi = max(c.r, max(c.g, c.b)), lo = min(c.r, min(c.g, c.b));
  float grey = 1.0 - smoothstep(0.12, 0.25, (hi - lo) / max(hi, 1e-3));
  float green = smoothstep(0.0, 0.06, c.g - max(c.r, c.b));
  float dark = 1.0 - smoothstep(0.45, 0.6, hi);
  vec2 asphalt = mix(vec2(0.30, 0.06), vec2(0.08, 0.0), smoothstep(0.75, 0.9, hi));
  vec2 earth = mix(vec2(0.45, 0.12), vec2(0.12, 0.45), dark);
  return mix(mix(earth, vec2(0.30, 0.25), green), asphalt, grey);
}
vec3 detail(vec3 base, float r2) {
#ifdef MATERIAL
  vec2 a = detail_amplitude(base);
#else
  vec2 a = vec2(0.30, 0.25);  // the ground coloured by height: grass
#endif
  // All of the fine octave to 6 m, none from 12 m; the coarse one to 20 m and 40 m: farther, the
  // grazing ground would alias them.
  a *= clamp(vec2((144.0 - r2) / 108.0, (1600.0 - r2) / 1200.0), 0.0, 1.0);
  // The fine lattice turned by 37 degrees, so that neither octave's cells line up with the other's.
  const mat2 turn = mat2(0.8, 0.6, -0.6, 0.8);
  float fine = value_noise(turn * v_world.xy * (1.0 / 0.12)) - 0.5, coarse = value_noise(v_world.xy) - 0.5;
  return base * (1.0 + a.x * fine + a.y * coarse);
}
#endif

#ifdef RUT_SHADE
// Rut ground: darker the deeper it was pressed (compacted, smeared soil), with a grain of the
// layer's 5 cm cells where it was pressed; the raised berm a little lighter (loosened soil).
vec3 rut_shade(vec3 base) {
  float dz = (v_color.a - 0.5) * 0.2;
  float depth = max(-dz, 0.0);
  float pressed = clamp(depth / 0.01, 0.0, 1.0);
  float grain = fract(sin(dot(floor(v_world.xy / 0.05), vec2(12.9898, 78.233))) * 43758.5453);
  float shade = 1.0 - 0.35 * clamp(depth / 0.08, 0.0, 1.0) - pressed * (0.10 + 0.10 * grain);
  return base * shade * (1.0 + 0.12 * clamp(dz / 0.03, 0.0, 1.0));
}
#endif

void main() {
#ifdef RUT_MASK
  // Only in the terrain's program while ruts are drawn: a shader that can discard loses the
  // early depth test (llvmpipe measured 10-15 ms a four-channel frame slower with it always in).
  vec2 m = (v_world.xy - u_rut_window.xy) / u_rut_window.z;
  if (m.x >= 0.0 && m.y >= 0.0 && m.x < 1.0 && m.y < 1.0 && texture2D(u_rut_mask, m).r > 0.5) discard;
#endif
#ifdef MATERIAL
  vec3 base = texture2D(u_material, (v_world.xy - u_extent.xy) / u_extent.zw).rgb;
#else
  vec3 base = v_color.rgb;
#endif
  vec3 to_eye = v_world - u_eye;
  float r2 = dot(to_eye, to_eye);  // squared distance (m^2): no square root per pixel
#ifdef DETAIL
  base = detail(base, r2);
#endif
#ifdef RUT_SHADE
  base = rut_shade(base);
#endif
#ifdef GRID
  vec3 c = grid_colour();
#else
  vec3 c = base * v_light;
#endif
  // Exponential-squared fog: exp(-(density d)^2).
  float f = exp(-r2 * u_fog_density * u_fog_density);
  gl_FragColor = vec4(mix(u_fog_color, c, clamp(f, 0.0, 1.0)), 1.0);
}
