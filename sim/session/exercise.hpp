#pragma once
// Training exercises: zones, scripted events and scoring criteria over the signal table.
//
// An exercise file (content/exercises/*.toml) names the scenario it runs on and adds:
//   [exercise]  title, pass_mark, start_score
//   [[zone]]    name, points = [[x, y], ...]            (a polygon on the map, metres)
//   [[route]]   name, width_m, points = [[x, y], ...], closed   (a polyline with a width: a lane)
//   [[event]]   when = "CONDITION", repeat, hold_s, message, set = { "sig/name" = value }, stop
//   [[score]]   kind = speed_limit | time_limit | harsh_braking | harsh_acceleration | stall |
//               rollback | stuck | lane_departure | collision | condition, penalty, and the
//               kind's parameters
// The same sections may also sit in a scenario file (load_exercise_def(doc, false)) once the
// scenario loader lets them through.
//
// A condition is a small expression language, parsed once when the file loads:
//   numbers, signal names (lower snake case with '/'), t (session time, s), true, false,
//   in_zone("name") (vehicle/x, vehicle/y inside the zone's polygon),
//   on_route("name") (1 while the vehicle's reference point is within half the route's width of
//   its line), route_offset("name") (signed distance from the route's line, m, + to the left of
//   its direction), hit("name") (1 once the vehicle's body has touched the scenario's object of
//   that name; see scenario_objects.hpp), hit() (1 once it has touched any), unary '-',
//   < <= > >= == != (not chained), not, and, or (loosest), parentheses.
// Precedence, tightest first: unary '-', comparison, not, and, or.
// Syntax errors, unknown zones and routes are refused when the file loads; signal and object
// names are resolved
// against the session's SignalTable when the component is built (both as InputError with
// file:line:col, an unknown signal naming the nearest known one). Evaluation per external step
// reads values by SignalId: no string lookups after construction.
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/core/config.hpp"
#include "sim/core/game_manager.hpp"
#include "sim/core/signals.hpp"

namespace cabsim::session {

struct SourcePos {
  int line = 0;
  int column = 0;
};

struct ConditionNode {
  enum class Kind : std::uint8_t {
    number, signal, time, in_zone, on_route, route_offset, hit, neg, not_, and_, or_, lt, le, gt, ge, eq, ne
  };
  Kind kind = Kind::number;
  double number = 0.0;
  std::string name;  // signal name (resolved to `id` by bind_condition)
  SignalId id = 0;
  int zone = -1;     // index into the exercise's zones or routes
  int a = -1, b = -1;
  int offset = 0;    // in the condition text, for error positions
};

struct Condition {
  std::string text;
  std::string file;
  SourcePos pos;  // of the text's first character in the file
  std::vector<ConditionNode> nodes;
  int root = -1;
  bool bound = false;
};

// Parses `text`; throws InputError at file:line:(column + offset) on a syntax error or a zone
// (route) not in `zone_names` (`route_names`).
Condition parse_condition(std::string_view text, const std::string& file, SourcePos pos,
                          const std::vector<std::string>& zone_names,
                          const std::vector<std::string>& route_names = {});
// Resolves the condition's signal and object names (`object_names`: the scenario's objects, in
// the order of their object/N/ signals); an unknown one throws InputError at its position.
void bind_condition(Condition& c, const SignalTable& signals, const std::vector<std::string>& object_names = {});

struct EvalEnv {
  const SignalTable* signals = nullptr;
  double t = 0.0;
  const std::vector<char>* in_zone = nullptr;  // per zone, this step
  const std::vector<char>* on_route = nullptr;       // per route, this step
  const std::vector<double>* route_offset = nullptr;  // per route, this step
};
// A bound condition's value (comparisons and logic give 1 or 0; truth is != 0).
double eval_condition(const Condition& c, const EvalEnv& env);

struct ZoneDef {
  std::string name;
  std::vector<std::array<double, 2>> points;
};
// Even-odd rule; a point on the boundary may fall either way.
bool point_in_polygon(const std::vector<std::array<double, 2>>& polygon, double x, double y);

struct RouteDef {
  std::string name;
  std::vector<std::array<double, 2>> points;
  double width_m = 3.5;
  bool closed = false;  // the last point joins the first
};
struct RoutePlace {
  double offset_m = 0.0;    // signed distance from the nearest point of the line, + to the left
  double distance_m = 0.0;  // unsigned distance (past an open route's end: to the end point)
};
RoutePlace route_place(const RouteDef& route, double x, double y);

struct SetAction {
  std::string signal;
  double value = 0.0;
  SourcePos pos;
};

struct EventDef {
  std::string name;
  Condition when;
  bool repeat = false;  // false: once; true: each time the condition becomes true
  double hold_s = 0.0;  // the condition must hold this long before the event fires
  std::string message;  // to the trainee
  std::vector<SetAction> sets;
  bool stop = false;  // end the session
};

enum class CriterionKind : std::uint8_t {
  speed_limit, time_limit, harsh_braking, harsh_acceleration, stall, rollback, stuck, lane_departure, collision,
  condition
};
const char* criterion_name(CriterionKind k);

struct CriterionDef {
  CriterionKind kind = CriterionKind::condition;
  std::string what;     // the text of each scoring event
  double penalty = 0.0;
  double hold_s = 0.0;
  bool latch_initial = false;  // a condition already true at the first step does not count
  bool once = false;           // at most one penalty
  Condition when;              // fires a penalty on becoming true (after hold_s)
  double limit_s = 0.0;        // time_limit: the goal must be reached by then
  Condition goal;              // time_limit
  std::vector<std::string> objects;  // collision: the objects it counts (empty: all)
  std::vector<SignalId> hit_ids;     // collision: their object/N/hit, bound by the component
  std::vector<std::string> hit_names;
};

struct ExerciseDef {
  std::string file;
  std::string title;
  std::filesystem::path scenario_file;  // standalone files only
  double start_score = 100.0;
  double pass_mark = 70.0;
  std::vector<ZoneDef> zones;
  std::vector<RouteDef> routes;
  std::vector<EventDef> events;
  std::vector<CriterionDef> criteria;
};

// Reads the exercise sections. `standalone`: the file is an exercise file (it names its
// `scenario` and every other key is refused); otherwise the sections are read from a scenario
// file whose own loader checks the rest.
ExerciseDef load_exercise_def(const TomlDocument& doc, bool standalone = true);
ExerciseDef load_exercise_file(const std::filesystem::path& path);
// The exercise from the text a recording header keeps (session::document_json of the file): a
// replay scores the recorded session from the same text.
ExerciseDef load_exercise_from_json(const nlohmann::json& j);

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
  ExerciseComponent(ExerciseDef def, const SignalTable& signals, SetSignalFn set, std::function<void()> stop = {},
                    std::ostream* out = nullptr, std::vector<std::string> object_names = {});
  // Called with each scoring event as it happens (the session writes it into the recording).
  void on_scoring(std::function<void(const ScoringEvent&)> listener) { listener_ = std::move(listener); }

  void on_external_step(const StepContext& ctx) override;

  double score() const;
  bool completed() const;  // every time_limit goal reached
  bool passed() const { return completed() && score() >= def_.pass_mark; }
  const std::vector<ScoringEvent>& scoring_events() const { return scoring_; }
  const std::vector<TraineeMessage>& messages() const { return messages_; }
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

  ExerciseDef def_;
  const SignalTable& signals_;
  SetSignalFn set_;
  std::function<void()> stop_;
  std::ostream* out_;
  SignalId x_id_ = 0, y_id_ = 0;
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
