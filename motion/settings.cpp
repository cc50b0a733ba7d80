#include "motion/settings.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>

#include "motion/stewart.hpp"
#include "sim/core/config.hpp"

namespace cabsim::motion {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

WashoutParams make_default_washout() {
  WashoutParams p{};
  p.translation[2].hp_omega = 4.0;  // heave washes out faster: least stroke to spare
  p.translation[2].limit = 3.0;
  p.rotation[2].hp_omega = 0.5;     // yaw: the platform yaws least, but slowest cues matter most
  return p;
}

// An array of six [x, y, z] points, e.g. base_joints.
std::array<Vec3, 6> read_joints(const ConfigTable& t, const std::string& key) {
  t.has(key);
  const toml::node* node = t.raw().get(key);
  const toml::array* rows = node ? node->as_array() : nullptr;
  if (!rows || rows->size() != 6) t.fail(key, "expected six [x, y, z] points (metres)");
  std::array<Vec3, 6> out{};
  for (std::size_t i = 0; i < 6; ++i) {
    const toml::array* row = (*rows)[i].as_array();
    if (!row || row->size() != 3) t.fail(key, "point " + std::to_string(i) + " is not [x, y, z]");
    for (std::size_t k = 0; k < 3; ++k) {
      const toml::node& c = (*row)[k];
      std::optional<double> v = c.value_exact<double>();
      if (!v) {
        if (auto integer = c.value_exact<std::int64_t>()) v = static_cast<double>(*integer);
      }
      if (!v || !std::isfinite(*v) || std::abs(*v) > 10.0)
        t.fail(key, "point " + std::to_string(i) + " coordinate " + std::to_string(k) +
                        " must be a finite number of metres in [-10, 10]");
      out[i][static_cast<Eigen::Index>(k)] = *v;
    }
  }
  return out;
}

struct Member {
  const char* key;
  Range range;
};

// The fields of one kind of channel (translational or rotational), for each of its three axes.
template <class Channel, std::size_t N>
void add_axes(std::vector<WashoutField>& fields, std::array<Channel, 3> WashoutParams::*axes,
              const std::array<const char*, 3>& names, const std::pair<Member, double Channel::*> (&members)[N]) {
  for (std::size_t i = 0; i < 3; ++i)
    for (const auto& [m, member] : members) {
      const auto field = member;  // a copy to capture: clang 14 (the fuzz build) cannot capture a structured binding
      fields.push_back({names[i], m.key, m.range, 1.0,
                        [axes, i, field](WashoutParams& p) -> double& { return (p.*axes)[i].*field; }});
    }
}

std::vector<WashoutField> make_washout_fields() {
  std::vector<WashoutField> fields;
  const std::pair<Member, double TranslationalChannel::*> translational[] = {
      {{"scale", Range::between(0.0, 2.0)}, &TranslationalChannel::scale},
      {{"limit", Range::between(0.01, 50.0)}, &TranslationalChannel::limit},
      {{"hp_omega", Range::between(0.01, 50.0)}, &TranslationalChannel::hp_omega},
      {{"hp_zeta", Range::between(0.1, 5.0)}, &TranslationalChannel::hp_zeta},
      {{"hp_break", Range::between(0.001, 50.0)}, &TranslationalChannel::hp_break}};
  add_axes(fields, &WashoutParams::translation, {"surge", "sway", "heave"}, translational);
  const std::pair<Member, double RotationalChannel::*> rotational[] = {
      {{"scale", Range::between(0.0, 2.0)}, &RotationalChannel::scale},
      {{"limit", Range::between(0.01, 10.0)}, &RotationalChannel::limit},
      {{"hp_omega", Range::between(0.01, 50.0)}, &RotationalChannel::hp_omega},
      {{"hp_zeta", Range::between(0.1, 5.0)}, &RotationalChannel::hp_zeta}};
  add_axes(fields, &WashoutParams::rotation, {"roll", "pitch", "yaw"}, rotational);
  const std::tuple<Member, double, double TiltDef::*> tilt_members[] = {
      {{"lp_omega", Range::between(0.01, 50.0)}, 1.0, &TiltDef::lp_omega},
      {{"lp_zeta", Range::between(0.1, 5.0)}, 1.0, &TiltDef::lp_zeta},
      {{"scale", Range::between(0.0, 2.0)}, 1.0, &TiltDef::scale},
      {{"rate_limit_deg_s", Range::between(0.01, 30.0)}, kDeg, &TiltDef::rate_limit},
      {{"angle_limit_deg", Range::between(0.0, 30.0)}, kDeg, &TiltDef::angle_limit}};
  for (const auto& [m, unit, member] : tilt_members) {
    const auto field = member;  // as above
    fields.push_back({"tilt", m.key, m.range, unit, [field](WashoutParams& p) -> double& { return p.tilt.*field; }});
  }
  return fields;
}

}  // namespace

