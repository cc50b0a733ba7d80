#include "sim/session/exercise.hpp"

#include <algorithm>
#include <cstdio>
#include <ostream>

#include "sim/core/error.hpp"
#include "sim/core/error_text.hpp"

namespace cabsim::session {

bool ExerciseComponent::Trigger::update(bool cond, double t, double hold_s, bool latch_initial) {
  const bool was_first = first;
  first = false;
  if (!cond) {
    latched = false;
    since = -1.0;
    return false;
  }
  if (was_first && latch_initial) latched = true;
  if (latched) return false;
  if (since < 0.0) since = t;
  if (t - since + 1e-9 >= hold_s) {
    latched = true;
    return true;
  }
  return false;
}

nlohmann::json scoring_event_json(const ScoringEvent& e) {
  return {{"step", e.step}, {"t", e.t},           {"x", e.x},          {"y", e.y},
          {"criterion", e.criterion}, {"what", e.what}, {"penalty", e.penalty}};
}

void ExerciseComponent::bind_collision(CriterionDef& c) {
  const std::vector<std::string>& wanted = c.objects.empty() ? object_names_ : c.objects;
  for (const std::string& name : wanted) {
    const auto it = std::find(object_names_.begin(), object_names_.end(), name);
    if (it == object_names_.end()) {
      throw InputError(def_.file, 0, 0, "collision: the scenario has no object '" + name + "'" +
                                             did_you_mean(name, object_names_));
    }
    c.hit_ids.push_back(signals_.resolve("object/" + std::to_string(it - object_names_.begin()) + "/hit"));
    c.hit_names.push_back(name);
  }
}

ExerciseComponent::ExerciseComponent(ExerciseDef def, SignalTable& signals, SetSignalFn set,
                                     std::function<void()> stop, std::ostream* out,
                                     std::vector<std::string> object_names)
    : def_(std::move(def)), signals_(signals), set_(std::move(set)), stop_(std::move(stop)), out_(out),
      object_names_(std::move(object_names)) {
  x_id_ = signals_.resolve("vehicle/x");
  y_id_ = signals_.resolve("vehicle/y");
  for (EventDef& e : def_.events) {
    bind_condition(e.when, signals_, object_names_);
    for (const SetAction& a : e.sets) {
      const auto id = signals_.find(a.signal);
      if (!id) {
        throw InputError(def_.file, a.pos.line, a.pos.column,
                         "set: unknown signal '" + a.signal + "'" + did_you_mean(a.signal, signals_.names()));
      }
      const SignalInfo& info = signals_.info(*id);
      if (info.access != SignalAccess::writable)
        throw InputError(def_.file, a.pos.line, a.pos.column, "set: signal '" + a.signal + "' is read-only");
      if (a.value < info.min || a.value > info.max)
        throw InputError(def_.file, a.pos.line, a.pos.column,
                         "set: value " + number_text(a.value) + " for '" + a.signal + "' is out of range [" +
                             number_text(info.min) + ", " + number_text(info.max) + "]");
    }
  }
  collided_.resize(def_.criteria.size());
  for (std::size_t i = 0; i < def_.criteria.size(); ++i) {
    CriterionDef& c = def_.criteria[i];
    if (c.kind == CriterionKind::time_limit) bind_condition(c.goal, signals_, object_names_);
    else if (c.kind == CriterionKind::collision) bind_collision(c);
    else bind_condition(c.when, signals_, object_names_);
    collided_[i].assign(c.hit_ids.size(), 0);
  }
  in_zone_.assign(def_.zones.size(), 0);
  on_route_.assign(def_.routes.size(), 0);
  route_offset_.assign(def_.routes.size(), 0.0);
  env_ = EvalEnv{&signals_, 0.0, &in_zone_, &on_route_, &route_offset_};
  event_triggers_.resize(def_.events.size());
  event_done_.assign(def_.events.size(), 0);
  criterion_triggers_.resize(def_.criteria.size());
  goal_reached_.assign(def_.criteria.size(), 0);
  criterion_done_.assign(def_.criteria.size(), 0);
  declare_signals(signals);
}

// Declared last, when every name above has resolved: a file that does not bind declares nothing.
void ExerciseComponent::declare_signals(SignalTable& signals) {
  score_signal_ = signals.add("exercise/score", {.min = 0.0, .initial = score(),
                                                 .description = "the exercise's score so far (its start score less the penalties, not below 0)",
                                                 .logged = false});
  penalties_signal_ = signals.add("exercise/penalties", {.unit = "count", .kind = SignalKind::integer, .min = 0.0,
                                                         .description = "scoring events (penalties) so far", .logged = false});
  messages_signal_ = signals.add("exercise/messages", {.unit = "count", .kind = SignalKind::integer, .min = 0.0,
                                                       .description = "messages to the trainee so far", .logged = false});
}

void ExerciseComponent::say(double t, const std::string& text) {
  if (!out_) return;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", t);
  *out_ << "cabsim: exercise: t=" << buf << ": " << text << "\n";
}

void ExerciseComponent::penalise(const CriterionDef& c, double t, const std::string& what) {
  ScoringEvent e;
  e.step = step_;
  e.t = t;
  e.x = signals_.value(x_id_);
  e.y = signals_.value(y_id_);
  e.criterion = criterion_name(c.kind);
  e.what = what;
  e.penalty = c.penalty;
  scoring_.push_back(e);
  say(t, "penalty " + number_text(c.penalty) + ": " + what);
  score_signal_.set(score());
  penalties_signal_.set(static_cast<double>(scoring_.size()));
  if (listener_) listener_(e);
}

void ExerciseComponent::on_external_step(const StepContext& ctx) {
  const double t = ctx.time_s;
  step_ = ctx.step;
  env_.t = t;
  const double x = signals_.value(x_id_), y = signals_.value(y_id_);
  for (std::size_t z = 0; z < def_.zones.size(); ++z) in_zone_[z] = point_in_polygon(def_.zones[z].points, x, y) ? 1 : 0;
  for (std::size_t r = 0; r < def_.routes.size(); ++r) {
    const RoutePlace place = route_place(def_.routes[r], x, y);
    route_offset_[r] = place.offset_m;
    on_route_[r] = place.distance_m <= 0.5 * def_.routes[r].width_m ? 1 : 0;
  }

  for (std::size_t i = 0; i < def_.events.size(); ++i) {
    const EventDef& e = def_.events[i];
    if (event_done_[i]) continue;
    if (!event_triggers_[i].update(truth(e.when), t, e.hold_s, false)) continue;
    if (!e.repeat) event_done_[i] = 1;
    if (!e.message.empty()) {
      messages_.push_back({t, e.message});
      messages_signal_.set(static_cast<double>(messages_.size()));
      say(t, e.message);
    }
    if (set_)
      for (const SetAction& a : e.sets) set_(a.signal, a.value);
    if (e.stop && stop_) stop_();
  }

  for (std::size_t i = 0; i < def_.criteria.size(); ++i) {
    const CriterionDef& c = def_.criteria[i];
    if (criterion_done_[i]) continue;
    if (c.kind == CriterionKind::time_limit) {
      if (goal_reached_[i]) continue;
      if (truth(c.goal)) {
        goal_reached_[i] = 1;
        continue;
      }
      if (t + 1e-9 >= c.limit_s) {
        criterion_done_[i] = 1;
        penalise(c, t, c.what);
      }
      continue;
    }
    if (c.kind == CriterionKind::collision) {  // each object counts once, when first hit
      for (std::size_t k = 0; k < c.hit_ids.size(); ++k) {
        if (collided_[i][k] || signals_.value(c.hit_ids[k]) == 0.0) continue;
        collided_[i][k] = 1;
        penalise(c, t, c.what + " " + c.hit_names[k]);
      }
      continue;
    }
    if (criterion_triggers_[i].update(truth(c.when), t, c.hold_s, c.latch_initial)) {
      penalise(c, t, c.what);
      if (c.once) criterion_done_[i] = 1;
    }
  }
}

double ExerciseComponent::score() const {
  double s = def_.start_score;
  for (const ScoringEvent& e : scoring_) s -= e.penalty;
  return s < 0.0 ? 0.0 : s;
}

bool ExerciseComponent::completed() const {
  for (std::size_t i = 0; i < def_.criteria.size(); ++i)
    if (def_.criteria[i].kind == CriterionKind::time_limit && !goal_reached_[i]) return false;
  return true;
}

nlohmann::json ExerciseComponent::result_json() const {
  nlohmann::json events = nlohmann::json::array();
  for (const ScoringEvent& e : scoring_) events.push_back(scoring_event_json(e));
  nlohmann::json messages = nlohmann::json::array();
  for (const TraineeMessage& m : messages_) messages.push_back({{"t", m.t}, {"text", m.text}});
  nlohmann::json zones = nlohmann::json::array();
  for (const ZoneDef& z : def_.zones) zones.push_back({{"name", z.name}, {"points", z.points}});
  nlohmann::json routes = nlohmann::json::array();
  for (const RouteDef& r : def_.routes)
    routes.push_back({{"name", r.name}, {"points", r.points}, {"width_m", r.width_m}, {"closed", r.closed}});
  return {{"title", def_.title},         {"file", def_.file},           {"score", score()},
          {"start_score", def_.start_score}, {"pass_mark", def_.pass_mark}, {"passed", passed()},
          {"completed", completed()},    {"events", events},            {"messages", messages},
          {"zones", zones},              {"routes", routes}};
}

}  // namespace cabsim::session
