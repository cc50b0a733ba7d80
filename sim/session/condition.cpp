#include "sim/session/condition.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>

#include "sim/core/error.hpp"
#include "sim/core/error_text.hpp"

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
  // A left-associative chain: operand (word operand)*, `word` the operator of kind k.
  int parse_chain(std::string_view word, Kind k, int (Parser::*operand)()) {
    int a = (this->*operand)();
    while (word_at(word)) {
      const std::size_t at = i_;
      i_ += word.size();
      a = binary(k, a, (this->*operand)(), at);
    }
    return a;
  }
  int parse_or() { return parse_chain("or", Kind::or_, &Parser::parse_and); }
  int parse_and() { return parse_chain("and", Kind::and_, &Parser::parse_not); }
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
      if (word == "distance_to") return parse_cab_call(at, Kind::distance_to, word);
      if (word == "gap_to") return parse_cab_call(at, Kind::gap_to, word);
      if (word == "ahead_of") return parse_cab_call(at, Kind::ahead_of, word);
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
        fail(name_at, "unknown " + what + " '" + printable(n.name) + "'" + did_you_mean(n.name, *names));
      }
    }
    return add(std::move(n), at);
  }

  // fn("cab id"): another cab of the classroom, found by its signals when evaluated (it may join
  // the classroom after the exercise starts).
  int parse_cab_call(std::size_t at, Kind kind, const std::string& fn) {
    const std::size_t name_at = std::min(s_.size(), s_.find_first_of("\"'", i_));  // the quoted id
    const int node = parse_call(at, kind, fn, nullptr, "cab");
    const std::string& id = c_.nodes[static_cast<std::size_t>(node)].name;
    bool plain = !id.empty() && id.size() <= 32;
    for (char ch : id) plain = plain && (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-');
    if (!plain) fail(name_at, fn + "(\"id\"): a cab id is 1 to 32 letters, digits, '_' and '-'");
    return node;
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

// Where a cab is, from its signals: this cab (vehicle/*) or another (PREFIX/*, the classroom's
// peer/ID/*); nullopt when that cab is not in this session's world now.
struct CabPlace {
  double x = 0.0, y = 0.0, yaw = 0.0, length_m = 0.0;
};
std::optional<CabPlace> own_place(const SignalTable& s) {
  const auto x = s.find("vehicle/x"), y = s.find("vehicle/y"), yaw = s.find("vehicle/yaw");
  if (!x || !y || !yaw) return std::nullopt;
  const auto length = s.find("classroom/own_length_m");
  return CabPlace{s.value(*x), s.value(*y), s.value(*yaw), length ? s.value(*length) : 0.0};
}
std::optional<CabPlace> cab_place(const SignalTable& s, const std::string& prefix) {
  const auto x = s.find(prefix + "/x"), y = s.find(prefix + "/y"), yaw = s.find(prefix + "/yaw"),
             length = s.find(prefix + "/length_m"), in_world = s.find(prefix + "/in_world");
  if (!x || !y || !yaw || !length || !in_world || s.value(*in_world) == 0.0) return std::nullopt;
  return CabPlace{s.value(*x), s.value(*y), s.value(*yaw), s.value(*length)};
}
double gap_between(const CabPlace& a, const CabPlace& b) {
  return std::max(0.0, std::hypot(b.x - a.x, b.y - a.y) - 0.5 * (a.length_m + b.length_m));
}

double eval_cab(const ConditionNode& n, const EvalEnv& env) {
  constexpr double kFar = std::numeric_limits<double>::infinity();
  const std::optional<CabPlace> me = own_place(*env.signals);
  if (!me) return n.kind == Kind::ahead_of ? 0.0 : kFar;
  if (n.kind == Kind::gap_to && n.name == "ahead") {
    double nearest = kFar;
    for (const RemoteVehicle& r : env.remotes ? env.remotes->all() : std::vector<RemoteVehicle>{}) {
      const std::optional<CabPlace> other = cab_place(*env.signals, r.signal_prefix);
      if (!other) continue;
      const double bearing = std::atan2(other->y - me->y, other->x - me->x) - me->yaw;
      if (std::cos(bearing) < std::cos(M_PI / 4)) continue;  // not within 45 degrees of the heading
      nearest = std::min(nearest, gap_between(*me, *other));
    }
    return nearest;
  }
  const std::optional<CabPlace> other = cab_place(*env.signals, "peer/" + n.name);
  if (!other) return n.kind == Kind::ahead_of ? 0.0 : kFar;
  switch (n.kind) {
    case Kind::distance_to: return std::hypot(other->x - me->x, other->y - me->y);
    case Kind::gap_to: return gap_between(*me, *other);
    default:  // ahead_of
      return (me->x - other->x) * std::cos(other->yaw) + (me->y - other->y) * std::sin(other->yaw) > 0.0 ? 1.0 : 0.0;
  }
}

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
    case Kind::distance_to:
    case Kind::gap_to:
    case Kind::ahead_of: return eval_cab(n, env);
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
          throw InputError(c.file, c.pos.line, c.pos.column + n.offset,
                           "condition \"" + printable(c.text, 200) + "\": the scenario has no object '" + printable(n.name) + "'" +
                               did_you_mean(n.name, object_names));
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
    throw InputError(c.file, c.pos.line, c.pos.column + n.offset,
                     "condition \"" + printable(c.text, 200) + "\": unknown signal '" + printable(n.name) + "'" +
                         (n.name.rfind("classroom/", 0) == 0 ? std::string(" (a classroom's signal: run with --classroom NAME)")
                                                             : did_you_mean(n.name, signals.names())));
  }
  c.bound = true;
}

double eval_condition(const Condition& c, const EvalEnv& env) { return eval_node(c, c.root, env); }

}  // namespace cabsim::session