WashoutParams::WashoutParams() = default;

const std::vector<WashoutField>& washout_fields() {
  static const std::vector<WashoutField> fields = make_washout_fields();
  return fields;
}

MotionSettings::MotionSettings() : geometry(default_geometry()), washout(make_default_washout()) {}

void fill_radial_joints(const RadialGeometry& r, PlatformGeometry& g) {
  static constexpr std::array<double, 6> base_centre{0, 0, 120, 120, 240, 240};
  static constexpr std::array<double, 6> base_side{-1, 1, -1, 1, -1, 1};
  static constexpr std::array<double, 6> platform_centre{-60, 60, 60, 180, 180, 300};
  for (std::size_t i = 0; i < 6; ++i) {
    const double b = (base_centre[i] + base_side[i] * r.base_separation_deg / 2.0) * kDeg;
    const double p = (platform_centre[i] - base_side[i] * r.platform_separation_deg / 2.0) * kDeg;
    g.base_joints[i] = Vec3(r.base_radius * std::cos(b), r.base_radius * std::sin(b), r.base_joint_z);
    g.platform_joints[i] = Vec3(r.platform_radius * std::cos(p), r.platform_radius * std::sin(p), r.platform_joint_z);
  }
}

PlatformGeometry default_geometry() {
  PlatformGeometry g;
  fill_radial_joints(RadialGeometry{}, g);
  g.neutral_z = 1.027;  // actuators at mid-stroke (1.25 m) in the neutral pose
  return g;
}

PlatformGeometry load_platform_geometry(const std::filesystem::path& path, SafetyDef* safety) {
  return read_platform_geometry(read_toml_file(path), safety);
}

PlatformGeometry read_platform_geometry(const TomlDocument& doc, SafetyDef* safety) {
  const ConfigTable root = ConfigTable::root(doc);
  const ConfigTable t = root.table("platform");
  PlatformGeometry g;
  const bool explicit_joints = t.has("base_joints") || t.has("platform_joints");
  const bool radial = t.has("base_radius");
  if (explicit_joints && radial) t.fail("base_radius", "give either base_joints/platform_joints or the radial description, not both");
  if (explicit_joints) {
    g.base_joints = read_joints(t, "base_joints");
    g.platform_joints = read_joints(t, "platform_joints");
  } else if (radial) {
    RadialGeometry r;
    r.base_radius = t.real("base_radius", Range::between(0.1, 10.0));
    r.platform_radius = t.real("platform_radius", Range::between(0.1, 10.0));
    r.base_separation_deg = t.real("base_separation_deg", Range::between(0.0, 110.0));
    r.platform_separation_deg = t.real("platform_separation_deg", Range::between(0.0, 110.0));
    r.base_joint_z = t.real("base_joint_z", Range::between(-5.0, 5.0), 0.0);
    r.platform_joint_z = t.real("platform_joint_z", Range::between(-5.0, 5.0), 0.0);
    fill_radial_joints(r, g);
  } else {
    t.fail("base_joints", "missing: give base_joints and platform_joints, or base_radius, platform_radius, "
                          "base_separation_deg and platform_separation_deg");
  }
  g.neutral_z = t.real("neutral_z", Range::between(0.05, 10.0));
  g.min_length = t.real("min_length", Range::between(0.05, 20.0));
  g.max_length = t.real("max_length", Range::between(0.05, 20.0));
  g.max_speed = t.real("max_speed", Range::between(0.001, 10.0));
  g.max_accel = t.real("max_accel", Range::between(0.01, 200.0));
  t.finish();
  if (g.max_length <= g.min_length) t.fail("max_length", "must be greater than min_length");

  SafetyDef s;
  if (auto st = root.table_if("safety")) {
    const double stroke = g.max_length - g.min_length;
    s.end_margin = st->real("end_margin", Range::between(0.0, stroke / 4.0), s.end_margin);
    s.soft_zone = st->real("soft_zone", Range::between(0.0, stroke / 4.0), s.soft_zone);
    s.park_length = st->real("park_length", Range::between(0.0, g.max_length), s.park_length);
    s.ramp_speed = st->real("ramp_speed", Range::between(0.001, g.max_speed), s.ramp_speed);
    s.blend_s = st->real("blend_s", Range::between(0.0, 60.0), s.blend_s);
    s.estop_speed_scale = st->real("estop_speed_scale", Range::between(0.05, 1.0), s.estop_speed_scale);
    s.engage_on_start = st->boolean("engage_on_start", s.engage_on_start);
    st->finish();
    if (s.park_length != 0.0 && (s.park_length < g.min_length + s.end_margin || s.park_length > g.max_length - s.end_margin))
      st->fail("park_length", "must lie within [min_length + end_margin, max_length - end_margin]");
  }
  root.finish();

  // The neutral pose must be reachable with room to spare, or the envelope could never engage.
  const Lengths neutral = inverse_kinematics(g, Pose{});
  for (double l : neutral)
    if (l < g.min_length + s.end_margin + s.soft_zone || l > g.max_length - s.end_margin - s.soft_zone)
      t.fail("neutral_z", "the neutral pose needs actuator length " + std::to_string(l) +
                              " m, outside the usable stroke [min_length + end_margin + soft_zone, max_length - end_margin - soft_zone]");
  if (!jacobian_well_conditioned(g, Pose{}))
    t.fail("base_joints", "the geometry is singular at the neutral pose (joints collinear or coincident)");
  if (safety) *safety = s;
  return g;
}

