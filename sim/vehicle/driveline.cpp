#include "sim/vehicle/driveline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cabsim::vehicle {

double locking_torque_capacity_nm(const DifferentialDef& def, bool lock_engaged, double input_torque_nm) {
  if (def.kind == DifferentialDef::Kind::locked || (def.lockable && lock_engaged))
    return std::numeric_limits<double>::infinity();
  if (def.kind == DifferentialDef::Kind::open) return 0.0;
  return def.preload_nm + def.locking_coefficient * std::fabs(input_torque_nm);
}

Driveline::Driveline(const VehicleDef& def) {
  std::vector<int> driven;
  for (int a = 0; a < static_cast<int>(def.axles.size()); ++a)
    if (def.axles[static_cast<std::size_t>(a)].driven) driven.push_back(a);
  root_ = build_group(def, driven, true);
  leaf_load_.resize(wheel_of_leaf_.size());
}

Driveline::Ref Driveline::build_axle(const VehicleDef& def, int axle) {
  Node n;
  n.def = def.axles[static_cast<std::size_t>(axle)].differential;
  n.fraction = 0.5;
  n.a = {true, static_cast<int>(wheel_of_leaf_.size())};
  wheel_of_leaf_.push_back(2 * axle);
  n.b = {true, static_cast<int>(wheel_of_leaf_.size())};
  wheel_of_leaf_.push_back(2 * axle + 1);
  nodes_.push_back(n);
  return {false, static_cast<int>(nodes_.size()) - 1};
}

Driveline::Ref Driveline::build_group(const VehicleDef& def, const std::vector<int>& axles, bool centre) {
  if (axles.size() == 1) return build_axle(def, axles.front());
  // The centre differential splits after centre_front_axles; a group's inter-axle differential
  // puts its first axle against the rest (a tandem's through-drive).
  const std::size_t front = centre ? static_cast<std::size_t>(std::clamp<int>(def.driveline.centre_front_axles, 1,
                                                                              static_cast<int>(axles.size()) - 1))
                                   : 1;
  const DifferentialDef& d = centre ? def.driveline.centre : def.driveline.inter_axle;
  const std::vector<int> first(axles.begin(), axles.begin() + static_cast<std::ptrdiff_t>(front));
  const std::vector<int> rest(axles.begin() + static_cast<std::ptrdiff_t>(front), axles.end());
  Node n;
  n.def = d;
  n.fraction = d.front_torque_fraction > 0.0 ? d.front_torque_fraction
                                             : static_cast<double>(front) / static_cast<double>(axles.size());
  n.a = build_group(def, first, false);
  n.b = build_group(def, rest, false);
  nodes_.push_back(n);
  return {false, static_cast<int>(nodes_.size()) - 1};
}

DrivelineLoad Driveline::load(const std::vector<DrivenWheel>& wheels) { return load_of(root_, wheels); }

DrivelineLoad Driveline::load_of(const Ref& r, const std::vector<DrivenWheel>& wheels) {
  if (r.leaf) {
    const DrivenWheel& w = wheels[static_cast<std::size_t>(r.index)];
    DrivelineLoad l{w.omega, w.inertia_kgm2, w.road_torque_nm / w.inertia_kgm2};
    leaf_load_[static_cast<std::size_t>(r.index)] = l;
    return l;
  }
  Node& n = nodes_[static_cast<std::size_t>(r.index)];
  n.load_a = load_of(n.a, wheels);
  n.load_b = load_of(n.b, wheels);
  const double f = n.fraction;
  const DrivelineLoad& a = n.load_a;
  const DrivelineLoad& b = n.load_b;
  DrivelineLoad l;
  l.omega = f * a.omega + (1.0 - f) * b.omega;
  if (n.locked) {
    // Both sides turn as one: the input torque accelerates both inertias together.
    l.inertia_kgm2 = a.inertia_kgm2 + b.inertia_kgm2;
    l.free_accel = (a.inertia_kgm2 * a.free_accel + b.inertia_kgm2 * b.free_accel) / l.inertia_kgm2;
  } else {
    // Open: torque T at the input gives f T and (1 - f) T to the sides, whose speeds combine
    // with the same weights, so 1 / J = f^2 / J_a + (1 - f)^2 / J_b.
    l.inertia_kgm2 = 1.0 / (f * f / a.inertia_kgm2 + (1.0 - f) * (1.0 - f) / b.inertia_kgm2);
    l.free_accel = f * a.free_accel + (1.0 - f) * b.free_accel;
  }
  n.load = l;
  return l;
}

void Driveline::distribute(double input_torque_nm, bool locks, double dt_s, std::vector<double>& wheel_torque_nm) {
  wheel_torque_nm.assign(wheel_of_leaf_.size(), 0.0);
  split(root_, input_torque_nm, locks, dt_s, wheel_torque_nm);
}

void Driveline::split(const Ref& r, double torque, bool locks, double dt, std::vector<double>& out) {
  if (r.leaf) {
    out[static_cast<std::size_t>(r.index)] = torque;
    return;
  }
  Node& n = nodes_[static_cast<std::size_t>(r.index)];
  double ta = n.fraction * torque, tb = (1.0 - n.fraction) * torque;
  const DrivelineLoad& a = n.load_a;
  const DrivelineLoad& b = n.load_b;
  // The torque moved from side a to side b that gives both one speed at the end of the tick.
  const double accel_a = a.free_accel + ta / a.inertia_kgm2, accel_b = b.free_accel + tb / b.inertia_kgm2;
  const double needed = (a.omega - b.omega + dt * (accel_a - accel_b)) / (dt * (1.0 / a.inertia_kgm2 + 1.0 / b.inertia_kgm2));
  // The capacity is on the difference of the output torques, which is twice the moved torque.
  const double capacity = 0.5 * locking_torque_capacity_nm(n.def, locks, torque);
  const double moved = std::clamp(needed, -capacity, capacity);
  n.locked = std::fabs(needed) <= capacity;
  ta -= moved;
  tb += moved;
  split(n.a, ta, locks, dt, out);
  split(n.b, tb, locks, dt, out);
}

bool Driveline::all_locked() const {
  return std::all_of(nodes_.begin(), nodes_.end(), [](const Node& n) { return n.locked; });
}

}  // namespace cabsim::vehicle
