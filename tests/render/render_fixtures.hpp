#pragma once
// What several render tests set up alike: flat ground and the vehicle's pose signals.
#include <vector>

#include "sim/core/signals.hpp"
#include "sim/terrain/heightmap.hpp"

namespace cabsim::render::fixtures {

// Flat ground at z = 0, a 400 m square centred on the origin: 201 x 201 samples 2 m apart (not
// 2^n + 1: drawn as a grid), or 257 x 257 (drawn from the ROAM mesh).
inline terrain::Heightmap flat_ground(int samples = 201) {
  terrain::HeightmapDef def;
  def.cell_m = 400.0 / (samples - 1);
  def.origin_x_m = -200.0;
  def.origin_y_m = -200.0;
  return terrain::Heightmap(samples, samples, std::vector<float>(static_cast<std::size_t>(samples) * samples, 0.0f), def);
}

// vehicle/x, y, z, roll, pitch, yaw (s[0..5]); the CG 0.5 m up at the origin, facing east.
struct PoseSignals {
  SignalTable table;
  std::vector<Signal> s;
  PoseSignals() {
    for (const char* n : {"vehicle/x", "vehicle/y", "vehicle/z", "vehicle/roll", "vehicle/pitch", "vehicle/yaw"})
      s.push_back(table.add_real(n, "m"));
    s[2].set(0.5);
  }
};

}  // namespace cabsim::render::fixtures
