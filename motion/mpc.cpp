#include "motion/mpc.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "sim/core/constants.hpp"

namespace cabsim::motion {

namespace {
constexpr int kPose = 0, kVel = 6, kOto = 12, kCanal = 18;

// Equal blocks (the last takes what does not divide evenly). Blocks growing from one step at the
// front were tried: the short front blocks left the QP ill-conditioned (most solves unconverged).
std::vector<int> block_starts(int n, int m) {
  std::vector<int> start;
  for (int b = 0; b <= m; ++b) start.push_back(static_cast<int>(std::lround(static_cast<double>(n) * b / m)));
  return start;
}

QpSettings qp_settings(const MpcDef& d) {
  QpSettings s;
  s.max_iterations = d.max_iterations;
  return s;
}
}  // namespace

MpcCueing::MpcCueing(const MpcDef& def, const VestibularDef& vestibular, const HeadDef& head,
                     const PlatformGeometry& geometry, const SafetyDef& safety, double dt)
    : def_(def), geometry_(geometry), dt_(dt), qp_(qp_settings(def)) {
  // Plan inside the stroke that the envelope leaves unbent: clear of the margin and the soft zone.
  lower_ = geometry.min_length + safety.end_margin + safety.soft_zone;
  upper_ = geometry.max_length - safety.end_margin - safety.soft_zone;
  horizon_ = std::max(def.blocks, static_cast<int>(std::ceil(def.horizon_s / dt - 1e-9)));
  block_start_ = block_starts(horizon_, def.blocks);
  for (int b = 0; b < def.blocks; ++b)
    for (int k = block_start_[static_cast<std::size_t>(b)]; k < block_start_[static_cast<std::size_t>(b) + 1]; ++k)
      block_of_step_.push_back(b);

  const DiscreteSystem oto = discretise_zoh(otolith_transfer(vestibular.otolith), dt);
  const DiscreteSystem scc = discretise_zoh(canal_transfer(vestibular.canal), dt);
  const double g = standard_gravity_mps2;
  a_ = Eigen::MatrixXd::Zero(kPlatformStates, kPlatformStates);
  b_ = Eigen::MatrixXd::Zero(kPlatformStates, kInputs);
  c_ = Eigen::MatrixXd::Zero(6, kPlatformStates);
  a_.block(kPose, kPose, 6, 6).setIdentity();
  a_.block(kPose, kVel, 6, 6) = dt * Eigen::MatrixXd::Identity(6, 6);
  a_.block(kVel, kVel, 6, 6).setIdentity();
  b_.block(kPose, 0, 6, 6) = 0.5 * dt * dt * Eigen::MatrixXd::Identity(6, 6);
  b_.block(kVel, 0, 6, 6) = dt * Eigen::MatrixXd::Identity(6, 6);
  // What the head feels, linearised: f = a + the tilt's share of gravity + the lever arm (ISO 8855: a positive pitch,
  // nose down, puts −g·θ on x; a positive roll +g·φ on y); ω = the Euler rates over the step.
  Eigen::MatrixXd fx = Eigen::MatrixXd::Zero(3, kPlatformStates), fa = Eigen::MatrixXd::Zero(3, kInputs);
  fa.block(0, 0, 3, 3).setIdentity();
  fx(0, kPose + 4) = -g;
  fx(1, kPose + 3) = g;
  // The head's lever arm: α × r (the centripetal ω × (ω × r) is second order, left out).
  const Vec3 r = head.position;
  for (int axis = 0; axis < 3; ++axis) {
    const Vec3 unit = Vec3(Vec3::Unit(axis)).cross(r);
    for (int i = 0; i < 3; ++i) fa(i, 3 + axis) += unit[i];
  }
  Eigen::MatrixXd wx = Eigen::MatrixXd::Zero(3, kPlatformStates), wa = Eigen::MatrixXd::Zero(3, kInputs);
  wx.block(0, kVel + 3, 3, 3).setIdentity();
  wa.block(0, 3, 3, 3) = 0.5 * dt * Eigen::MatrixXd::Identity(3, 3);
  av_ = Eigen::MatrixXd::Zero(kVehicleStates, kVehicleStates);
  bv_ = Eigen::MatrixXd::Zero(kVehicleStates, kInputs);
  cv_ = Eigen::MatrixXd::Zero(6, kVehicleStates);
  for (int i = 0; i < 3; ++i) {
    const int o = kOto + 2 * i, c = kCanal + 3 * i;
    a_.block(o, o, 2, 2) = oto.a;
    a_.block(o, 0, 2, kPlatformStates) += oto.b * fx.row(i);
    b_.block(o, 0, 2, kInputs) = oto.b * fa.row(i);
    a_.block(c, c, 3, 3) = scc.a;
    a_.block(c, 0, 3, kPlatformStates) += scc.b * wx.row(i);
    b_.block(c, 0, 3, kInputs) = scc.b * wa.row(i);
    c_.block(i, o, 1, 2) = oto.c;
    c_.block(3 + i, c, 1, 3) = scc.c;
    // The vehicle: otoliths on the specific force's deviation from 1 g, canals on the rates.
    av_.block(2 * i, 2 * i, 2, 2) = oto.a;
    bv_.block(2 * i, i, 2, 1) = oto.b;
    cv_.block(i, 2 * i, 1, 2) = oto.c;
    av_.block(6 + 3 * i, 6 + 3 * i, 3, 3) = scc.a;
    bv_.block(6 + 3 * i, 3 + i, 3, 1) = scc.b;
    cv_.block(3 + i, 6 + 3 * i, 1, 3) = scc.c;
  }
  build_prediction();
  reset();
}

void MpcCueing::build_prediction() {
  const int n = horizon_, m = def_.blocks, nu = kInputs * m;
  Eigen::MatrixXd phi_y(6 * n, kPlatformStates), gamma_y(6 * n, nu), psi_y(6 * n, kVehicleStates), theta_y(6 * n, kInputs);
  phi_pose_.resize(6 * m, kPlatformStates);
  gamma_pose_.resize(6 * m, nu);
  phi_vel_.resize(6 * m, kPlatformStates);
  gamma_vel_.resize(6 * m, nu);
  Eigen::MatrixXd power = Eigen::MatrixXd::Identity(kPlatformStates, kPlatformStates);
  Eigen::MatrixXd forced = Eigen::MatrixXd::Zero(kPlatformStates, nu);
  Eigen::MatrixXd power_v = Eigen::MatrixXd::Identity(kVehicleStates, kVehicleStates);
  Eigen::MatrixXd held_v = Eigen::MatrixXd::Zero(kVehicleStates, kInputs);
  for (int k = 1; k <= n; ++k) {
    const int blk = block_of_step_[static_cast<std::size_t>(k - 1)];  // the block of the input applied at step k − 1
    forced = a_ * forced;
    forced.middleCols(kInputs * blk, kInputs) += b_;
    power = a_ * power;
    held_v = av_ * held_v + bv_;
    power_v = av_ * power_v;
    phi_y.middleRows(6 * (k - 1), 6) = c_ * power;
    gamma_y.middleRows(6 * (k - 1), 6) = c_ * forced;
    psi_y.middleRows(6 * (k - 1), 6) = cv_ * power_v;
    theta_y.middleRows(6 * (k - 1), 6) = cv_ * held_v;
    if (k == block_start_[static_cast<std::size_t>(block_of_step_[static_cast<std::size_t>(k - 1)]) + 1]) {
      const int b = block_of_step_[static_cast<std::size_t>(k - 1)];
      phi_pose_.middleRows(6 * b, 6) = power.middleRows(kPose, 6);
      gamma_pose_.middleRows(6 * b, 6) = forced.middleRows(kPose, 6);
      phi_vel_.middleRows(6 * b, 6) = power.middleRows(kVel, 6);
      gamma_vel_.middleRows(6 * b, 6) = forced.middleRows(kVel, 6);
    }
  }
  // Weights per sample, averaged over the horizon and the blocks so that they do not scale with them.
  Eigen::VectorXd wy(6 * n);
  for (int k = 0; k < n; ++k)
    for (int i = 0; i < 6; ++i) wy(6 * k + i) = (i < 3 ? def_.weight_specific_force : def_.weight_angular_velocity) / n;
  Eigen::VectorXd wp(6 * m);
  for (int b = 0; b < m; ++b)
    for (int i = 0; i < 6; ++i) wp(6 * b + i) = (i == 3 || i == 4 ? def_.weight_tilt : def_.weight_position) / m;
  const double wv = def_.weight_velocity / m;
  const Eigen::MatrixXd gy = gamma_y.transpose() * wy.asDiagonal();
  const Eigen::MatrixXd gp = gamma_pose_.transpose() * wp.asDiagonal();
  hessian_ = gy * gamma_y + gp * gamma_pose_ + wv * gamma_vel_.transpose() * gamma_vel_;
  hessian_.diagonal().array() += def_.weight_acceleration / m;
  grad_x_ = gy * phi_y + gp * phi_pose_ + wv * gamma_vel_.transpose() * phi_vel_;
  grad_v_ = gy * psi_y;
  grad_u_ = gy * theta_y;
}

void MpcCueing::reset() {
  x_ = Eigen::VectorXd::Zero(kPlatformStates);
  xv_ = Eigen::VectorXd::Zero(kVehicleStates);
  plan_ = Eigen::VectorXd::Zero(kInputs * def_.blocks);
  duals_.resize(0);
  plan_age_ = 0;
}

MpcCueing::Problem MpcCueing::problem(const WashoutInput& in) const {
  const int m = def_.blocks, nu = kInputs * m;
  Eigen::Matrix<double, 6, 1> uv;
  uv << in.specific_force.x(), in.specific_force.y(), in.specific_force.z() - standard_gravity_mps2,
      in.angular_velocity.x(), in.angular_velocity.y(), in.angular_velocity.z();
  Problem pr;
  pr.p = hessian_;
  pr.q = grad_x_ * x_ - grad_v_ * xv_ - grad_u_ * uv;
  // Leg lengths, speeds and accelerations, linearised about the pose now.
  const Pose now = Pose::from(x_.segment<6>(kPose));
  const Eigen::Matrix<double, 6, 6> jac = length_jacobian(geometry_, now);
  const Lengths l0 = inverse_kinematics(geometry_, now);
  Eigen::Matrix<double, 6, 1> l0v;
  for (int i = 0; i < 6; ++i) l0v(i) = l0[static_cast<std::size_t>(i)];
  const double vmax = def_.limit_share * geometry_.max_speed, amax = def_.limit_share * geometry_.max_accel;
  pr.a.resize(18 * m, nu);
  pr.l.resize(18 * m);
  pr.u.resize(18 * m);
  const Eigen::VectorXd x0 = x_;
  for (int b = 0; b < m; ++b) {
    const int r = 18 * b;
    pr.a.middleRows(r, 6) = jac * gamma_pose_.middleRows(6 * b, 6);
    const Eigen::Matrix<double, 6, 1> free_len = l0v + jac * (phi_pose_.middleRows(6 * b, 6) * x0 - x0.segment<6>(kPose));
    pr.l.segment(r, 6) = Eigen::VectorXd::Constant(6, lower_) - free_len;
    pr.u.segment(r, 6) = Eigen::VectorXd::Constant(6, upper_) - free_len;
    pr.a.middleRows(r + 6, 6) = jac * gamma_vel_.middleRows(6 * b, 6);
    const Eigen::Matrix<double, 6, 1> free_vel = jac * (phi_vel_.middleRows(6 * b, 6) * x0);
    pr.l.segment(r + 6, 6) = Eigen::VectorXd::Constant(6, -vmax) - free_vel;
    pr.u.segment(r + 6, 6) = Eigen::VectorXd::Constant(6, vmax) - free_vel;
    pr.a.middleRows(r + 12, 6).setZero();
    pr.a.block(r + 12, kInputs * b, 6, 6) = jac;
    pr.l.segment(r + 12, 6).setConstant(-amax);
    pr.u.segment(r + 12, 6).setConstant(amax);
  }
  return pr;
}

MpcStep MpcCueing::step(const WashoutInput& in) {
  const auto start = std::chrono::steady_clock::now();
  const Problem pr = problem(in);
  const QpResult r = qp_.solve(pr.p, pr.q, pr.a, pr.l, pr.u, plan_, duals_);
  MpcStep out;
  out.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.iterations = r.iterations;
  out.late = def_.deadline_ms > 0.0 && out.solve_s * 1000.0 > def_.deadline_ms;
  out.solved = r.solved && !out.late;
  Eigen::Matrix<double, 6, 1> accel;
  if (out.solved) {
    plan_ = r.x;
    duals_ = r.y;
    plan_age_ = 0;
    accel = plan_.head<6>();
  } else {
    // The last good plan continues; past its horizon the platform slows to rest (0.5 s).
    const int blk = plan_age_ < horizon_ ? block_of_step_[static_cast<std::size_t>(plan_age_)] : def_.blocks;
    accel = blk < def_.blocks ? Eigen::Matrix<double, 6, 1>(plan_.segment<6>(kInputs * blk))
                              : Eigen::Matrix<double, 6, 1>(-x_.segment<6>(kVel) / 0.5);
  }
  ++plan_age_;
  Eigen::Matrix<double, 6, 1> uv;
  uv << in.specific_force.x(), in.specific_force.y(), in.specific_force.z() - standard_gravity_mps2,
      in.angular_velocity.x(), in.angular_velocity.y(), in.angular_velocity.z();
  x_ = a_ * x_ + b_ * accel;
  xv_ = av_ * xv_ + bv_ * uv;
  out.pose = Pose::from(x_.segment<6>(kPose));
  return out;
}

}  // namespace cabsim::motion
