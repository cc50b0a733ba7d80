#version 120
// Sun light (diffuse + ambient), material texture over the terrain extent, optional world grid
// (the calibration pattern), exponential-squared fog toward the horizon colour.
uniform vec3 u_sun_dir;       // unit, toward the sun, world frame
uniform vec3 u_eye;           // eye position, world frame
uniform vec3 u_fog_color;
uniform float u_fog_density;  // 1/m
uniform int u_textured;       // 1: colour from u_material over u_extent
uniform sampler2D u_material;
uniform vec4 u_extent;        // origin x, origin y, size x, size y
uniform int u_grid;           // 1: world-fixed grid lines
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

void main() {
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  vec3 base = v_color.rgb;
  if (u_textured == 1) {
    vec2 uv = (v_world.xy - u_extent.xy) / u_extent.zw;
    base = texture2D(u_material, uv).rgb;
  }
  float light = 0.35 + 0.65 * max(dot(n, u_sun_dir), 0.0);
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
