#include "sim/session/exercise.hpp"

#include <algorithm>
#include <cctype>
#include <limits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ostream>

#include "sim/core/error.hpp"
#include "sim/core/error_text.hpp"
#include "sim/session/recording.hpp"

namespace cabsim::session {

namespace {

using Kind = ConditionNode::Kind;

bool name_start(char c) { return (c >= 'a' && c <= 'z') || c == '_'; }
bool name_char(char c) { return name_start(c) || (c >= '0' && c <= '9') || c == '/'; }

class Parser {
public:
  Parser(std::string_view text, Condition& out, const std::vector<std::string>& zones,
         const std::vector<std::string>& routes)
      : s_(text), c_(out), zones_(zones), routes_(routes) {}

  int parse() {
    skip();
    if (i_ >= s_.size()) fail(i_, "empty condition");
    const int root = parse_or();
    skip();
    if (i_ < s_.size()) fail(i_, "unexpected '" + printable(std::string(s_.substr(i_, 1))) + "' (expected 'and', 'or' or the end)");
    return root;
  }

private:
  [[noreturn]] void fail(std::size_t at, const std::string& what) const {
    throw InputError(c_.file, c_.pos.line, c_.pos.column + static_cast<int>(at),
                     "condition \"" + printable(s_, 200) + "\": " + what);
  }
  void skip() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  bool word_at(std::string_view w) {
    skip();
    if (s_.substr(i_, w.size()) != w) return false;
    const std::size_t end = i_ + w.size();
    return end >= s_.size() || !name_char(s_[end]);
  }
  int add(ConditionNode n, std::size_t at) {
    n.offset = static_cast<int>(at);
    c_.nodes.push_back(std::move(n));
    return static_cast<int>(c_.nodes.size()) - 1;
  }
  int binary(Kind k, int a, int b, std::size_t at) {
    ConditionNode n;
    n.kind = k;
    n.a = a;
    n.b = b;
    return add(std::move(n), at);
  }
  int parse_or() {
    int a = parse_and();
    while (word_at("or")) {
      const std::size_t at = i_;
      i_ += 2;
      a = binary(Kind::or_, a, parse_and(), at);
    }
    return a;
  }
  int parse_and() {
    int a = parse_not();
    while (word_at("and")) {
      const std::size_t at = i_;
      i_ += 3;
      a = binary(Kind::and_, a, parse_not(), at);
    }
    return a;
  }
  int parse_not() {
    if (word_at("not")) {
      const std::size_t at = i_;
      i_ += 3;
      const Nested nested(*this, at);
      return binary(Kind::not_, parse_not(), -1, at);
    }
    return parse_cmp();
  }
  bool cmp_op(Kind& k, std::size_t& len) {
    skip();
    const std::string_view r = s_.substr(i_, 2);
    if (r == "<=") k = Kind::le, len = 2;
    else if (r == ">=") k = Kind::ge, len = 2;
    else if (r == "==") k = Kind::eq, len = 2;
    else if (r == "!=") k = Kind::ne, len = 2;
    else if (!r.empty() && r[0] == '<') k = Kind::lt, len = 1;
    else if (!r.empty() && r[0] == '>') k = Kind::gt, len = 1;
    else if (!r.empty() && r[0] == '=') fail(i_, "'=' is not a comparison (use '==')");
    else return false;
    return true;
  }
  int parse_cmp() {
    const int a = parse_unary();
    Kind k;
    std::size_t len = 0;
    if (!cmp_op(k, len)) return a;
    const std::size_t at = i_;
    i_ += len;
    const int b = parse_unary();
    Kind k2;
    std::size_t len2 = 0;
    if (cmp_op(k2, len2)) fail(i_, "comparisons do not chain (use 'and')");
    return binary(k, a, b, at);
  }
  int parse_unary() {
    skip();
    if (i_ < s_.size() && s_[i_] == '-') {
      const std::size_t at = i_++;
      const Nested nested(*this, at);
      return binary(Kind::neg, parse_unary(), -1, at);
    }
    return parse_primary();
  }
  int parse_primary() {
    skip();
    if (i_ >= s_.size()) fail(i_, "expected a value at the end");
    const std::size_t at = i_;
    const char ch = s_[i_];
    if (ch == '(') {
      ++i_;
      const Nested nested(*this, at);
      const int inner = parse_or();
      skip();
      if (i_ >= s_.size() || s_[i_] != ')') fail(i_, "expected ')' to close the '(' at column " +
                                                         std::to_string(c_.pos.column + static_cast<int>(at)));
      ++i_;
      return inner;
    }
    if (std::isdigit(static_cast<unsigned char>(ch)) || ch == '.') {
      std::size_t end = i_;
      while (end < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[end])) || s_[end] == '.' ||
                                 ((s_[end] == '-' || s_[end] == '+') && (s_[end - 1] == 'e' || s_[end - 1] == 'E'))))
        ++end;
      const std::string literal(s_.substr(i_, end - i_));
      char* stop = nullptr;
      const double v = std::strtod(literal.c_str(), &stop);
      if (stop != literal.c_str() + literal.size() || !std::isfinite(v)) fail(at, "malformed number '" + printable(literal) + "'");
      i_ = end;
      ConditionNode n;
      n.kind = Kind::number;
      n.number = v;
      return add(std::move(n), at);
    }
    if (std::isalpha(static_cast<unsigned char>(ch)) || ch == '_') {
      std::size_t end = i_;
      while (end < s_.size() && (name_char(s_[end]) || std::isalnum(static_cast<unsigned char>(s_[end])))) ++end;
      const std::string word(s_.substr(i_, end - i_));
      i_ = end;
      ConditionNode n;
      if (word == "and" || word == "or" || word == "not") fail(at, "expected a value, found '" + printable(word) + "'");
      if (word == "t") {
        n.kind = Kind::time;
        return add(std::move(n), at);
      }
      if (word == "true" || word == "false") {
        n.kind = Kind::number;
        n.number = word == "true" ? 1.0 : 0.0;
        return add(std::move(n), at);
      }
      if (word == "in_zone") return parse_call(at, Kind::in_zone, word, &zones_, "zone");
      if (word == "on_route") return parse_call(at, Kind::on_route, word, &routes_, "route");
      if (word == "route_offset") return parse_call(at, Kind::route_offset, word, &routes_, "route");
      if (word == "hit") return parse_call(at, Kind::hit, word, nullptr, "object");
      if (!SignalTable::valid_name(word) || !name_start(word[0]))
        fail(at, "malformed signal name '" + printable(word) + "' (lower snake case with '/')");
      for (char w : word)
        if (std::isupper(static_cast<unsigned char>(w))) fail(at, "malformed signal name '" + printable(word) + "' (lower snake case with '/')");
      n.kind = Kind::signal;
      n.name = word;
      return add(std::move(n), at);
    }
    fail(at, "unexpected '" + printable(std::string(1, ch)) + "'");
  }
  // fn("name"): a zone or a route (looked up now, in `names`) or an object (`names` null:
  // resolved when bound; hit() with no name means any object).
  int parse_call(std::size_t at, Kind kind, const std::string& fn, const std::vector<std::string>* names,
                 const std::string& what) {
    skip();
    if (i_ >= s_.size() || s_[i_] != '(') fail(i_, "expected '(' after " + fn);
    ++i_;
    skip();
    ConditionNode n;
    n.kind = kind;
    if (!names && i_ < s_.size() && s_[i_] == ')') {  // hit(): any object
      ++i_;
      return add(std::move(n), at);
    }
    const char q = i_ < s_.size() ? s_[i_] : '\0';
    if (q != '"' && q != '\'') fail(i_, "expected a quoted " + what + " name: " + fn + "(\"name\")");
    const std::size_t name_at = i_;
    const std::size_t close = s_.find(q, i_ + 1);
    if (close == std::string_view::npos) fail(i_, "unterminated " + what + " name");
    n.name = std::string(s_.substr(i_ + 1, close - i_ - 1));
    i_ = close + 1;
    skip();
    if (i_ >= s_.size() || s_[i_] != ')') fail(i_, "expected ')' after the " + what + " name");
    ++i_;
    if (names) {
      for (std::size_t z = 0; z < names->size(); ++z)
        if ((*names)[z] == n.name) n.zone = static_cast<int>(z);
      if (n.zone < 0) {
        const std::string near = nearest_name(n.name, *names);
        fail(name_at, "unknown " + what + " '" + printable(n.name) + "'" + (near.empty() ? "" : " (did you mean '" + printable(near) + "'?)"));
      }
    }
    return add(std::move(n), at);
  }

  // The parser recurses once per '(', 'not' and '-': "((((..." a few KB long overflowed the stack.
  static constexpr int kMaxNesting = 64;
  struct Nested {
    Nested(Parser& p, std::size_t at) : p_(p) {
      if (++p_.depth_ > kMaxNesting) p_.fail(at, "nested deeper than " + std::to_string(kMaxNesting));
    }
    ~Nested() { --p_.depth_; }
    Parser& p_;
  };

  std::string_view s_;
  std::size_t i_ = 0;
  int depth_ = 0;
  Condition& c_;
  const std::vector<std::string>& zones_;
  const std::vector<std::string>& routes_;
};

