#include "sim/vehicle/powertrain_data.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <cctype>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>

#include <nlohmann/json.hpp>

#include "sim/core/config.hpp"  // cabsim::Range
#include "sim/core/error.hpp"
#include "sim/core/error_text.hpp"
#include "sim/core/input_file.hpp"

namespace cabsim::vehicle {

using nlohmann::json;

double Curve::operator()(double at) const {
  if (x.empty()) return 0.0;
  if (at <= x.front()) return y.front();
  if (at >= x.back()) return y.back();
  const auto it = std::upper_bound(x.begin(), x.end(), at);
  const std::size_t i = static_cast<std::size_t>(it - x.begin());
  const double t = (at - x[i - 1]) / (x[i] - x[i - 1]);
  return y[i - 1] + t * (y[i] - y[i - 1]);
}

double EngineData::torque_nm(double rpm, double throttle) const {
  const double th = std::clamp(throttle, 0.0, 1.0);
  if (model == Model::shafts) return zero_throttle_nm(rpm) + th * full_throttle_nm(rpm);
  const double zero = zero_throttle_nm(rpm);
  return zero + th * (full_throttle_nm(rpm) - zero);
}

namespace {

std::string number_text(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

// Byte offsets of every member key and array element, by path ("/Gear Box/Forward Gear
// Ratios/2"), so that a value nlohmann has parsed can be traced back to its line. Run only on
// text nlohmann accepted, so it can be lenient.
class Locator {
public:
  explicit Locator(const std::string& text) : t_(text) {
    skip();
    value("");
  }
  std::size_t offset(const std::string& path) const {
    std::string p = path;
    while (true) {
      if (auto it = at_.find(p); it != at_.end()) return it->second;
      if (p.empty()) return 0;
      p.erase(p.rfind('/'));
    }
  }

private:
  void skip() {
    while (i_ < t_.size()) {
      const char c = t_[i_];
      if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
        ++i_;
      } else if (c == '/' && i_ + 1 < t_.size() && t_[i_ + 1] == '/') {
        while (i_ < t_.size() && t_[i_] != '\n') ++i_;
      } else if (c == '/' && i_ + 1 < t_.size() && t_[i_ + 1] == '*') {
        const std::size_t end = t_.find("*/", i_ + 2);
        i_ = end == std::string::npos ? t_.size() : end + 2;
      } else {
        return;
      }
    }
  }
  std::string string_token() {
    std::string out;
    ++i_;  // opening quote
    while (i_ < t_.size() && t_[i_] != '"') {
      if (t_[i_] == '\\' && i_ + 1 < t_.size()) ++i_;
      out += t_[i_++];
    }
    ++i_;
    return out;
  }
  void value(const std::string& path) {
    if (i_ >= t_.size()) return;
    at_.emplace(path, i_);
    const char c = t_[i_];
    if (c == '{') {
      ++i_;
      skip();
      while (i_ < t_.size() && t_[i_] != '}') {
        const std::size_t key_at = i_;
        const std::string key = string_token();
        skip();
        ++i_;  // ':'
        skip();
        const std::string child = path + "/" + key;
        value(child);
        at_[child] = key_at;  // point at the key, not its value
        skip();
        if (i_ < t_.size() && t_[i_] == ',') ++i_;
        skip();
      }
      ++i_;
    } else if (c == '[') {
      ++i_;
      skip();
      int index = 0;
      while (i_ < t_.size() && t_[i_] != ']') {
        value(path + "/" + std::to_string(index++));
        skip();
        if (i_ < t_.size() && t_[i_] == ',') ++i_;
        skip();
      }
      ++i_;
    } else if (c == '"') {
      string_token();
    } else {
      while (i_ < t_.size() && std::string_view(",]} \t\r\n/").find(t_[i_]) == std::string_view::npos) ++i_;
    }
  }

  const std::string& t_;
  std::size_t i_ = 0;
  std::map<std::string, std::size_t> at_;
};

class Reader {
public:
  Reader(const std::string& text, std::string file) : text_(text), file_(std::move(file)) {
    try {
      root_ = json::parse(text, nullptr, true, /*ignore_comments=*/true);
    } catch (const json::parse_error& e) {
      const auto [line, col] = position(e.byte > 0 ? e.byte - 1 : 0);
      std::string what = e.what();
      if (const auto p = what.find("syntax error"); p != std::string::npos) what = what.substr(p);
      throw InputError(file_, line, col, "invalid JSON: " + printable(what, 200));
    }
    locator_.emplace(text_);
    if (!root_.is_object()) fail("", "the file must hold one JSON object");
  }

