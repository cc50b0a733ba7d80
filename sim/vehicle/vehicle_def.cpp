#include "sim/vehicle/vehicle_def.hpp"

#include <algorithm>
#include <cmath>

namespace cabsim::vehicle {

double Table1D::operator()(double at) const {
  if (x.empty()) return 0.0;
  if (at <= x.front()) return y.front();
  if (at >= x.back()) return y.back();
  const auto it = std::upper_bound(x.begin(), x.end(), at);
  const std::size_t i = static_cast<std::size_t>(it - x.begin());
  const double f = (at - x[i - 1]) / (x[i] - x[i - 1]);
  return y[i - 1] + f * (y[i] - y[i - 1]);
}

namespace {
Table1D read_table(const ConfigTable& t, const std::string& x_key, const std::string& y_key, Range x_range,
                   Range y_range) {
  Table1D table;
  table.x = t.reals(x_key, x_range, 2);
  table.y = t.reals(y_key, y_range, table.x.size(), table.x.size());
  for (std::size_t i = 1; i < table.x.size(); ++i)
    if (table.x[i] <= table.x[i - 1]) t.fail(x_key, "values must increase strictly");
  return table;
}

ChassisDef read_chassis(const ConfigTable& t) {
  ChassisDef c;
  c.mass_kg = t.real("mass_kg", Range::between(50.0, 100000.0));
  c.inertia_kgm2 = t.vec3("inertia_kgm2", Range{1.0, 1e7, false});
  c.body_size_m = t.vec3("body_size_m", Range{0.1, 30.0, false}, c.body_size_m);
  c.body_offset_m = t.vec3("body_offset_m", Range::between(-10.0, 10.0), c.body_offset_m);
  c.driver_head_m = t.vec3("driver_head_m", Range::between(-10.0, 10.0), c.driver_head_m);
  c.drag_area_m2 = t.real("drag_area_m2", Range::between(0.0, 30.0), c.drag_area_m2);
  c.cg_height_m = t.real("cg_height_m", Range::between(0.1, 5.0), c.cg_height_m);
  t.finish();
  return c;
}

SuspensionDef read_suspension(const ConfigTable& t) {
  SuspensionDef s;
  s.spring_n_per_m = t.real("spring_n_per_m", Range::between(1000.0, 1e7));
  s.damper_bump_n_s_per_m = t.real("damper_bump_n_s_per_m", Range::between(0.0, 1e6));
  s.damper_rebound_n_s_per_m = t.real("damper_rebound_n_s_per_m", Range::between(0.0, 1e6));
  s.rest_length_m = t.real("rest_length_m", Range::between(0.05, 2.0));
  s.travel_m = t.real("travel_m", Range::between(0.01, 1.0));
  s.bump_stop_n_per_m = t.real("bump_stop_n_per_m", Range::between(0.0, 1e8), s.bump_stop_n_per_m);
  s.anti_roll_n_per_m = t.real("anti_roll_n_per_m", Range::between(0.0, 1e7), s.anti_roll_n_per_m);
  t.finish();
  return s;
}

DifferentialDef read_differential(const ConfigTable& t, bool inter_axle) {
  DifferentialDef d;
  const std::string kind = t.choice("kind", {"open", "locked", "limited_slip"});
  d.kind = kind == "open" ? DifferentialDef::Kind::open
           : kind == "locked" ? DifferentialDef::Kind::locked
                              : DifferentialDef::Kind::limited_slip;
  d.lockable = t.boolean("lockable", false);
  const bool tbr = t.has("torque_bias_ratio");
  const bool clutch_pack = t.has("preload_nm") || t.has("locking_coefficient");
  if (d.kind != DifferentialDef::Kind::limited_slip && (tbr || clutch_pack))
    t.fail(tbr ? "torque_bias_ratio" : t.has("preload_nm") ? "preload_nm" : "locking_coefficient",
           "only a kind = \"limited_slip\" differential has a locking characteristic");
  if (d.kind == DifferentialDef::Kind::limited_slip) {
    if (tbr && clutch_pack)
      t.fail("torque_bias_ratio", "give either torque_bias_ratio (Torsen type) or preload_nm and locking_coefficient "
                                  "(clutch pack), not both");
    if (!tbr && !clutch_pack)
      t.fail("kind", "a limited_slip differential needs torque_bias_ratio, or preload_nm and locking_coefficient");
    if (tbr) {
      const double ratio = t.real("torque_bias_ratio", Range{1.0, 20.0, true});
      d.locking_coefficient = (ratio - 1.0) / (ratio + 1.0);
    } else {
      d.preload_nm = t.real("preload_nm", Range::between(0.0, 1e5), 0.0);
      d.locking_coefficient = t.real("locking_coefficient", Range::between(0.0, 0.95), 0.0);
      if (d.preload_nm == 0.0 && d.locking_coefficient == 0.0)
        t.fail("locking_coefficient", "preload_nm and locking_coefficient are both 0: that is an open differential");
    }
  }
  if (inter_axle) d.front_torque_fraction = t.real("front_torque_fraction", Range::between(0.05, 0.95), 0.0);
  t.finish();
  return d;
}

TyreDef read_tyre(const ConfigTable& t) {
  TyreDef d;
  if (auto file = t.path_if("tir_file")) d.tir_file = *file;
  d.wheel_inertia_kgm2 = t.real("wheel_inertia_kgm2", Range::between(0.01, 500.0), d.wheel_inertia_kgm2);
  SimpleTyreDef& s = d.simple;
  s.radius_m = t.real("radius_m", Range::between(0.1, 2.0), s.radius_m);
  s.width_m = t.real("width_m", Range::between(0.05, 1.5), s.width_m);
  s.mu_peak = t.real("mu_peak", Range::between(0.1, 2.5), s.mu_peak);
  s.slip_at_peak = t.real("slip_at_peak", Range::between(0.02, 0.5), s.slip_at_peak);
  s.shape = t.real("shape", Range::between(1.0, 2.0), s.shape);
  s.load_sensitivity = t.real("load_sensitivity", Range::between(0.0, 0.5), s.load_sensitivity);
  s.nominal_load_n = t.real("nominal_load_n", Range::between(100.0, 200000.0), s.nominal_load_n);
  s.vertical_stiffness_n_per_m = t.real("vertical_stiffness_n_per_m", Range::between(1e4, 1e8), s.vertical_stiffness_n_per_m);
  s.relaxation_m = t.real("relaxation_m", Range::between(0.01, 3.0), s.relaxation_m);
  t.finish();
  return d;
}

AxleDef read_axle(const ConfigTable& t) {
  AxleDef a;
  a.x_m = t.real("x_m", Range::between(-20.0, 20.0));
  a.track_m = t.real("track_m", Range::between(0.5, 5.0));
  a.hardpoint_z_m = t.real("hardpoint_z_m", Range::between(-3.0, 3.0), a.hardpoint_z_m);
  a.max_steer_deg = t.real("max_steer_deg", Range::between(-60.0, 60.0), 0.0);
  a.driven = t.boolean("driven", false);
  a.brake_torque_nm = t.real("brake_torque_nm", Range::between(0.0, 1e5));
  a.handbrake = t.boolean("handbrake", false);
  a.suspension = read_suspension(t.table("suspension"));
  if (auto d = t.table_if("differential")) {
    if (!a.driven) t.fail("differential", "only a driven axle has a differential");
    a.differential = read_differential(*d, false);
  }
  if (auto tyre = t.table_if("tyre")) a.tyre = read_tyre(*tyre);
  t.finish();
  return a;
}

EngineDef read_engine(const ConfigTable& t) {
  EngineDef e;
  e.idle_rpm = t.real("idle_rpm", Range::between(300.0, 3000.0));
  e.max_rpm = t.real("max_rpm", Range::between(1000.0, 20000.0));
  if (e.max_rpm <= e.idle_rpm) t.fail("max_rpm", "must be above idle_rpm");
  e.stall_rpm = t.real("stall_rpm", Range::between(50.0, e.idle_rpm), e.idle_rpm * 0.45);
  e.inertia_kgm2 = t.real("inertia_kgm2", Range::between(0.01, 50.0));
  e.full_load_torque_nm = read_table(t, "torque_curve_rpm", "torque_curve_nm", Range::between(0.0, 20000.0),
                                     Range::between(0.0, 20000.0));
  e.drag_torque_nm = read_table(t, "drag_curve_rpm", "drag_curve_nm", Range::between(0.0, 20000.0),
                                Range::between(-5000.0, 0.0));
  e.starter_torque_nm = t.real("starter_torque_nm", Range::between(0.0, 5000.0), e.starter_torque_nm);
  e.firing_rpm = t.real("firing_rpm", Range{e.stall_rpm, e.idle_rpm, true}, std::min(1.2 * e.stall_rpm, e.idle_rpm));
  t.finish();
  return e;
}

TransmissionDef read_transmission(const ConfigTable& t, const EngineDef& engine) {
  TransmissionDef d;
  d.kind = t.choice("kind", {"automatic", "manual"});
  d.forward_ratios = t.reals("forward_ratios", Range{0.0, 30.0, true}, 1, 20);
  d.reverse_ratio = t.real("reverse_ratio", Range::between(-30.0, -0.1));
  d.final_drive_ratio = t.real("final_drive_ratio", Range{0.0, 30.0, true});
  d.transfer_high_ratio = t.real("transfer_high_ratio", Range{0.0, 10.0, true}, 1.0);
  d.transfer_low_ratio = t.real("transfer_low_ratio", Range{0.0, 10.0, true}, d.transfer_high_ratio);
  if (d.transfer_low_ratio < d.transfer_high_ratio)
    t.fail("transfer_low_ratio", "the low range must reduce at least as much as the high range (transfer_high_ratio " +
                                     std::to_string(d.transfer_high_ratio) + ")");
  d.hub_ratio = t.real("hub_ratio", Range{0.0, 10.0, true}, 1.0);
  d.efficiency = t.real("efficiency", Range{0.0, 1.0, true}, d.efficiency);
  d.driveline_inertia_kgm2 = t.real("driveline_inertia_kgm2", Range::between(0.0, 100.0), d.driveline_inertia_kgm2);
  d.upshift_rpm_light = t.real("upshift_rpm_light", Range::between(500.0, 20000.0), d.upshift_rpm_light);
  d.upshift_rpm_full = t.real("upshift_rpm_full", Range::between(500.0, 20000.0), d.upshift_rpm_full);
  d.downshift_rpm_light = t.real("downshift_rpm_light", Range::between(300.0, 20000.0), d.downshift_rpm_light);
  d.downshift_rpm_full = t.real("downshift_rpm_full", Range::between(300.0, 20000.0), d.downshift_rpm_full);
  d.shift_time_s = t.real("shift_time_s", Range::between(0.0, 5.0), d.shift_time_s);
  if (d.manual()) {
    // A clutch that slips under the engine's full torque would burn out in a day: refused.
    const auto& full = engine.full_load_torque_nm.y;
    const double peak = *std::max_element(full.begin(), full.end());
    d.clutch_max_torque_nm = t.real("clutch_max_torque_nm", Range::between(1.0, 1e5));
    if (d.clutch_max_torque_nm < peak)
      t.fail("clutch_max_torque_nm", "must be at least the engine's peak torque of " + std::to_string(std::lround(peak)) + " N m");
  } else if (t.has("clutch_max_torque_nm")) {
    t.fail("clutch_max_torque_nm", "only a kind = \"manual\" transmission has a clutch (an automatic has its torque converter)");
  }
  if (d.kind == "automatic") {
    const ConfigTable tc = t.table("torque_converter");
    d.converter_capacity = read_table(tc, "speed_ratio", "capacity_factor", Range::between(0.0, 1.0),
                                      Range{0.0, 1000.0, true});
    d.converter_torque_ratio = read_table(tc, "speed_ratio", "torque_ratio", Range::between(0.0, 1.0),
                                          Range::between(0.5, 5.0));
    tc.finish();
  }
  t.finish();
  return d;
}

SteeringDef read_steering(const ConfigTable& t) {
  SteeringDef s;
  s.steering_wheel_max_deg = t.real("steering_wheel_max_deg", Range::between(30.0, 2000.0), s.steering_wheel_max_deg);
  s.ackermann_x_m = t.real("ackermann_x_m", Range::between(-20.0, 20.0), s.ackermann_x_m);
  s.steering_column_ratio = t.real("steering_column_ratio", Range::between(1.0, 100.0), s.steering_column_ratio);
  t.finish();
  return s;
}

int driven_axle_count(const VehicleDef& v) {
  return static_cast<int>(std::count_if(v.axles.begin(), v.axles.end(), [](const AxleDef& a) { return a.driven; }));
}

DrivelineDef read_driveline(const ConfigTable& t, int driven) {
  DrivelineDef d;
  d.centre_front_axles = std::max(1, driven / 2);
  if (auto c = t.table_if("centre_differential")) {
    if (driven < 2) t.fail("centre_differential", "the vehicle has one driven axle: there is no centre differential");
    d.centre_front_axles = static_cast<int>(c->integer("front_axles", 1, driven - 1, d.centre_front_axles));
    d.centre = read_differential(*c, true);
  }
  if (auto i = t.table_if("inter_axle_differential")) {
    if (driven < 3) t.fail("inter_axle_differential", "with fewer than 3 driven axles there is no inter-axle differential");
    d.inter_axle = read_differential(*i, true);
  }
  t.finish();
  return d;
}

BrakeDef read_brakes(const ConfigTable& t) {
  BrakeDef b;
  b.abs = t.boolean("abs", b.abs);
  b.abs_slip_threshold = t.real("abs_slip_threshold", Range::between(0.02, 0.5), b.abs_slip_threshold);
  b.abs_min_fraction = t.real("abs_min_fraction", Range::between(0.0, 0.9), b.abs_min_fraction);
  b.handbrake_torque_nm = t.real("handbrake_torque_nm", Range::between(0.0, 1e5), b.handbrake_torque_nm);
  b.load_sensing = t.boolean("load_sensing", b.load_sensing);
  b.load_sensing_min_fraction = t.real("load_sensing_min_fraction", Range::between(0.05, 1.0), b.load_sensing_min_fraction);
  t.finish();
  return b;
}
}  // namespace

VehicleDef load_vehicle_def(const TomlDocument& doc) {
  const ConfigTable root = ConfigTable::root(doc);
  VehicleDef v;
  v.name = root.string("name");
  v.title = root.string("title", v.name);
  v.chassis = read_chassis(root.table("chassis"));
  for (const ConfigTable& a : root.tables("axle")) v.axles.push_back(read_axle(a));
  if (v.axles.size() < 2 || v.axles.size() > 4)
    root.fail("axle", "a vehicle has 2 to 4 [[axle]] tables (4 to 8 wheels), found " + std::to_string(v.axles.size()));
  for (std::size_t i = 1; i < v.axles.size(); ++i)
    if (v.axles[i].x_m >= v.axles[i - 1].x_m) root.fail("axle", "axles must be listed front to back (x_m decreasing)");
  if (std::none_of(v.axles.begin(), v.axles.end(), [](const AxleDef& a) { return a.driven; }))
    root.fail("axle", "at least one axle must be driven");
  v.tyre = read_tyre(root.table("tyre"));
  v.engine = read_engine(root.table("engine"));
  v.transmission = read_transmission(root.table("transmission"), v.engine);
  if (auto d = root.table_if("driveline")) v.driveline = read_driveline(*d, driven_axle_count(v));
  else v.driveline.centre_front_axles = std::max(1, driven_axle_count(v) / 2);
  if (auto s = root.table_if("steering")) v.steering = read_steering(*s);
  if (auto b = root.table_if("brakes")) v.brakes = read_brakes(*b);
  root.finish();
  return v;
}

}  // namespace cabsim::vehicle
