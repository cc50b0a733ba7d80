#include "sim/session/exercise_def.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "sim/core/error.hpp"
#include "sim/core/error_text.hpp"
#include "sim/session/recording.hpp"

namespace cabsim::session {

namespace {

SourcePos pos_of(const toml::node& node) {
  const auto& b = node.source().begin;
  return {static_cast<int>(b.line), static_cast<int>(b.column)};
}

// The names a condition may refer to when the file loads.
struct Names {
  std::vector<std::string> zones, routes;
};

// A condition held in `key` of `t`: its position is the string's first character (after the quote).
Condition condition_at(const ConfigTable& t, const std::string& key, const Names& names) {
  const std::string text = t.string(key);
  const toml::node* node = t.raw().get(key);
  SourcePos p = pos_of(*node);
  p.column += 1;
  return parse_condition(text, t.file(), p, names.zones, names.routes);
}

// A condition the loader writes for a criterion: errors point at the criterion's table.
Condition generated(const ConfigTable& t, const std::string& text, const Names& names) {
  const toml::node* kind = t.raw().get("kind");
  return parse_condition(text, t.file(), kind ? pos_of(*kind) : pos_of(t.raw()), names.zones, names.routes);
}

std::vector<std::array<double, 2>> points_of(const ConfigTable& t, std::size_t min_count) {
  t.has("points");
  const toml::node* points = t.raw().get("points");
  const toml::array* array = points ? points->as_array() : nullptr;
  if (!array || array->size() < min_count)
    t.fail("points", "expected an array of at least " + std::to_string(min_count) + " [x, y] points");
  std::vector<std::array<double, 2>> out;
  for (std::size_t i = 0; i < array->size(); ++i) {
    const toml::array* p = (*array)[i].as_array();
    if (!p || p->size() != 2 || !(*p)[0].is_number() || !(*p)[1].is_number())
      t.fail("points", "point " + std::to_string(i) + " is not [x, y] in metres");
    const double x = (*p)[0].value<double>().value(), y = (*p)[1].value<double>().value();
    if (!std::isfinite(x) || !std::isfinite(y)) t.fail("points", "point " + std::to_string(i) + " is not finite");
    out.push_back({x, y});
  }
  return out;
}

std::string checked_name(const ConfigTable& t, const std::vector<std::string>& before, const std::string& what) {
  const std::string name = t.string("name");
  if (name.empty() || name.find_first_of("\"'") != std::string::npos)
    t.fail("name", "a " + what + " name must be non-empty, without quotes");
  for (const auto& n : before)
    if (n == name) t.fail("name", what + " '" + printable(name) + "' is defined twice");
  return name;
}

std::string name_key(const ConfigTable& t, const std::string& key, const std::vector<std::string>& names,
                     bool required) {
  if (!required && !t.has(key)) return "";
  const std::string z = t.string(key);
  for (const auto& name : names)
    if (name == z) return z;
  t.fail(key, "unknown " + key + " '" + printable(z) + "'" + did_you_mean(z, names));
}
std::string zone_key(const ConfigTable& t, const Names& names, bool required) {
  return name_key(t, "zone", names.zones, required);
}

}  // namespace

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

RoutePlace route_place(const RouteDef& route, double x, double y) {
  const auto& p = route.points;
  const std::size_t segments = route.closed ? p.size() : p.size() - 1;
  RoutePlace best{0.0, std::numeric_limits<double>::infinity()};
  for (std::size_t i = 0; i < segments; ++i) {
    const auto& a = p[i];
    const auto& b = p[(i + 1) % p.size()];
    const double dx = b[0] - a[0], dy = b[1] - a[1];
    const double len2 = dx * dx + dy * dy;
    const double u = len2 > 0.0 ? std::clamp(((x - a[0]) * dx + (y - a[1]) * dy) / len2, 0.0, 1.0) : 0.0;
    const double ex = x - (a[0] + u * dx), ey = y - (a[1] + u * dy);
    const double d = std::hypot(ex, ey);
    if (d >= best.distance_m) continue;
    best.distance_m = d;
    best.offset_m = (dx * ey - dy * ex) >= 0.0 ? d : -d;  // the cross product's sign: left is +
  }
  return best;
}

bool point_in_polygon(const std::vector<std::array<double, 2>>& poly, double x, double y) {
  bool inside = false;
  const std::size_t n = poly.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const double xi = poly[i][0], yi = poly[i][1], xj = poly[j][0], yj = poly[j][1];
    if ((yi > y) != (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi) inside = !inside;
  }
  return inside;
}

const char* criterion_name(CriterionKind k) {
  switch (k) {
    case CriterionKind::speed_limit: return "speed_limit";
    case CriterionKind::time_limit: return "time_limit";
    case CriterionKind::harsh_braking: return "harsh_braking";
    case CriterionKind::harsh_acceleration: return "harsh_acceleration";
    case CriterionKind::stall: return "stall";
    case CriterionKind::rollback: return "rollback";
    case CriterionKind::stuck: return "stuck";
    case CriterionKind::lane_departure: return "lane_departure";
    case CriterionKind::collision: return "collision";
    case CriterionKind::condition: return "condition";
  }
  return "?";
}

ExerciseDef load_exercise_def(const TomlDocument& doc, bool standalone) {
  const ConfigTable root = ConfigTable::root(doc);
  ExerciseDef d;
  d.file = doc.file;
  if (standalone) d.scenario_file = root.path("scenario");
  if (auto ex = root.table_if("exercise")) {
    d.title = ex->string("title", "");
    d.start_score = ex->real("start_score", Range::positive(), d.start_score);
    d.pass_mark = ex->real("pass_mark", Range::between(0.0, d.start_score), d.pass_mark);
    ex->finish();
  } else if (standalone) {
    root.fail("exercise", "an exercise file needs an [exercise] table (title, pass_mark)");
  }

  Names zone_names;
  for (const ConfigTable& z : root.tables("zone")) {
    ZoneDef zone;
    zone.name = checked_name(z, zone_names.zones, "zone");
    zone.points = points_of(z, 3);
    z.finish();
    zone_names.zones.push_back(zone.name);
    d.zones.push_back(std::move(zone));
  }
  for (const ConfigTable& r : root.tables("route")) {
    RouteDef route;
    route.name = checked_name(r, zone_names.routes, "route");
    route.points = points_of(r, 2);
    route.width_m = r.real("width_m", Range::positive());
    route.closed = r.boolean("closed", false);
    r.finish();
    zone_names.routes.push_back(route.name);
    d.routes.push_back(std::move(route));
  }

  for (const ConfigTable& e : root.tables("event")) {
    EventDef ev;
    ev.name = e.string("name", "");
    ev.when = condition_at(e, "when", zone_names);
    ev.repeat = e.boolean("repeat", false);
    ev.hold_s = e.real("hold_s", Range::non_negative(), 0.0);
    ev.message = e.string("message", "");
    ev.stop = e.boolean("stop", false);
    if (e.has("set")) {
      const toml::table* sets = e.raw().get("set")->as_table();
      if (!sets) e.fail("set", "expected a table of signal = value, e.g. set = { \"input/brake\" = 1.0 }");
      for (const auto& [k, v] : *sets) {
        SetAction a;
        a.signal = std::string(k.str());
        const auto& b = k.source().begin;
        a.pos = {static_cast<int>(b.line), static_cast<int>(b.column)};
        if (auto f = v.value_exact<double>()) a.value = *f;
        else if (auto i = v.value_exact<std::int64_t>()) a.value = static_cast<double>(*i);
        else if (auto bo = v.value_exact<bool>()) a.value = *bo ? 1.0 : 0.0;
        else e.fail("set", "the value for '" + printable(a.signal) + "' is not a number");
        ev.sets.push_back(std::move(a));
      }
    }
    e.finish();
    if (ev.message.empty() && ev.sets.empty() && !ev.stop) e.fail("when", "the event does nothing (no message, set or stop)");
    d.events.push_back(std::move(ev));
  }

  const std::vector<std::string> kinds = {"speed_limit", "time_limit", "harsh_braking",  "harsh_acceleration",
                                          "stall",       "rollback",   "stuck",          "lane_departure",
                                          "collision",   "condition"};
  for (const ConfigTable& s : root.tables("score")) {
    CriterionDef c;
    const std::string kind = s.choice("kind", kinds);
    c.penalty = s.real("penalty", Range::non_negative());
    c.once = s.boolean("once", false);
    std::string what;
    if (kind == "speed_limit") {
      c.kind = CriterionKind::speed_limit;
      const std::string zone = zone_key(s, zone_names, false);
      const double limit = s.real("limit_mps", Range::positive());
      c.hold_s = s.real("hold_s", Range::non_negative(), 0.5);
      c.when = generated(s, (zone.empty() ? "" : "in_zone(\"" + zone + "\") and ") + "vehicle/speed > " +
                                number_text(limit), zone_names);
      what = "speed over " + number_text(limit) + " m/s" + (zone.empty() ? "" : " in zone '" + zone + "'");
    } else if (kind == "time_limit") {
      c.kind = CriterionKind::time_limit;
      c.limit_s = s.real("limit_s", Range::positive());
      c.goal = condition_at(s, "goal", zone_names);
      c.once = true;
      what = "goal not reached within " + number_text(c.limit_s) + " s";
    } else if (kind == "harsh_braking" || kind == "harsh_acceleration") {
      const bool braking = kind == "harsh_braking";
      c.kind = braking ? CriterionKind::harsh_braking : CriterionKind::harsh_acceleration;
      const double threshold = s.real("threshold_mps2", Range::positive());
      c.hold_s = s.real("hold_s", Range::non_negative(), 0.2);
      c.when = generated(s, braking ? "vehicle/fx < -" + number_text(threshold) : "vehicle/fx > " + number_text(threshold),
                         zone_names);
      what = std::string(braking ? "harsh braking" : "harsh acceleration") + " (specific force over " +
             number_text(threshold) + " m/s^2)";
    } else if (kind == "stall") {
      c.kind = CriterionKind::stall;
      c.latch_initial = true;  // an engine off at the start has not stalled
      c.when = generated(s, "engine/running == 0", zone_names);
      what = "engine stalled";
    } else if (kind == "rollback") {
      c.kind = CriterionKind::rollback;
      const std::string zone = zone_key(s, zone_names, true);
      const double threshold = s.real("threshold_mps", Range::positive(), 0.1);
      c.hold_s = s.real("hold_s", Range::non_negative(), 0.0);
      c.when = generated(s, "in_zone(\"" + zone + "\") and vehicle/speed < -" + number_text(threshold), zone_names);
      what = "rolled back in zone '" + zone + "'";
    } else if (kind == "stuck") {
      c.kind = CriterionKind::stuck;
      const double speed = s.real("speed_mps", Range::positive(), 0.2);
      const double throttle = s.real("throttle", Range::unit(), 0.5);
      c.hold_s = s.real("hold_s", Range::positive(), 5.0);
      c.when = generated(s, "vehicle/speed < " + number_text(speed) + " and input/throttle > " + number_text(throttle),
                         zone_names);
      what = "stuck (speed under " + number_text(speed) + " m/s for " + number_text(c.hold_s) + " s with throttle)";
    } else if (kind == "lane_departure") {
      c.kind = CriterionKind::lane_departure;
      const std::string route = name_key(s, "route", zone_names.routes, true);
      c.hold_s = s.real("hold_s", Range::non_negative(), 0.3);
      c.when = generated(s, "not on_route(\"" + route + "\")", zone_names);
      what = "left the route '" + route + "'";
    } else if (kind == "collision") {
      c.kind = CriterionKind::collision;
      if (s.has("objects")) {
        const toml::array* list = s.raw().get("objects")->as_array();
        if (!list || list->empty()) s.fail("objects", "expected a list of object names, e.g. objects = [\"barrier\"]");
        for (const auto& o : *list) {
          const auto name = o.value<std::string>();
          if (!name) s.fail("objects", "expected a list of object names (strings)");
          c.objects.push_back(*name);
        }
      }
      what = "hit";
    } else {
      c.kind = CriterionKind::condition;
      c.when = condition_at(s, "when", zone_names);
      c.hold_s = s.real("hold_s", Range::non_negative(), 0.0);
      what = c.when.text;
    }
    c.what = s.string("what", what);
    s.finish();
    d.criteria.push_back(std::move(c));
  }
  if (standalone) root.finish();
  return d;
}

ExerciseDef load_exercise_file(const std::filesystem::path& path) { return load_exercise_def(read_toml_file(path), true); }

ExerciseDef load_exercise_from_json(const nlohmann::json& j) { return load_exercise_def(document_from(j), true); }

}  // namespace cabsim::session
