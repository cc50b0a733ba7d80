// Figures of the foundation, printed as JSON in one run (a benchmark, not a test):
//   manager_tick_ns          the game manager's own cost per internal tick with 100 game actors
//                            and 10 components (actors and components do almost nothing, so what
//                            is measured is dispatch and the clock);
//   default_session_realtime_factor   the default scenario headless with --fast, logging on.
// Usage: bench_core [--session-seconds S]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "sim/core/game_manager.hpp"
#include "sim/session/session.hpp"

using namespace cabsim;

namespace {
class CountingActor final : public GameActor {
public:
  explicit CountingActor(int i) : GameActor("actor" + std::to_string(i)) {}
  void synchronize(const TickContext& ctx) override { sum_ += static_cast<double>(ctx.tick & 1); }
  void advance(const TickContext& ctx) override { sum_ += ctx.dt_s; }
  double sum_ = 0.0;
};

class StepComponent final : public Component {
public:
  void on_external_step(const StepContext& ctx) override { steps_ += ctx.step; }
  long steps_ = 0;
};

double manager_tick_ns() {
  GameManager gm;
  for (int i = 0; i < 100; ++i) gm.add_game_actor<CountingActor>(i);
  for (int i = 0; i < 10; ++i) gm.add_component<StepComponent>();
  constexpr int kSteps = 20000;  // 200 000 ticks
  for (int i = 0; i < 100; ++i) gm.step_external();  // warm up
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < kSteps; ++i) gm.step_external();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return s * 1e9 / (kSteps * gm.clock().ticks_per_step());
}
}  // namespace

int main(int argc, char** argv) {
  double session_s = 120.0;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--session-seconds") == 0) session_s = std::atof(argv[i + 1]);
  const double tick_ns = manager_tick_ns();

  session::SessionOptions o;
  o.duration_s = session_s;
  o.fast = true;
  o.quiet = true;
  o.log_csv = std::filesystem::temp_directory_path() / "cabsim_bench_core_log.csv";
  o.record_file = std::filesystem::temp_directory_path() / "cabsim_bench_core.cbrec";
  session::Session s(o);
  const nlohmann::json summary = s.run();

  const nlohmann::json out = {{"manager_tick_ns", tick_ns},
                              {"manager_actors", 100},
                              {"manager_components", 10},
                              {"default_session_sim_s", summary["sim_time_s"]},
                              {"default_session_wall_s", summary["wall_time_s"]},
                              {"default_session_realtime_factor", summary["realtime_factor"]}};
  std::printf("%s\n", out.dump(2).c_str());
  return 0;
}
