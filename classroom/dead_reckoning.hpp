#pragma once
// Where a remote cab is between its samples (DIS's dead reckoning, second order): from its last
// sample's position, velocity and acceleration, and, when a new sample corrects the estimate, the
// difference blended away over blend_s rather than jumped (a 100 ms gap at 60 Hz is six frames).
// Pure: a function of the samples given and the time asked, so a replay recomputes it exactly.
#include "classroom/samples.hpp"

namespace cabsim::classroom {

struct DeadReckoningDef {
  double blend_s = 0.2;            // a correction is gone after this long (linear)
  double max_velocity_horizon_s = 1.0;     // beyond this age the pose holds (a stale cab stops)
  double max_acceleration_horizon_s = 0.25;  // the acceleration term only this far (it grows as t²)
};

struct Pose {
  Vec3 position_m;
  Vec3 attitude_rad;  // roll, pitch, yaw
};

class DeadReckoning {
public:
  explicit DeadReckoning(const DeadReckoningDef& def = {}) : def_(def) {}
  // A new sample, taken at `now_s` of the receiver's time, `age_s` old when it arrived (its
  // pose is of now_s - age_s). The first sets the pose; later ones blend from where the old
  // estimate had the cab now.
  void correct(const EntityState& sample, double age_s, double now_s);
  // The pose at the receiver's time `t_s` (>= the last correction's).
  Pose pose_at(double t_s) const;
  bool has_sample() const { return has_sample_; }
  const EntityState& sample() const { return sample_; }
  // The sample's age at `t_s`: how old the pose it extrapolates from is.
  double age_at(double t_s) const { return sample_age_s_ + (t_s - applied_at_s_); }

private:
  Pose extrapolated(double t_s) const;
  DeadReckoningDef def_;
  EntityState sample_;
  bool has_sample_ = false;
  double applied_at_s_ = 0.0;  // receiver time of the last correction
  double sample_age_s_ = 0.0;  // its age then
  Vec3 offset_position_m_, offset_attitude_rad_;  // estimate minus extrapolation at the correction
};

// An angle difference in (-pi, pi].
double wrapped_angle_rad(double a);

}  // namespace cabsim::classroom
