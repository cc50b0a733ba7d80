#include "sim/console/console_component.hpp"

#include <atomic>

namespace cabsim::console {

namespace {
// Unique across the components of one process, so that a console that outlives a session (a
// reset, another scenario) sees the next session's table as new even when it is the same size.
std::atomic<std::uint64_t> g_generation{0};
}  // namespace

ConsoleComponent::ConsoleComponent(const SignalTable& signals, ConsoleServer& server, double min_interval_s)
    : signals_(signals), server_(server), min_interval_s_(min_interval_s) {
  publish(-1, 0.0);
}

void ConsoleComponent::on_external_step(const StepContext& ctx) {
  // A small tolerance so that 5 steps of 0.01 s count as 0.05 s despite rounding.
  if (published_step_ && ctx.time_s - last_time_s_ < min_interval_s_ - 1e-9) return;
  publish(ctx.step, ctx.time_s);
}

void ConsoleComponent::publish(std::int64_t step, double time_s) {
  if (!scratch_.catalog || scratch_.catalog->infos.size() != signals_.size())
    scratch_.catalog = SignalCatalog::of(signals_, ++g_generation);  // only when the table grew
  scratch_.step = step < 0 ? 0 : step;
  scratch_.time_s = time_s;
  scratch_.values.resize(signals_.size());
  for (SignalId id = 0; id < signals_.size(); ++id) scratch_.values[id] = signals_.value(id);
  server_.publish(scratch_);
  if (step >= 0) {
    last_time_s_ = time_s;
    published_step_ = true;
  }
}

}  // namespace cabsim::console