WashoutParams load_washout_params(const std::filesystem::path& path) { return read_washout_params(read_toml_file(path)); }

const char* algorithm_name(CueingAlgorithm a) { return a == CueingAlgorithm::mpc ? "mpc" : "classical"; }

namespace {
CueingDef read_cueing(const ConfigTable& root) {
  CueingDef c;
  const auto t = root.table_if("cueing");
  if (!t) return c;
  const std::string algorithm = t->string("algorithm", "classical");
  if (algorithm == "mpc") c.algorithm = CueingAlgorithm::mpc;
  else if (algorithm != "classical") t->fail("algorithm", "'" + algorithm + "' is not one of: classical, mpc");
  if (const auto m = t->table_if("mpc")) {
    MpcDef& d = c.mpc;
    d.horizon_s = m->real("horizon_s", Range::between(0.8, 5.0), d.horizon_s);
    d.blocks = static_cast<int>(m->integer("blocks", 2, 40, d.blocks));
    d.weight_specific_force = m->real("weight_specific_force", Range::between(0.0, 1e6), d.weight_specific_force);
    d.weight_angular_velocity = m->real("weight_angular_velocity", Range::between(0.0, 1e6), d.weight_angular_velocity);
    d.weight_position = m->real("weight_position", Range::between(0.0, 1e6), d.weight_position);
    d.weight_tilt = m->real("weight_tilt", Range::between(0.0, 1e6), d.weight_tilt);
    d.weight_velocity = m->real("weight_velocity", Range::between(0.0, 1e6), d.weight_velocity);
    d.weight_acceleration = m->real("weight_acceleration", Range::between(1e-9, 1e6), d.weight_acceleration);
    d.limit_share = m->real("limit_share", Range::between(0.1, 1.0), d.limit_share);
    d.max_iterations = static_cast<int>(m->integer("max_iterations", 10, 100000, d.max_iterations));
    d.deadline_ms = m->real("deadline_ms", Range::between(0.0, 1000.0), d.deadline_ms);
    d.fallback_blend_s = m->real("fallback_blend_s", Range::between(0.01, 10.0), d.fallback_blend_s);
    m->finish();
  }
  t->finish();
  return c;
}
}  // namespace

WashoutParams read_washout_params(const TomlDocument& doc, CueingDef* cueing) {
  const ConfigTable root = ConfigTable::root(doc);
  const CueingDef c = read_cueing(root);
  if (cueing) *cueing = c;
  WashoutParams p = make_default_washout();
  const std::vector<WashoutField>& fields = washout_fields();
  // Table by table in the list's order, each finished (unknown keys refused) before the next.
  for (auto first = fields.begin(); first != fields.end();) {
    const auto last = std::find_if(first, fields.end(), [&](const WashoutField& f) { return std::string_view(f.table) != first->table; });
    if (auto t = root.table_if(first->table)) {
      for (auto f = first; f != last; ++f) {
        double& value = f->of(p);
        value = t->real(f->key, f->range, value / f->si_per_file_unit) * f->si_per_file_unit;
      }
      t->finish();
    }
    first = last;
  }
  root.finish();
  return p;
}

MotionSettings load_motion_settings(const std::filesystem::path& platform_path,
                                    const std::filesystem::path& washout_path) {
  return read_motion_settings(read_toml_file(platform_path), read_toml_file(washout_path));
}

MotionSettings read_motion_settings(const TomlDocument& platform, const TomlDocument& washout) {
  MotionSettings s;
  s.geometry = read_platform_geometry(platform, &s.safety);
  s.washout = read_washout_params(washout, &s.cueing);
  return s;
}

}  // namespace cabsim::motion