  const json& root() const { return root_; }

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    const auto [line, col] = position(locator_ ? locator_->offset(path) : 0);
    throw InputError(file_, line, col, what);
  }

  static std::string label(const std::string& path) {
    std::string out;
    std::size_t i = 1;
    while (i <= path.size()) {
      const std::size_t next = path.find('/', i);
      const std::string part = path.substr(i, next == std::string::npos ? std::string::npos : next - i);
      if (!part.empty() && std::all_of(part.begin(), part.end(), ::isdigit)) out += "[" + part + "]";
      else out += (out.empty() ? "\"" : ".\"") + part + "\"";
      if (next == std::string::npos) break;
      i = next + 1;
    }
    return out.empty() ? "the top level" : out;
  }

  const json& member(const json& obj, const std::string& path, const std::string& key) const {
    auto it = obj.find(key);
    if (it == obj.end()) fail(path, label(path + "/" + key) + " is missing");
    return *it;
  }

  double number(const json& v, const std::string& path, Range range) const {
    if (!v.is_number()) fail(path, label(path) + " must be a number; allowed range " + range.describe());
    const double x = v.get<double>();
    if (!std::isfinite(x) || !range.contains(x))
      fail(path, label(path) + " = " + number_text(x) + " is out of range; allowed range " + range.describe());
    return x;
  }
  double number(const json& obj, const std::string& path, const std::string& key, Range range) const {
    return number(member(obj, path, key), path + "/" + key, range);
  }
  double number(const json& obj, const std::string& path, const std::string& key, Range range, double fallback) const {
    return obj.contains(key) ? number(obj, path, key, range) : fallback;
  }

  std::string string(const json& obj, const std::string& path, const std::string& key) const {
    const json& v = member(obj, path, key);
    if (!v.is_string()) fail(path + "/" + key, label(path + "/" + key) + " must be a string");
    return v.get<std::string>();
  }

  const json& object(const json& obj, const std::string& path, const std::string& key) const {
    const json& v = member(obj, path, key);
    if (!v.is_object()) fail(path + "/" + key, label(path + "/" + key) + " must be an object { ... }");
    return v;
  }

  std::vector<double> numbers(const json& obj, const std::string& path, const std::string& key, Range range,
                              std::size_t min_count) const {
    const std::string p = path + "/" + key;
    const json& v = member(obj, path, key);
    if (!v.is_array() || v.size() < min_count)
      fail(p, label(p) + " must be an array of at least " + std::to_string(min_count) + " numbers");
    std::vector<double> out;
    for (std::size_t i = 0; i < v.size(); ++i) out.push_back(number(v[i], p + "/" + std::to_string(i), range));
    return out;
  }

  // An array of [x, y] pairs, x strictly increasing.
  Curve curve(const json& obj, const std::string& path, const std::string& key, Range x_range, Range y_range) const {
    const std::string p = path + "/" + key;
    const json& v = member(obj, path, key);
    if (!v.is_array() || v.size() < 2) fail(p, label(p) + " must be an array of at least 2 [x, y] pairs");
    Curve c;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::string pi = p + "/" + std::to_string(i);
      if (!v[i].is_array() || v[i].size() != 2) fail(pi, label(pi) + " must be a pair [x, y]");
      const double x = number(v[i][0], pi + "/0", x_range);
      const double y = number(v[i][1], pi + "/1", y_range);
      if (!c.x.empty() && !(x > c.x.back()))
        fail(pi, label(pi) + ": x = " + number_text(x) + " must be greater than the previous point's " +
                     number_text(c.x.back()) + " (the map must be sorted by x)");
      c.x.push_back(x);
      c.y.push_back(y);
    }
    return c;
  }

