#pragma once
// The exercises' condition language.
//
// A condition is a small expression language, parsed once when the file loads:
//   numbers, signal names (lower snake case with '/'), t (session time, s), true, false,
//   in_zone("name") (vehicle/x, vehicle/y inside the zone's polygon),
//   on_route("name") (1 while the vehicle's reference point is within half the route's width of
//   its line), route_offset("name") (signed distance from the route's line, m, + to the left of
//   its direction), hit("name") (1 once the vehicle's body has touched the scenario's object of
//   that name; see scenario_objects.hpp), hit() (1 once it has touched any),
//   the classroom's other cabs (classroom/peers.hpp), by cab id: distance_to("id") (m, centre to
//   centre over the ground), gap_to("id") (m, bumper to bumper: the distance less half of each
//   body's length, 0 when they overlap), gap_to("ahead") (to the nearest cab ahead: its centre
//   within 45 degrees of this cab's heading), ahead_of("id") (1 while this cab's centre is in front
//   of that cab's, along that cab's heading: it has been overtaken); a cab not in this session's
//   world (never seen, or gone) is infinitely far, and nothing is ahead of it; unary '-',
//   < <= > >= == != (not chained), not, and, or (loosest), parentheses.
// Precedence, tightest first: unary '-', comparison, not, and, or.
// Syntax errors, unknown zones and routes are refused when the file loads; signal and object
// names are resolved against the session's SignalTable when the component is built (both as
// InputError with file:line:col, an unknown signal naming the nearest known one). Evaluation per external step
// reads values by SignalId: no string lookups after construction.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "sim/core/remote_vehicles.hpp"
#include "sim/core/signals.hpp"

namespace cabsim::session {

struct SourcePos {
  int line = 0;
  int column = 0;
};

struct ConditionNode {
  enum class Kind : std::uint8_t {
    number, signal, time, in_zone, on_route, route_offset, hit, distance_to, gap_to, ahead_of, neg, not_, and_, or_, lt, le, gt, ge, eq, ne
  };
  Kind kind = Kind::number;
  double number = 0.0;
  std::string name;  // signal name (resolved to `id` by bind_condition); a cab id for the cab functions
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
  const RemoteVehicles* remotes = nullptr;  // the other cabs (gap_to("ahead")); null: none
};
// A bound condition's value (comparisons and logic give 1 or 0; truth is != 0).
double eval_condition(const Condition& c, const EvalEnv& env);

}  // namespace cabsim::session
