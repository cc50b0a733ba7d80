#version 120
// Sun light (diffuse + ambient), material texture over the terrain extent, optional world grid
// (the calibration pattern), exponential-squared fog toward the horizon colour.
uniform vec3 u_sun_dir;       // unit, toward the sun, world frame
uniform float u_ambient;      // sky light (0.35 by day)
uniform float u_sun_light;    // direct sunlight (0.65 by day, 0 with the sun down)
uniform vec3 u_eye;           // eye position, world frame
uniform vec3 u_fog_color;
uniform float u_fog_density;  // 1/m
uniform int u_textured;       // 1: colour from u_material over u_extent
uniform sampler2D u_material;
uniform vec4 u_extent;        // origin x, origin y, size x, size y
uniform int u_grid;           // 1: world-fixed grid lines
// Ruts (render/rut_patches.hpp): the terrain skips the cells the fine rut mesh draws instead
// (compiled with RUT_MASK defined for that). Variants, not uniform branches: llvmpipe pays
// for a branch's presence (measured: 5-15 ms a four-channel frame).
uniform int u_rut_masked;     // 1: the terrain, discarded where u_rut_mask is set
uniform sampler2D u_rut_mask; // over the window u_rut_window: origin x, y, side (m)
uniform vec4 u_rut_window;
// The rut mesh's program has RUT_SHADE defined: v_color.a = 0.5 + height change / 0.2 m.
varying vec3 v_world;
varying vec3 v_normal;
varying vec4 v_color;

float grid_line(vec2 p, float spacing, float width_px) {
  vec2 c = p / spacing;
  vec2 fw = max(fwidth(c), vec2(1e-6));
  vec2 d = abs(fract(c - 0.5) - 0.5) / fw;
  // Lines closer than a few pixels apart (far off) fade out instead of aliasing into a moire.
  float fade = clamp(1.5 - 4.0 * max(fw.x, fw.y), 0.0, 1.0);
  return fade * (1.0 - clamp(min(d.x, d.y) - 0.5 * width_px + 0.5, 0.0, 1.0));
}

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
  if (u_rut_masked == 1) {
    vec2 m = (v_world.xy - u_rut_window.xy) / u_rut_window.z;
    if (m.x >= 0.0 && m.y >= 0.0 && m.x < 1.0 && m.y < 1.0 && texture2D(u_rut_mask, m).r > 0.5) discard;
  }
#endif
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  vec3 base = v_color.rgb;
  if (u_textured == 1) {
    vec2 uv = (v_world.xy - u_extent.xy) / u_extent.zw;
    base = texture2D(u_material, uv).rgb;
  }
#ifdef RUT_SHADE
  base = rut_shade(base);
#endif
  float light = u_ambient + u_sun_light * max(dot(n, u_sun_dir), 0.0);
  vec3 c = base * light;
  if (u_grid == 1) {
    c = vec3(0.18, 0.18, 0.20);
    c = mix(c, vec3(0.75), grid_line(v_world.xy, 1.0, 1.0));
    c = mix(c, vec3(1.0), grid_line(v_world.xy, 10.0, 2.5));
    vec2 axis = abs(v_world.xy) / max(fwidth(v_world.xy), vec2(1e-6));
    c = mix(c, vec3(1.0, 0.1, 0.1), 1.0 - clamp(axis.y - 1.5, 0.0, 1.0));  // x axis (y = 0)
    c = mix(c, vec3(0.1, 1.0, 0.1), 1.0 - clamp(axis.x - 1.5, 0.0, 1.0));  // y axis (x = 0)
  }
  float d = length(v_world - u_eye) * u_fog_density;
  float f = exp(-d * d);
  gl_FragColor = vec4(mix(u_fog_color, c, clamp(f, 0.0, 1.0)), 1.0);
}