double eval_node(const Condition& c, int i, const EvalEnv& env) {
  const ConditionNode& n = c.nodes[static_cast<std::size_t>(i)];
  switch (n.kind) {
    case Kind::number: return n.number;
    case Kind::signal: return env.signals->value(n.id);
    case Kind::time: return env.t;
    case Kind::in_zone: return (*env.in_zone)[static_cast<std::size_t>(n.zone)] ? 1.0 : 0.0;
    case Kind::on_route: return (*env.on_route)[static_cast<std::size_t>(n.zone)] ? 1.0 : 0.0;
    case Kind::route_offset: return (*env.route_offset)[static_cast<std::size_t>(n.zone)];
    case Kind::hit: return env.signals->value(n.id) != 0.0 ? 1.0 : 0.0;
    case Kind::neg: return -eval_node(c, n.a, env);
    case Kind::not_: return eval_node(c, n.a, env) != 0.0 ? 0.0 : 1.0;
    case Kind::and_: return eval_node(c, n.a, env) != 0.0 && eval_node(c, n.b, env) != 0.0 ? 1.0 : 0.0;
    case Kind::or_: return eval_node(c, n.a, env) != 0.0 || eval_node(c, n.b, env) != 0.0 ? 1.0 : 0.0;
    default: break;
  }
  const double a = eval_node(c, n.a, env), b = eval_node(c, n.b, env);
  switch (n.kind) {
    case Kind::lt: return a < b ? 1.0 : 0.0;
    case Kind::le: return a <= b ? 1.0 : 0.0;
    case Kind::gt: return a > b ? 1.0 : 0.0;
    case Kind::ge: return a >= b ? 1.0 : 0.0;
    case Kind::eq: return a == b ? 1.0 : 0.0;
    case Kind::ne: return a != b ? 1.0 : 0.0;
    default: return 0.0;
  }
}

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

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string name_key(const ConfigTable& t, const std::string& key, const std::vector<std::string>& names,
                     bool required) {
  if (!required && !t.has(key)) return "";
  const std::string z = t.string(key);
  for (const auto& name : names)
    if (name == z) return z;
  const std::string near = nearest_name(z, names);
  t.fail(key, "unknown " + key + " '" + printable(z) + "'" + (near.empty() ? "" : " (did you mean '" + printable(near) + "'?)"));
}
std::string zone_key(const ConfigTable& t, const Names& names, bool required) {
  return name_key(t, "zone", names.zones, required);
}

}  // namespace

