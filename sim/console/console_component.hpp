#pragma once
// The console's side on the simulation thread: each external step (rate-limited), a copy of every
// signal's value goes to the server by value through its lock-free mailbox. Nothing here waits
// on the network; commands do not pass through here (the server hands them to its CommandSink,
// whose functions are thread-safe), so a paused session, whose components do not run, still
// obeys "resume".
#include <cstdint>

#include "sim/console/console_server.hpp"
#include "sim/core/game_manager.hpp"

namespace cabsim::session {
class ExerciseComponent;
}

namespace cabsim::console {

class ConsoleComponent : public Component {
public:
  // Publishes at most once per min_interval_s of simulation time (default 20 Hz), and once now
  // so that the server has the signal list before the first step.
  ConsoleComponent(const SignalTable& signals, ConsoleServer& server, double min_interval_s = 0.05);
  // The session's exercise, if it runs one (it runs before the console, in kRooms order): each
  // step its new scoring events and messages go to the server as they happen (post_event), not
  // rate-limited, so that none is lost between two snapshots.
  void follow_exercise(const session::ExerciseComponent* exercise) { exercise_ = exercise; }
  void on_external_step(const StepContext& ctx) override;
  // While paused the table does not change but commands do (resume, set): keep publishing,
  // every fifth call (about 20 Hz of wall time).
  void on_paused(const StepContext& ctx) override {
    if (paused_calls_++ % 5 == 0) publish(ctx.step, ctx.time_s);
  }
  // Copies the table and hands it over; call only from the simulation thread.
  void publish(std::int64_t step, double time_s);

private:
  void forward_exercise();

  const SignalTable& signals_;
  const session::ExerciseComponent* exercise_ = nullptr;
  std::size_t events_sent_ = 0, messages_sent_ = 0;
  double penalties_sent_ = 0.0;  // their sum, for each event's score after it
  ConsoleServer& server_;
  double min_interval_s_;
  double last_time_s_ = 0.0;
  bool published_step_ = false;
  std::uint64_t paused_calls_ = 0;
  Snapshot scratch_;
};

}  // namespace cabsim::console
