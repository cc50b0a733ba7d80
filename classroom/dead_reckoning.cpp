#include "classroom/dead_reckoning.hpp"

#include <algorithm>
#include <cmath>

namespace cabsim::classroom {

double wrapped_angle_rad(double a) {
  a = std::remainder(a, 2.0 * M_PI);
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}

Pose DeadReckoning::extrapolated(double t_s) const {
  const double age = std::max(0.0, age_at(t_s));
  const double tv = std::min(age, def_.max_velocity_horizon_s);
  const double ta = std::min(age, def_.max_acceleration_horizon_s);
  const EntityState& s = sample_;
  Pose p;
  // Position: the velocity over tv, and the acceleration's ½at² only over ta, then its velocity
  // change carried on (a braking cab is not extrapolated into reverse for long).
  auto axis = [&](double x, double v, double a) { return x + v * tv + a * ta * (0.5 * ta + (tv - ta)); };
  p.position_m = {axis(s.position_m.x, s.velocity_mps.x, s.acceleration_mps2.x),
                  axis(s.position_m.y, s.velocity_mps.y, s.acceleration_mps2.y),
                  axis(s.position_m.z, s.velocity_mps.z, s.acceleration_mps2.z)};
  // Attitude: the yaw by the yaw rate (body rates are near the Euler rates for a vehicle on the
  // ground); roll and pitch hold, they oscillate about a mean and extrapolated would overshoot.
  p.attitude_rad = {s.attitude_rad.x, s.attitude_rad.y, s.attitude_rad.z + s.angular_velocity_rad_s.z * tv};
  return p;
}

void DeadReckoning::correct(const EntityState& sample, double age_s, double now_s) {
  const bool first = !has_sample_;
  const Pose before = first ? Pose{} : pose_at(now_s);
  sample_ = sample;
  has_sample_ = true;
  applied_at_s_ = now_s;
  sample_age_s_ = std::max(0.0, age_s);
  if (first) {
    offset_position_m_ = {};
    offset_attitude_rad_ = {};
    return;
  }
  const Pose after = extrapolated(now_s);
  offset_position_m_ = {before.position_m.x - after.position_m.x, before.position_m.y - after.position_m.y,
                        before.position_m.z - after.position_m.z};
  offset_attitude_rad_ = {wrapped_angle_rad(before.attitude_rad.x - after.attitude_rad.x),
                          wrapped_angle_rad(before.attitude_rad.y - after.attitude_rad.y),
                          wrapped_angle_rad(before.attitude_rad.z - after.attitude_rad.z)};
}

Pose DeadReckoning::pose_at(double t_s) const {
  Pose p = extrapolated(t_s);
  const double left = def_.blend_s > 0.0 ? std::clamp(1.0 - (t_s - applied_at_s_) / def_.blend_s, 0.0, 1.0) : 0.0;
  p.position_m.x += left * offset_position_m_.x;
  p.position_m.y += left * offset_position_m_.y;
  p.position_m.z += left * offset_position_m_.z;
  p.attitude_rad.x += left * offset_attitude_rad_.x;
  p.attitude_rad.y += left * offset_attitude_rad_.y;
  p.attitude_rad.z = wrapped_angle_rad(p.attitude_rad.z + left * offset_attitude_rad_.z);
  return p;
}

}  // namespace cabsim::classroom
