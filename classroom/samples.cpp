#include "classroom/samples.hpp"

#include <cmath>
#include <initializer_list>

#include "sim/core/error_text.hpp"
#include "sim/core/json_number.hpp"

namespace cabsim::classroom {

namespace {
bool finite_all(std::initializer_list<double> values) {
  for (double v : values)
    if (!std::isfinite(v)) return false;
  return true;
}
bool finite(const Vec3& v) { return finite_all({v.x, v.y, v.z}); }

std::string check_version(std::uint32_t version) {
  if (version == kTypeVersion) return "";
  return "type version " + std::to_string(version) + " (this build reads version " + std::to_string(kTypeVersion) + ")";
}

nlohmann::json vec_json(const Vec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); }
Vec3 vec_from(const nlohmann::json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }
}  // namespace

std::string check_cab_id(const std::string& id) {
  if (id.empty() || id.size() > kMaxCabIdLength) return "a cab id is 1 to 32 characters";
  for (char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
    if (!ok) return "a cab id is letters, digits, '_' and '-' (it names signals peer/ID/...), not " + quoted_text(id);
  }
  return "";
}

std::string check(const EntityState& s) {
  if (std::string v = check_version(s.type_version); !v.empty()) return v;
  if (std::string id = check_cab_id(s.cab_id); !id.empty()) return id;
  if (!finite(s.position_m) || !finite(s.attitude_rad) || !finite(s.velocity_mps) || !finite(s.angular_velocity_rad_s) ||
      !finite(s.acceleration_mps2) || !finite(s.contact_impulse_ns) ||
      !finite_all({s.time_s, s.engine_rpm, s.throttle}))
    return "a non-finite number in the pose or its rates";
  for (const WheelPose& w : s.wheels)
    if (!finite_all({w.steer_rad, w.spin_rad_s, w.travel_m})) return "a non-finite wheel pose";
  const Vec3& p = s.position_m;
  if (std::abs(p.x) > kMaxWorldExtent_m || std::abs(p.y) > kMaxWorldExtent_m || std::abs(p.z) > kMaxWorldExtent_m)
    return "a pose out of the world (|x|, |y|, |z| up to 1e6 m)";
  // Faster than any wheeled vehicle by far: a garbled sample, which extrapolated would fling the
  // body across the map.
  const Vec3& v = s.velocity_mps;
  if (std::abs(v.x) > 200.0 || std::abs(v.y) > 200.0 || std::abs(v.z) > 200.0) return "a velocity over 200 m/s";
  const Vec3& a = s.acceleration_mps2;
  if (std::abs(a.x) > 500.0 || std::abs(a.y) > 500.0 || std::abs(a.z) > 500.0) return "an acceleration over 500 m/s^2";
  if (s.time_s < 0.0) return "a negative simulation time";
  if (s.engine_rpm < 0.0 || s.engine_rpm > 20000.0) return "an engine speed out of 0 to 20000 rpm";
  if (s.throttle < 0.0 || s.throttle > 1.0) return "a throttle out of 0 to 1";
  if (!s.contact_with.empty())
    if (std::string id = check_cab_id(s.contact_with); !id.empty()) return "contact_with: " + id;
  const Vec3& j = s.contact_impulse_ns;
  if (std::abs(j.x) > 1e6 || std::abs(j.y) > 1e6 || std::abs(j.z) > 1e6) return "a contact impulse over 1e6 N s";
  if (!(s.visibility_m >= 1.0 && s.visibility_m <= 100000.0)) return "a visibility out of 1 to 100000 m";
  if (!(s.time_of_day_h >= 0.0 && s.time_of_day_h <= 24.0)) return "a time of day out of 0 to 24 h";
  for (const ObjectPose& o : s.objects) {
    if (!finite(o.position_m) || !finite(o.attitude_rad)) return "a non-finite object pose";
    const Vec3& q = o.position_m;
    if (std::abs(q.x) > kMaxWorldExtent_m || std::abs(q.y) > kMaxWorldExtent_m || std::abs(q.z) > kMaxWorldExtent_m)
      return "an object out of the world (|x|, |y|, |z| up to 1e6 m)";
  }
  return "";
}

