#pragma once
// What several render tests set up alike: flat ground and the vehicle's pose signals.
#include <utility>
#include <vector>

#include "render/wheel_meshes.hpp"
#include "sim/core/signals.hpp"
#include "sim/terrain/heightmap.hpp"

namespace cabsim::render::fixtures {

// The light utility vehicle's layout (content/vehicles/light_utility_4x4.toml and its
// HMMWV_Pac02Tire.tir): axles at +-1.689 m, track 1.82 m, hard points 0.12 m below the CG, rest
// length 0.396 m, start compression 0.0858 m; tyre radius 0.4699 m, width 0.3175 m, rim 0.20955 m.
inline std::vector<WheelDef> utility_wheels() {
  std::vector<WheelDef> w;
  for (int i = 0; i < 4; ++i) {
    WheelDef d;
    d.ride_compression_m = 0.0858;
    d.center_m = Eigen::Vector3d(i < 2 ? 1.689 : -1.689, i % 2 ? -0.91 : 0.91, -0.12 - 0.396 + 0.0858);
    d.radius_m = 0.4699;
    d.width_m = 0.3175;
    d.rim_radius_m = 0.20955;
    w.push_back(d);
  }
  return w;
}

// Flat ground at z = 0, a 400 m square centred on the origin: 201 x 201 samples 2 m apart (not
// 2^n + 1: drawn as a grid), or 257 x 257 (drawn from the ROAM mesh).
inline terrain::Heightmap flat_ground(int samples = 201) {
  terrain::HeightmapDef def;
  def.cell_m = 400.0 / (samples - 1);
  def.origin_x_m = -200.0;
  def.origin_y_m = -200.0;
  return terrain::Heightmap(samples, samples, std::vector<float>(static_cast<std::size_t>(samples) * samples, 0.0f), def);
}

// What the vehicle and the session own besides the pose, which the scene and its HUD read,
// declared as a session declares them, at rest, in clear weather at noon (the strict signal table
// refuses a reader of a name nobody declares). Writable handles, so tests change them.
struct SceneInputs {
  Signal speed, rpm, gear, buttons, abs, indicator_left, indicator_right, oil_pressure_low, engine_fault;
  Signal visibility, time_of_day;
  explicit SceneInputs(SignalTable& t) {
    speed = t.add_real("vehicle/speed", "m/s");
    rpm = t.add_real("engine/rpm", "rpm");
    gear = t.add("driveline/gear", {.kind = SignalKind::integer});
    buttons = t.add("input/buttons", {.unit = "bits", .kind = SignalKind::integer});
    for (auto [handle, name] : {std::pair{&abs, "brakes/abs_active"}, {&indicator_left, "lamp/indicator_left"},
                                {&indicator_right, "lamp/indicator_right"}, {&oil_pressure_low, "engine/oil_pressure_low"},
                                {&engine_fault, "engine/fault"}})
      *handle = t.add(name, {.unit = "bool", .kind = SignalKind::boolean});
    visibility = t.add("weather/visibility_m", {.unit = "m", .access = SignalAccess::writable, .min = 1.0,
                                                .max = 100000.0, .initial = 20000.0});
    time_of_day = t.add("weather/time_of_day_h", {.unit = "h", .access = SignalAccess::writable, .min = 0.0,
                                                  .max = 24.0, .initial = 12.0});
  }
};

// vehicle/x, y, z, roll, pitch, yaw (s[0..5]); the CG 0.5 m up at the origin, facing east; and
// the scene's other inputs.
struct PoseSignals {
  SignalTable table;
  std::vector<Signal> s;
  SceneInputs scene{table};
  PoseSignals() {
    for (const char* n : {"vehicle/x", "vehicle/y", "vehicle/z", "vehicle/roll", "vehicle/pitch", "vehicle/yaw"})
      s.push_back(table.add_real(n, "m"));
    s[2].set(0.5);
  }
};

}  // namespace cabsim::render::fixtures
