#include "motion/cueing.hpp"

#include <algorithm>
#include <cmath>

#include "sim/core/constants.hpp"

namespace cabsim::motion {

namespace {
bool finite(const Vec3& v) { return v.allFinite(); }
bool same_platform(const MotionSettings& a, const MotionSettings& b) {
  const auto& ga = a.geometry;
  const auto& gb = b.geometry;
  for (std::size_t i = 0; i < 6; ++i)
    if (ga.base_joints[i] != gb.base_joints[i] || ga.platform_joints[i] != gb.platform_joints[i]) return false;
  const auto& sa = a.safety;
  const auto& sb = b.safety;
  return ga.neutral_z == gb.neutral_z && ga.min_length == gb.min_length && ga.max_length == gb.max_length &&
         ga.max_speed == gb.max_speed && ga.max_accel == gb.max_accel && sa.end_margin == sb.end_margin &&
         sa.soft_zone == sb.soft_zone && sa.park_length == sb.park_length && sa.ramp_speed == sb.ramp_speed &&
         sa.blend_s == sb.blend_s && sa.estop_speed_scale == sb.estop_speed_scale && a.cueing == b.cueing;
}
}  // namespace

void FeltMotion::step(const Pose& p, Vec3& specific_force, Vec3& angular_velocity) {
  Vec3 accel = Vec3::Zero();
  Vec3 euler_rate = Vec3::Zero();
  if (history_ >= 1)
    euler_rate = Vec3(p.roll - p1_.roll, p.pitch - p1_.pitch, p.yaw - p1_.yaw) / dt_;
  if (history_ >= 2)
    accel = Vec3(p.x - 2 * p1_.x + p2_.x, p.y - 2 * p1_.y + p2_.y, p.z - 2 * p1_.z + p2_.z) / (dt_ * dt_);
  const Eigen::Matrix3d r = rotation(p.roll, p.pitch, p.yaw);
  specific_force = r.transpose() * (accel + Vec3(0.0, 0.0, g_));
  // Body rates from Z-Y-X Euler angle rates.
  const double sr = std::sin(p.roll), cr = std::cos(p.roll), sp = std::sin(p.pitch), cp = std::cos(p.pitch);
  angular_velocity = Vec3(euler_rate[0] - euler_rate[2] * sp, euler_rate[1] * cr + euler_rate[2] * cp * sr,
                          -euler_rate[1] * sr + euler_rate[2] * cp * cr);
  p2_ = p1_;
  p1_ = p;
  if (history_ < 2) ++history_;
}

MotionCueing::MotionCueing(const MotionSettings& settings, double dt)
    : settings_(settings),
      dt_(dt),
      washout_(settings.washout, dt),
      envelope_(settings.geometry, settings.safety, dt),
      felt_(dt, standard_gravity_mps2) {
  frame_.lengths = envelope_.output().lengths;
  frame_.pose = envelope_.output().pose;
  make_mpc();
}

void MotionCueing::make_mpc() {
  mpc_.reset();
  if (settings_.cueing.algorithm == CueingAlgorithm::mpc)
    mpc_.emplace(settings_.cueing.mpc, VestibularDef{}, HeadDef{}, settings_.geometry, settings_.safety, dt_);
  mpc_share_ = 1.0;
}

Pose MotionCueing::command(const WashoutInput& in) {
  const WashoutOutput w = washout_.step(in);
  if (!mpc_) return w.pose;
  const MpcStep m = mpc_->step(in);
  ++mpc_stats_.solves;
  if (!m.solved) ++mpc_stats_.fallbacks;
  if (m.late) ++mpc_stats_.late;
  mpc_stats_.max_iterations = std::max(mpc_stats_.max_iterations, m.iterations);
  if (mpc_stats_.solve_s.size() < 1000000) mpc_stats_.solve_s.push_back(m.solve_s);
  const double rate = dt_ / settings_.cueing.mpc.fallback_blend_s;
  mpc_share_ = std::clamp(mpc_share_ + (m.solved ? rate : -rate), 0.0, 1.0);
  const Eigen::Matrix<double, 6, 1> blended = mpc_share_ * m.pose.vector() + (1.0 - mpc_share_) * w.pose.vector();
  return Pose::from(blended);
}

bool MotionCueing::reload(const MotionSettings& settings) {
  washout_.reload(settings.washout);
  if (same_platform(settings, settings_)) {
    settings_.washout = settings.washout;
    settings_.safety.engage_on_start = settings.safety.engage_on_start;
    return true;
  }
  pending_ = settings;
  return false;
}

const MotionFrame& MotionCueing::step(double time_s, const WashoutInput& in) {
  if (pending_ && envelope_.state() == PlatformState::parked) {
    settings_ = *pending_;
    pending_.reset();
    envelope_ = SafetyEnvelope(settings_.geometry, settings_.safety, dt_);
    make_mpc();
  }
  const bool valid = finite(in.specific_force) && finite(in.angular_velocity);
  const PlatformState state = envelope_.state();
  const bool cueing = state == PlatformState::engaged || state == PlatformState::parking;
  // The filters start from rest when the cue is faded in, so no stale state jolts the driver.
  if (state == PlatformState::engaging) {
    washout_.reset();
    if (mpc_) mpc_->reset();
  }
  if (valid && cueing) {
    const Pose c = command(in);
    envelope_.step(&c);
  } else if (!valid) {
    const Pose bad{std::nan(""), 0, 0, 0, 0, 0};
    envelope_.step(&bad);
  } else {
    envelope_.step(nullptr);
  }
  const EnvelopeOutput& e = envelope_.output();
  frame_.time_s = time_s;
  frame_.state = e.state;
  frame_.pose = e.pose;
  frame_.lengths = e.lengths;
  frame_.velocities = e.velocities;
  felt_.step(e.pose, frame_.felt_specific_force, frame_.felt_angular_velocity);
  return frame_;
}

}  // namespace cabsim::motion