std::string check(const SessionRecord& r) {
  if (std::string v = check_version(r.type_version); !v.empty()) return v;
  if (std::string id = check_cab_id(r.cab_id); !id.empty()) return id;
  if (!finite_all({r.time_s, r.x_m, r.y_m, r.yaw_rad, r.speed_mps, r.score})) return "a non-finite number";
  return "";
}

std::string check(const Command& c) {
  if (std::string v = check_version(c.type_version); !v.empty()) return v;
  if (c.target != "*")
    if (std::string id = check_cab_id(c.target); !id.empty()) return id;
  if (c.action != "pause" && c.action != "resume" && c.action != "estop")
    return "an unknown action " + quoted_text(c.action) + " (pause, resume, estop)";
  return "";
}

namespace {
// What a receiver needs of a velocity, a rate or a wheel to a float's precision (7 digits): kept
// as floats, the recording's MessagePack stores each in 5 bytes instead of 9. Positions stay
// doubles (a float at 10 km from the origin is 1 mm coarse).
double single(double v) { return static_cast<double>(static_cast<float>(v)); }
nlohmann::json single_json(const Vec3& v) { return nlohmann::json::array({single(v.x), single(v.y), single(v.z)}); }
}  // namespace

nlohmann::json to_json(const EntityState& s) {
  nlohmann::json wheels = nlohmann::json::array();
  for (const WheelPose& w : s.wheels) wheels.push_back({single(w.steer_rad), single(w.spin_rad_s), single(w.travel_m)});
  nlohmann::json j = {{"cab_id", s.cab_id},
                      {"n", s.sample_number},
                      {"t", s.time_s},
                      {"p", vec_json(s.position_m)},
                      {"att", single_json(s.attitude_rad)},
                      {"v", single_json(s.velocity_mps)},
                      {"w", single_json(s.angular_velocity_rad_s)},
                      {"a", single_json(s.acceleration_mps2)},
                      {"wheels", wheels},
                      {"lamps", s.lamps},
                      {"rpm", single(s.engine_rpm)},
                      {"throttle", single(s.throttle)}};
  if (!s.contact_with.empty()) {  // rare: only then
    j["contact_with"] = s.contact_with;
    j["impulse"] = single_json(s.contact_impulse_ns);
  }
  return j;
}

// The recorded form (the vehicle kind is in the cab's announcement; the send time is in its age).
EntityState entity_state_from_json(const nlohmann::json& j) {
  EntityState s;
  s.cab_id = j.at("cab_id").get<std::string>();
  s.sample_number = json_integer<std::uint64_t>(j.at("n"));
  s.time_s = j.at("t").get<double>();
  s.position_m = vec_from(j.at("p"));
  s.attitude_rad = vec_from(j.at("att"));
  s.velocity_mps = vec_from(j.at("v"));
  s.angular_velocity_rad_s = vec_from(j.at("w"));
  s.acceleration_mps2 = vec_from(j.at("a"));
  for (const auto& w : j.at("wheels")) s.wheels.push_back({w.at(0).get<double>(), w.at(1).get<double>(), w.at(2).get<double>()});
  s.lamps = json_integer<std::uint32_t>(j.at("lamps"));
  s.engine_rpm = j.value("rpm", 0.0);
  s.throttle = j.value("throttle", 0.0);
  if (j.contains("contact_with")) {
    s.contact_with = j.at("contact_with").get<std::string>();
    s.contact_impulse_ns = vec_from(j.at("impulse"));
  }
  return s;
}

nlohmann::json to_json(const SessionRecord& r) {
  return {{"id", r.cab_id},       {"trainee", r.trainee}, {"vehicle", r.vehicle_kind}, {"exercise", r.exercise},
          {"state", r.state},     {"time_s", r.time_s},   {"x", r.x_m},                {"y", r.y_m},
          {"yaw", r.yaw_rad},     {"speed", r.speed_mps}, {"score", r.score},          {"alarms", r.alarms},
          {"console_url", r.console_url}};
}

}  // namespace cabsim::classroom
