// Benchmark, not a test (issue 4's figures): an 8x8 carrier's eight wheels pressing ruts into soft
// soil (SoilParams' defaults, the real SCM "soft" parameters of Chrono's scm_soft.json) at 1 kHz while it weaves across new
// ground at 10 m/s for 10 km. Prints JSON: CPU time per tick for the eight wheels (soil model +
// rut edit, as the vehicle does each tick) and the fine layer's memory at the end.
#include <time.h>

#include <cmath>
#include <cstdio>

#include "sim/core/cpu_time.hpp"
#include "sim/terrain/deformation.hpp"
#include "sim/terrain/soil.hpp"

using namespace cabsim::terrain;

namespace {
using cabsim::thread_cpu_s;

struct Result {
  double cpu_us_per_tick = 0, sampled_max_us = 0, memory_mib = 0, refused = 0, mean_rut_depth_m = 0;
  std::size_t tiles = 0;
};

// Drives `distance_m`; with `scheduled`, each wheel presses by its RutSchedule (as the vehicle
// does), else every tick; with `pack`, far tiles are packed once a second (as the session does).
Result drive(const SoilParams& soil, double distance_m, bool scheduled, bool pack = false) {
  DeformationLayer layer({}, [](double, double) { return true; });
  RutSchedule schedule[8];
  double depth_sum = 0.0;
  long depth_samples = 0;
  const double axle_x[4] = {1.9, 0.5, -0.9, -2.3}, half_track = 1.2, speed = 10.0, dt = 0.001;
  const double wheel_load_n = 6000.0 * 9.81 / 8.0;
  const long ticks = static_cast<long>(distance_m / speed / dt);
  double worst_tick_s = 0.0, refused = 0.0;
  const double start = thread_cpu_s();
  for (long k = 0; k < ticks; ++k) {
    const double t0 = (k % 1000 == 0) ? thread_cpu_s() : 0.0;
    // A weave: east along x with a 20 m sideways sine of 200 m wavelength, heading along the path.
    const double s = speed * dt * static_cast<double>(k);
    const double cx = s, cy = 20.0 * std::sin(2 * M_PI * s / 200.0);
    const double heading = std::atan(20.0 * 2 * M_PI / 200.0 * std::cos(2 * M_PI * s / 200.0));
    const double ch = std::cos(heading), sh = std::sin(heading);
    for (int a = 0; a < 4; ++a)
      for (int side = -1; side <= 1; side += 2) {
        double press_dt = dt;
        WheelPatch p;
        p.x = cx + ch * axle_x[a] - sh * side * half_track;
        p.y = cy + sh * axle_x[a] + ch * side * half_track;
        p.heading_rad = heading;
        if (scheduled && !schedule[2 * a + (side + 1) / 2].due(p.x, p.y, dt, layer.settings().cell_m, press_dt)) continue;
        WheelOnSoil on;
        on.radius_m = 0.55;
        on.width_m = 0.35;
        on.load_n = wheel_load_n;
        on.slip = 0.1;
        const SoilContact c = wheel_on_soil(soil, layer.soil_state(p.x, p.y), on);
        p.length_m = std::max(0.05, c.contact_length_m);
        p.width_m = on.width_m;
        p.depth_m = c.depth_m;
        refused += static_cast<double>(layer.press(p, press_dt).refused);
      }
    // The rut under the last wheel a metre behind it: how deep the ruts end up.
    if (k % 997 == 0 && k > 1000) {
      depth_sum += layer.soil_state(cx - ch * 3.3 + sh * half_track, cy - sh * 3.3 - ch * half_track).compacted_depth_m;
      ++depth_samples;
    }
    if (t0 > 0.0) worst_tick_s = std::max(worst_tick_s, thread_cpu_s() - t0);
    // As the session does once a second: tiles beyond 150 m of the vehicle are packed.
    if (pack && k % 1000 == 999) layer.pack_far_from(cx, cy, 150.0);
  }
  Result r;
  r.cpu_us_per_tick = 1e6 * (thread_cpu_s() - start) / static_cast<double>(ticks);
  r.sampled_max_us = 1e6 * worst_tick_s;
  r.tiles = layer.tiles();
  r.memory_mib = static_cast<double>(layer.memory_bytes()) / (1024.0 * 1024.0);
  r.refused = refused;
  r.mean_rut_depth_m = depth_samples ? depth_sum / static_cast<double>(depth_samples) : 0.0;
  return r;
}

void print(const char* name, double distance_m, const Result& r, bool comma) {
  std::printf("  \"%s\": {\"distance_m\": %.0f, \"cpu_us_per_tick_mean\": %.2f, \"cpu_us_per_tick_sampled_max\": %.1f, "
              "\"tiles\": %zu, \"memory_mib\": %.1f, \"refused_cells\": %.0f, \"mean_rut_depth_m\": %.4f}%s\n",
              name, distance_m, r.cpu_us_per_tick, r.sampled_max_us, r.tiles, r.memory_mib, r.refused, r.mean_rut_depth_m,
              comma ? "," : "");
}

}  // namespace

int main(int argc, char** argv) {
  const double distance_m = argc > 1 ? std::atof(argv[1]) : 10000.0;
  const SoilParams soil{};  // the defaults: about Chrono's scm_soft.json
  // Both on the same first kilometre for the cost comparison, then the scheduled one the whole way.
  const double compare_m = std::min(1000.0, distance_m);
  const Result every = drive(soil, compare_m, false), sched_short = drive(soil, compare_m, true);
  const Result full = drive(soil, distance_m, true), packed = drive(soil, distance_m, true, true);
  std::printf("{\"bench\": \"deformation\", \"wheels\": 8, \"speed_mps\": 10, \"goal_us_per_tick\": 20, \"goal_memory_mib\": 64,\n");
  print("press_every_tick", compare_m, every, true);
  print("press_scheduled", compare_m, sched_short, true);
  print("press_scheduled_full", distance_m, full, true);
  print("press_scheduled_full_packed_beyond_150m", distance_m, packed, false);
  std::printf("}\n");
  return 0;
}
