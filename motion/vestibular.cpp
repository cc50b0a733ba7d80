#include "motion/vestibular.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include "sim/core/error.hpp"

namespace cabsim::motion {

namespace {
// (a·s + 1)(b·s + 1), highest power first.
std::vector<double> product(double a, double b) { return {a * b, a + b, 1.0}; }
}  // namespace

TransferFunction canal_transfer(const CanalDef& c) {
  const std::vector<double> two = product(c.adaptation_s, c.long_s);
  // × (τs·s + 1)
  std::vector<double> den{two[0] * c.short_s, two[0] + two[1] * c.short_s, two[1] + two[2] * c.short_s, two[2]};
  return {{c.adaptation_s * c.long_s, 0.0, 0.0}, den};
}

TransferFunction otolith_transfer(const OtolithDef& o) {
  return {{o.gain * o.lead_s, o.gain}, product(o.short_s, o.long_s)};
}

DiscreteSystem discretise_zoh(const TransferFunction& tf, double dt) {
  const auto n = static_cast<Eigen::Index>(tf.den.size()) - 1;
  if (n < 1 || tf.num.size() > tf.den.size() - 1 || tf.den.front() == 0.0)
    throw InputError("vestibular model: a transfer function must be strictly proper");
  // Controllable canonical form of the monic denominator s^n + a[n-1]·s^(n-1) + … + a[0].
  const double lead = tf.den.front();
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i + 1 < n; ++i) a(i, i + 1) = 1.0;
  for (Eigen::Index j = 0; j < n; ++j) a(n - 1, j) = -tf.den[static_cast<std::size_t>(n - j)] / lead;
  Eigen::RowVectorXd c = Eigen::RowVectorXd::Zero(n);
  const auto m = static_cast<Eigen::Index>(tf.num.size());
  for (Eigen::Index j = 0; j < m; ++j) c(j) = tf.num[static_cast<std::size_t>(m - 1 - j)] / lead;
  // Zero-order hold: exp([[A, B], [0, 0]]·dt) = [[Ad, Bd], [0, 1]].
  Eigen::MatrixXd aug = Eigen::MatrixXd::Zero(n + 1, n + 1);
  aug.topLeftCorner(n, n) = a * dt;
  aug(n - 1, n) = dt;  // B = e_n
  const Eigen::MatrixXd e = aug.exp();
  return {e.topLeftCorner(n, n), e.topRightCorner(n, 1), c};
}

double SisoFilter::step(double u) {
  const double y = output();
  x_ = sys_.a * x_ + sys_.b * u;
  return y;
}

void SisoFilter::settle(double u) {
  const auto n = sys_.a.rows();
  x_ = (Eigen::MatrixXd::Identity(n, n) - sys_.a).partialPivLu().solve(sys_.b * u);
}

VestibularModel::VestibularModel(const VestibularDef& def, double dt) {
  const DiscreteSystem oto = discretise_zoh(otolith_transfer(def.otolith), dt);
  const DiscreteSystem scc = discretise_zoh(canal_transfer(def.canal), dt);
  for (auto& f : otolith_) f = SisoFilter(oto);
  for (auto& f : canal_) f = SisoFilter(scc);
}

Perception VestibularModel::step(const Vec3& specific_force, const Vec3& angular_velocity) {
  Perception p;
  for (int i = 0; i < 3; ++i) {
    const auto k = static_cast<std::size_t>(i);
    p.specific_force[i] = otolith_[k].step(specific_force[i]);
    p.angular_velocity[i] = canal_[k].step(angular_velocity[i]);
  }
  return p;
}

void VestibularModel::settle(const Vec3& specific_force, const Vec3& angular_velocity) {
  for (int i = 0; i < 3; ++i) {
    const auto k = static_cast<std::size_t>(i);
    otolith_[k].settle(specific_force[i]);
    canal_[k].settle(angular_velocity[i]);
  }
}

Vec3 LeverArm::step(const Vec3& f, const Vec3& w) {
  const Vec3 alpha = first_ ? Vec3::Zero() : Vec3((w - w_prev_) / dt_);
  first_ = false;
  w_prev_ = w;
  // a_head = a_origin + α × r + ω × (ω × r); gravity is the same at both points.
  return f + alpha.cross(r_) + w.cross(w.cross(r_));
}

}  // namespace cabsim::motion