Condition parse_condition(std::string_view text, const std::string& file, SourcePos pos,
                          const std::vector<std::string>& zone_names, const std::vector<std::string>& route_names) {
  Condition c;
  c.text = std::string(text);
  c.file = file;
  c.pos = pos;
  Parser p(text, c, zone_names, route_names);
  c.root = p.parse();
  return c;
}

void bind_condition(Condition& c, const SignalTable& signals, const std::vector<std::string>& object_names) {
  for (ConditionNode& n : c.nodes) {
    if (n.kind == Kind::hit) {
      std::string signal = "objects/hit_count";
      if (!n.name.empty()) {
        const auto it = std::find(object_names.begin(), object_names.end(), n.name);
        if (it == object_names.end()) {
          const std::string near = nearest_name(n.name, object_names);
          throw InputError(c.file, c.pos.line, c.pos.column + n.offset,
                           "condition \"" + printable(c.text, 200) + "\": the scenario has no object '" + printable(n.name) + "'" +
                               (near.empty() ? "" : " (did you mean '" + near + "'?)"));
        }
        signal = "object/" + std::to_string(it - object_names.begin()) + "/hit";
      }
      const auto id = signals.find(signal);
      if (!id)
        throw InputError(c.file, c.pos.line, c.pos.column + n.offset,
                         "condition \"" + printable(c.text, 200) + "\": hit() needs the session's scenario objects");
      n.id = *id;
      continue;
    }
    if (n.kind != Kind::signal) continue;
    if (auto id = signals.find(n.name)) {
      n.id = *id;
      continue;
    }
    const std::string near = nearest_name(n.name, signals.names());
    throw InputError(c.file, c.pos.line, c.pos.column + n.offset,
                     "condition \"" + printable(c.text, 200) + "\": unknown signal '" + printable(n.name) + "'" +
                         (near.empty() ? "" : " (did you mean '" + near + "'?)"));
  }
  c.bound = true;
}

double eval_condition(const Condition& c, const EvalEnv& env) { return eval_node(c, c.root, env); }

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
      const std::string near = nearest_name(name, object_names_);
      throw InputError(def_.file, 0, 0, "collision: the scenario has no object '" + name + "'" +
                                             (near.empty() ? "" : " (did you mean '" + near + "'?)"));
    }
    c.hit_ids.push_back(signals_.resolve("object/" + std::to_string(it - object_names_.begin()) + "/hit"));
    c.hit_names.push_back(name);
  }
}

ExerciseComponent::ExerciseComponent(ExerciseDef def, const SignalTable& signals, SetSignalFn set,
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
        const std::string near = nearest_name(a.signal, signals_.names());
        throw InputError(def_.file, a.pos.line, a.pos.column,
                         "set: unknown signal '" + a.signal + "'" + (near.empty() ? "" : " (did you mean '" + near + "'?)"));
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
