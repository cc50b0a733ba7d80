#pragma once
// A training exercise in a session: the component that evaluates the exercise's events and
// scoring criteria (sim/session/exercise_def.hpp: the file; condition.hpp: the conditions) every
// external step, writes the events' signals, and keeps the score, the scoring events and the
// messages to the trainee. It owns exercise/score, exercise/penalties and exercise/messages
// (the score so far and the counts, for the console and the classroom's station to read live);
// they are declared logged = false, so a session's log has the columns it had before.
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/core/game_manager.hpp"
#include "sim/core/signals.hpp"
#include "sim/session/condition.hpp"
#include "sim/session/exercise_def.hpp"

namespace cabsim::session {

struct ScoringEvent {
  std::int64_t step = 0;  // the external step it happened in
  double t = 0.0, x = 0.0, y = 0.0;
  std::string criterion;
  std::string what;
  double penalty = 0.0;
};
// {"step", "t", "x", "y", "criterion", "what", "penalty"}: the summary's and the recording's form.
nlohmann::json scoring_event_json(const ScoringEvent& e);

struct TraineeMessage {
  double t = 0.0;
  std::string text;
};

using SetSignalFn = std::function<void(const std::string& signal, double value)>;

class ExerciseComponent : public Component {
public:
  // Resolves every name against `signals` (InputError on an unknown one, a read-only target or
  // a value out of range). `set` carries the events' writes (the app passes Session::request_set,
  // so they are applied and recorded at the next step); `stop` ends the session; `out` gets one
  // line per message and penalty ("cabsim: exercise: t=...: ..."), nullptr for none.
  // `object_names`: the scenario's objects (Session::objects().names()), for hit("name") and
  // the collision criterion.
  ExerciseComponent(ExerciseDef def, SignalTable& signals, SetSignalFn set, std::function<void()> stop = {},
                    std::ostream* out = nullptr, std::vector<std::string> object_names = {});
  // Called with each scoring event as it happens (the session writes it into the recording).
  void on_scoring(std::function<void(const ScoringEvent&)> listener) { listener_ = std::move(listener); }
  // The other cabs of a classroom, for gap_to("ahead") (the session's GameManager::remote_vehicles()).
  void set_remote_vehicles(const RemoteVehicles* remotes) { env_.remotes = remotes; }

  void on_external_step(const StepContext& ctx) override;

  double score() const;
  bool completed() const;  // every time_limit goal reached
  bool passed() const { return completed() && score() >= def_.pass_mark; }
  const std::vector<ScoringEvent>& scoring_events() const { return scoring_; }
  const std::vector<TraineeMessage>& messages() const { return messages_; }
  const ExerciseDef& def() const { return def_; }
  // {"title", "score", "start_score", "pass_mark", "passed", "completed", "events": [...],
  //  "messages": [...], "zones": [{"name", "points"}], "routes": [{"name", "points", "width_m",
  //  "closed"}]}: the summary's "exercise" object.
  nlohmann::json result_json() const;

private:
  struct Trigger {
    bool first = true;
    bool latched = false;
    double since = -1.0;
    bool update(bool cond, double t, double hold_s, bool latch_initial);
  };
  bool truth(const Condition& c) const { return eval_condition(c, env_) != 0.0; }
  void say(double t, const std::string& text);
  void penalise(const CriterionDef& c, double t, const std::string& what);
  void bind_collision(CriterionDef& c);
  void declare_signals(SignalTable& signals);

  ExerciseDef def_;
  const SignalTable& signals_;
  SetSignalFn set_;
  std::function<void()> stop_;
  std::ostream* out_;
  SignalId x_id_ = 0, y_id_ = 0;
  Signal score_signal_, penalties_signal_, messages_signal_;
  std::vector<char> in_zone_;
  std::vector<char> on_route_;
  std::vector<double> route_offset_;
  std::vector<std::string> object_names_;
  std::function<void(const ScoringEvent&)> listener_;
  std::int64_t step_ = 0;
  std::vector<std::vector<char>> collided_;  // per criterion, per object: already counted
  EvalEnv env_;
  std::vector<Trigger> event_triggers_;
  std::vector<char> event_done_;
  std::vector<Trigger> criterion_triggers_;
  std::vector<char> goal_reached_;
  std::vector<char> criterion_done_;
  std::vector<ScoringEvent> scoring_;
  std::vector<TraineeMessage> messages_;
};

}  // namespace cabsim::session
