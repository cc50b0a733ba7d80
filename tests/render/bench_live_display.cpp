// Benchmark, not a test: the default session paced in real time for N seconds, without and with
// the live display drawing on its render thread, in one run; prints one JSON line per run with
// the session's own pacing figures (summary "pacing": how late the real-time loop woke, median,
// p99, max) and the display's frames a second and draw time. The "none" run is repeated at the
// end so that a change of the machine's load during the run shows.
//
//   build/tests/render/bench_live_display [SECONDS]            (offscreen on EGL)
//   xvfb-run -s "-screen 0 1920x1080x24" build/tests/render/bench_live_display [SECONDS]
//                                                              (and the one-window target)
#include <cstdlib>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "calibration/cab.hpp"
#include "render/live_display.hpp"
#include "sim/core/paths.hpp"
#include "sim/terrain/heightmap.hpp"
#include "sim/session/session.hpp"

using namespace cabsim;

namespace {
struct Run {
  std::string name;
  std::optional<render::DisplayTarget> target;
  int nice = 10;
  int realtime_priority = 20;  // the session loop's SCHED_FIFO priority (0: the ordinary scheduler)
};

nlohmann::json run_once(const Run& r, double seconds) {
  session::SessionOptions o;
  o.scenario_file = resolve_content_path("content/scenarios/default.toml");
  o.duration_s = seconds;
  o.fast = false;
  o.realtime_priority = r.realtime_priority;
  session::Session s(o);
  render::LiveDisplayComponent* live = nullptr;
  if (r.target) {
    render::LiveDisplayOptions lo;
    lo.target = *r.target;
    lo.render_nice = r.nice;
    lo.vsync = false;
    lo.deformation = s.terrain().deformation();
    lo.external_step_s = s.manager().clock().external_step_s();
    if (!s.terrain().def().mask_png.empty()) lo.material_colors = terrain::load_rgb_png(s.terrain().def().mask_png);
    const auto& head = s.vehicle().def().chassis.driver_head_m;
    live = &s.manager().add_component<render::LiveDisplayComponent>(
        s.signals(), s.terrain().heightmap(), calibration::load_cab(calibration::default_cab_path()),
        Eigen::Vector3d(head[0], head[1], head[2]), lo);
  }
  const nlohmann::json summary = s.run();
  const double wall = summary.value("wall_time_s", seconds);
  nlohmann::json out = {{"display", r.name}, {"render_nice", r.target ? r.nice : 0},
                        {"realtime_priority", r.realtime_priority}, {"seconds", seconds},
                        {"pacing", summary.contains("pacing") ? summary["pacing"] : nlohmann::json("not reported by this session build")}};
  if (live) {
    out["frames"] = live->frames_drawn();
    out["fps"] = static_cast<double>(live->frames_drawn()) / wall;
    out["frame_ms_mean"] = live->mean_frame_ms();
    out["renderer"] = live->gl_renderer();
  }
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 15.0;
  if (!(seconds > 0.0 && seconds <= 600.0)) {
    std::cerr << "usage: bench_live_display [SECONDS 0..600]\n";
    return 2;
  }
  // Each target with the session loop on the ordinary scheduler and at its real-time priority
  // (the default of a real-time session, where the user may have it).
  const char* display = std::getenv("DISPLAY");
  std::vector<Run> runs;
  for (int priority : {0, 20}) {
    runs.push_back({"none", std::nullopt, 10, priority});
    runs.push_back({"offscreen", render::DisplayTarget::offscreen, 10, priority});
    if (display && *display) runs.push_back({"window", render::DisplayTarget::window, 10, priority});
  }
  runs.push_back({"none", std::nullopt, 10, 0});
  try {
    for (const Run& r : runs) std::cout << run_once(r, seconds).dump() << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "bench_live_display: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
