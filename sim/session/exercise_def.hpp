#pragma once
// Training exercises, what a file defines: zones, routes, scripted events and scoring criteria.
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
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/core/config.hpp"
#include "sim/session/condition.hpp"

namespace cabsim::session {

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

// Numbers as the exercise's texts show them: 6 significant digits.
std::string number_text(double v);

}  // namespace cabsim::session