  void only_known(const json& obj, const std::string& path, const std::set<std::string>& known) const {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      if (known.count(it.key())) continue;
      std::string what = label(path + "/" + it.key()) + " is not a key of " + label(path);
      const std::string near = nearest_name(it.key(), known);
      if (!near.empty()) what += " (did you mean \"" + near + "\"?)";
      fail(path + "/" + it.key(), what);
    }
  }

  std::string template_of(const std::string& type, const std::set<std::string>& templates) const {
    const std::string t = string(root_, "", "Type");
    if (t != type) fail("/Type", "\"Type\" is \"" + t + "\"; expected \"" + type + "\"");
    const std::string tpl = string(root_, "", "Template");
    if (!templates.count(tpl)) {
      std::string list;
      for (const auto& s : templates) list += (list.empty() ? "" : ", ") + s;
      fail("/Template", "\"Template\" \"" + tpl + "\" is not supported; allowed " + list);
    }
    return tpl;
  }

private:
  std::pair<int, int> position(std::size_t offset) const {
    int line = 1, col = 1;
    for (std::size_t i = 0; i < offset && i < text_.size(); ++i) {
      if (text_[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    return {line, col};
  }

  const std::string& text_;
  std::string file_;
  json root_;
  std::optional<Locator> locator_;
};

std::string read_text(const std::filesystem::path& path) {
  return read_input_file(path, 16 * kMiB);
}

const Range kRpm = Range::between(-2000.0, 20000.0);
const Range kTorque = Range::between(-20000.0, 20000.0);
const Range kInertia{0.0, 1000.0, true};

}  // namespace

EngineData parse_engine_json(const std::string& text, const std::string& file) {
  const Reader r(text, file);
  const json& root = r.root();
  EngineData e;
  const std::string tpl = r.template_of("Engine", {"EngineSimpleMap", "EngineShafts"});
  e.name = root.contains("Name") ? r.string(root, "", "Name") : std::string();
  if (tpl == "EngineSimpleMap") {
    r.only_known(root, "", {"Name", "Type", "Template", "Maximal Engine Speed RPM", "Map Full Throttle",
                            "Map Zero Throttle"});
    e.model = EngineData::Model::simple_map;
    e.max_speed_rpm = r.number(root, "", "Maximal Engine Speed RPM", Range{0.0, 20000.0, true});
    e.full_throttle_nm = r.curve(root, "", "Map Full Throttle", kRpm, kTorque);
    e.zero_throttle_nm = r.curve(root, "", "Map Zero Throttle", kRpm, kTorque);
  } else {
    r.only_known(root, "", {"Name", "Type", "Template", "Motor Block Inertia", "Motorshaft Inertia", "Torque Map",
                            "Losses Map"});
    e.model = EngineData::Model::shafts;
    e.motor_block_inertia = r.number(root, "", "Motor Block Inertia", kInertia);
    e.motorshaft_inertia = r.number(root, "", "Motorshaft Inertia", kInertia);
    e.full_throttle_nm = r.curve(root, "", "Torque Map", kRpm, kTorque);
    e.zero_throttle_nm = r.curve(root, "", "Losses Map", kRpm, kTorque);
    e.max_speed_rpm = e.full_throttle_nm.x.back();
  }
  // A map that never gives positive torque is no engine.
  if (*std::max_element(e.full_throttle_nm.y.begin(), e.full_throttle_nm.y.end()) <= 0.0)
    r.fail(tpl == "EngineSimpleMap" ? "/Map Full Throttle" : "/Torque Map",
           "the full-throttle torque map has no positive torque");
  return e;
}

EngineData load_engine_json(const std::filesystem::path& path) { return parse_engine_json(read_text(path), path.string()); }

TransmissionData parse_transmission_json(const std::string& text, const std::string& file) {
  const Reader r(text, file);
  const json& root = r.root();
  TransmissionData t;
  const std::string tpl =
      r.template_of("Transmission", {"AutomaticTransmissionSimpleMap", "AutomaticTransmissionShafts"});
  t.name = root.contains("Name") ? r.string(root, "", "Name") : std::string();
  const json& box = r.object(root, "", "Gear Box");
  const std::string bp = "/Gear Box";
  t.forward_ratios = r.numbers(box, bp, "Forward Gear Ratios", Range{0.0, 100.0, true}, 1);
  for (std::size_t i = 1; i < t.forward_ratios.size(); ++i)
    if (!(t.forward_ratios[i] > t.forward_ratios[i - 1]))
      r.fail(bp + "/Forward Gear Ratios/" + std::to_string(i),
             "\"Forward Gear Ratios\"[" + std::to_string(i) + "] = " + number_text(t.forward_ratios[i]) +
                 " must be greater than the gear below (Chrono ratios are output/input speed)");
  t.reverse_ratio = r.number(box, bp, "Reverse Gear Ratio", Range::between(-100.0, 0.0));
  if (t.reverse_ratio == 0.0) r.fail(bp + "/Reverse Gear Ratio", "\"Reverse Gear Ratio\" must be < 0, not 0");

  if (tpl == "AutomaticTransmissionSimpleMap") {
    t.model = TransmissionData::Model::simple_map;
    r.only_known(root, "", {"Name", "Type", "Template", "Gear Box"});
    r.only_known(box, bp, {"Reverse Gear Ratio", "Forward Gear Ratios", "Shift Points Map RPM"});
    const std::string sp = bp + "/Shift Points Map RPM";
    const json& map = r.member(box, bp, "Shift Points Map RPM");
    if (!map.is_array() || map.size() != t.forward_ratios.size())
      r.fail(sp, "\"Shift Points Map RPM\" must hold one [downshift, upshift] pair per forward gear (" +
                     std::to_string(t.forward_ratios.size()) + ")");
    for (std::size_t i = 0; i < map.size(); ++i) {
      const std::string pi = sp + "/" + std::to_string(i);
      if (!map[i].is_array() || map[i].size() != 2) r.fail(pi, "shift point " + std::to_string(i) + " must be [down, up]");
      TransmissionData::Shift s;
      s.downshift_rpm = r.number(map[i][0], pi + "/0", Range{0.0, 20000.0, true});
      s.upshift_rpm = r.number(map[i][1], pi + "/1", Range{0.0, 20000.0, true});
      if (!(s.upshift_rpm > s.downshift_rpm))
        r.fail(pi, "shift point " + std::to_string(i) + ": upshift " + number_text(s.upshift_rpm) +
                       " rpm must be above downshift " + number_text(s.downshift_rpm) + " rpm");
      t.shift_points.push_back(s);
    }
  } else {
    t.model = TransmissionData::Model::shafts;
    r.only_known(root, "", {"Name", "Type", "Template", "Transmission Block Inertia", "Input Shaft Inertia",
                            "Motorshaft Inertia", "Driveshaft Inertia", "Torque Converter", "Gear Box"});
    r.only_known(box, bp, {"Forward Gear Ratios", "Reverse Gear Ratio", "Upshift RPM", "Downshift RPM",
                           "Shift Latency"});
    t.transmission_block_inertia = r.number(root, "", "Transmission Block Inertia", kInertia);
    t.input_shaft_inertia = r.number(root, "", "Input Shaft Inertia", kInertia);
    t.motorshaft_inertia = r.number(root, "", "Motorshaft Inertia", kInertia);
    t.driveshaft_inertia = r.number(root, "", "Driveshaft Inertia", kInertia);
    TransmissionData::Shift s;
    s.upshift_rpm = r.number(box, bp, "Upshift RPM", Range{0.0, 20000.0, true});
    s.downshift_rpm = r.number(box, bp, "Downshift RPM", Range{0.0, 20000.0, true});
    if (!(s.upshift_rpm > s.downshift_rpm))
      r.fail(bp + "/Upshift RPM", "\"Upshift RPM\" " + number_text(s.upshift_rpm) + " must be above \"Downshift RPM\" " +
                                      number_text(s.downshift_rpm));
    t.shift_points.assign(t.forward_ratios.size(), s);
    t.shift_latency_s = r.number(box, bp, "Shift Latency", Range::between(0.0, 10.0), 0.0);

    const json& tc = r.object(root, "", "Torque Converter");
    const std::string tp = "/Torque Converter";
    r.only_known(tc, tp, {"Capacity Factor Map", "Torque Ratio Map"});
    TorqueConverterData conv;
    const Range speed_ratio = Range::between(0.0, 2.0);
    conv.capacity_factor = r.curve(tc, tp, "Capacity Factor Map", speed_ratio, Range{0.0, 10000.0, true});
    conv.torque_ratio = r.curve(tc, tp, "Torque Ratio Map", speed_ratio, Range{0.0, 10.0, true});
    t.torque_converter = std::move(conv);
  }
  return t;
}

TransmissionData load_transmission_json(const std::filesystem::path& path) {
  return parse_transmission_json(read_text(path), path.string());
}

}  // namespace cabsim::vehicle
