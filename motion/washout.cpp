#include "motion/washout.hpp"

#include <algorithm>
#include <cmath>

#include "sim/core/constants.hpp"

namespace cabsim::motion {

namespace {
double lerp(double a, double b, double t) { return a + (b - a) * t; }

// Every field of washout_fields() from a toward b.
WashoutParams blend(WashoutParams a, WashoutParams b, double t) {
  WashoutParams p = b;
  for (const WashoutField& f : washout_fields()) f.of(p) = lerp(f.of(a), f.of(b), t);
  return p;
}

// Moves `value` toward `target` by at most `max_step`.
double rate_limited(double value, double target, double max_step) {
  return value + std::clamp(target - value, -max_step, max_step);
}
}  // namespace

ClassicalWashout::ClassicalWashout(const WashoutParams& params, double dt)
    : current_(params), from_(params), to_(params), dt_(dt) {
  design();
}

void ClassicalWashout::design() {
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& t = current_.translation[i];
    hp2_[i].design_high_pass2(t.hp_omega, t.hp_zeta, dt_);
    hp1_[i].design_high_pass1(t.hp_break, dt_);
    vel_[i].design_integrator(dt_);
    pos_[i].design_integrator(dt_);
    const auto& r = current_.rotation[i];
    rot_hp_[i].design_high_pass2(r.hp_omega, r.hp_zeta, dt_);
    rot_int_[i].design_integrator(dt_);
  }
  for (auto& f : tilt_lp_) f.design_low_pass2(current_.tilt.lp_omega, current_.tilt.lp_zeta, dt_);
}

void ClassicalWashout::reset() {
  for (auto* bank : {&hp2_, &hp1_, &vel_, &pos_, &rot_hp_, &rot_int_})
    for (auto& f : *bank) f.reset();
  for (auto& f : tilt_lp_) f.reset();
  tilt_roll_ = tilt_pitch_ = 0.0;
  last_ = {};
}

void ClassicalWashout::reload(const WashoutParams& params, double blend_s) {
  from_ = current_;
  to_ = params;
  blend_total_s_ = blend_left_s_ = std::max(blend_s, dt_);
}

WashoutOutput ClassicalWashout::step(const WashoutInput& in) {
  if (blend_left_s_ > 0.0) {
    blend_left_s_ = std::max(0.0, blend_left_s_ - dt_);
    current_ = blend(from_, to_, 1.0 - blend_left_s_ / blend_total_s_);
    design();  // coefficients change, filter states stay: outputs stay continuous
  }
  const WashoutParams& p = current_;
  const double g = standard_gravity_mps2;

  // Scale and limit the deviation from 1 g at rest, per axis.
  Vec3 f_scaled;
  for (int i = 0; i < 3; ++i) {
    const double rest = i == 2 ? g : 0.0;
    const auto& c = p.translation[static_cast<std::size_t>(i)];
    f_scaled[i] = rest + smooth_limit(c.scale * (in.specific_force[i] - rest), c.limit);
  }
  // Into the base frame with the simulator's attitude, then remove gravity (Reid & Nahon's L_IS).
  const Vec3 accel = rotation(last_.roll, last_.pitch, last_.yaw) * f_scaled - Vec3(0.0, 0.0, g);
  std::array<double, 3> position{};
  for (std::size_t i = 0; i < 3; ++i) {
    const double a_hp = hp1_[i].step(hp2_[i].step(accel[static_cast<Eigen::Index>(i)]));
    position[i] = pos_[i].step(vel_[i].step(a_hp));
  }

  // Tilt coordination: gravity's share of the sustained cue.
  const double f_lp_x = tilt_lp_[0].step(p.tilt.scale * in.specific_force.x());
  const double f_lp_y = tilt_lp_[1].step(p.tilt.scale * in.specific_force.y());
  const double limit = p.tilt.angle_limit;
  // Pitch up (negative in ISO 8855) tilts gravity onto +x; roll left side up puts it onto +y.
  const double pitch_target = std::clamp(-std::atan(f_lp_x / g), -limit, limit);
  const double roll_target = std::clamp(std::atan(f_lp_y / g), -limit, limit);
  const double max_step = p.tilt.rate_limit * dt_;
  WashoutOutput out;
  const double new_pitch = rate_limited(tilt_pitch_, pitch_target, max_step);
  const double new_roll = rate_limited(tilt_roll_, roll_target, max_step);
  out.tilt_pitch_rate = (new_pitch - tilt_pitch_) / dt_;
  out.tilt_roll_rate = (new_roll - tilt_roll_) / dt_;
  tilt_pitch_ = new_pitch;
  tilt_roll_ = new_roll;

  std::array<double, 3> angle{};
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& r = p.rotation[i];
    const double rate = smooth_limit(r.scale * in.angular_velocity[static_cast<Eigen::Index>(i)], r.limit);
    angle[i] = rot_int_[i].step(rot_hp_[i].step(rate));
  }

  out.pose = Pose{position[0], position[1], position[2], angle[0] + tilt_roll_, angle[1] + tilt_pitch_, angle[2]};
  out.tilt_roll = tilt_roll_;
  out.tilt_pitch = tilt_pitch_;
  last_ = out.pose;
  return out;
}

}  // namespace cabsim::motion
