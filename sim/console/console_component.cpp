#include "sim/console/console_component.hpp"

#include <algorithm>
#include <atomic>

#include "sim/session/exercise.hpp"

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
  forward_exercise();
  // A small tolerance so that 5 steps of 0.01 s count as 0.05 s despite rounding.
  if (published_step_ && ctx.time_s - last_time_s_ < min_interval_s_ - 1e-9) return;
  publish(ctx.step, ctx.time_s);
}

// {"kind": "penalty", "t", "step", "x", "y", "criterion", "what", "penalty", "score"} (the score
// after it) and {"kind": "message", "t", "text"}, in the order they happened.
void ConsoleComponent::forward_exercise() {
  if (!exercise_) return;
  const auto& events = exercise_->scoring_events();
  for (; events_sent_ < events.size(); ++events_sent_) {
    const session::ScoringEvent& e = events[events_sent_];
    penalties_sent_ += e.penalty;
    nlohmann::json j = session::scoring_event_json(e);
    j["kind"] = "penalty";
    j["score"] = std::max(0.0, exercise_->def().start_score - penalties_sent_);
    server_.post_event(std::move(j));
  }
  const auto& messages = exercise_->messages();
  for (; messages_sent_ < messages.size(); ++messages_sent_)
    server_.post_event({{"kind", "message"}, {"t", messages[messages_sent_].t}, {"text", messages[messages_sent_].text}});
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
