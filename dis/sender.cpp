#include "dis/sender.hpp"

#include <algorithm>
#include <cmath>

namespace cabsim::dis {

namespace {
constexpr double kPi = 3.14159265358979323846;
std::array<float, 3> floats(const Eigen::Vector3d& v) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}
Eigen::Vector3d vec(const std::array<float, 3>& v) { return {v[0], v[1], v[2]}; }
}  // namespace

KinematicState to_dis(const LocalFrame& frame, const OwnVehicle& v) {
  KinematicState s;
  s.position_m = frame.to_ecef(v.position_m);
  s.velocity_mps = frame.vector_to_ecef(v.velocity_mps);
  s.acceleration_mps2 = frame.vector_to_ecef(v.acceleration_mps2);
  s.angular_velocity_rad_s = rates_vehicle_to_dis(v.rates_rad_s);
  s.body_to_world = rotation_of(frame.attitude_to_dis(v.roll_rad, v.pitch_rad, v.yaw_rad));
  s.algorithm = 4;
  return s;
}

void fill_kinematics(const KinematicState& s, EntityStatePdu& pdu) {
  pdu.location_m = {s.position_m.x(), s.position_m.y(), s.position_m.z()};
  pdu.velocity_mps = floats(s.velocity_mps);
  pdu.acceleration_mps2 = floats(s.acceleration_mps2);
  pdu.angular_velocity_rad_s = floats(s.angular_velocity_rad_s);
  const DisEuler e = euler_of(s.body_to_world);
  pdu.orientation_rad = {static_cast<float>(e.psi), static_cast<float>(e.theta), static_cast<float>(e.phi)};
  pdu.dead_reckoning = static_cast<std::uint8_t>(s.algorithm);
}

KinematicState kinematics_of(const EntityStatePdu& pdu) {
  KinematicState s;
  s.position_m = {pdu.location_m[0], pdu.location_m[1], pdu.location_m[2]};
  s.velocity_mps = vec(pdu.velocity_mps);
  s.acceleration_mps2 = vec(pdu.acceleration_mps2);
  s.angular_velocity_rad_s = vec(pdu.angular_velocity_rad_s);
  s.body_to_world = rotation_of({pdu.orientation_rad[0], pdu.orientation_rad[1], pdu.orientation_rad[2]});
  s.algorithm = pdu.dead_reckoning;
  return s;
}

double orientation_difference_rad(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double c = 0.5 * ((a.transpose() * b).trace() - 1.0);
  return std::acos(std::clamp(c, -1.0, 1.0));
}

bool SendPolicy::due(const KinematicState& truth, double t_s) const {
  if (!last_) return true;
  const double dt = t_s - last_t_s_;
  if (dt >= thresholds_.heartbeat_s) return true;
  const Extrapolated guess = dead_reckon(*last_, dt);
  if ((guess.position_m - truth.position_m).norm() > thresholds_.position_m) return true;
  return orientation_difference_rad(guess.body_to_world, truth.body_to_world) > thresholds_.orientation_deg * kPi / 180.0;
}

}  // namespace cabsim::dis
