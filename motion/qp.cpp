#include "motion/qp.hpp"

#include <algorithm>
#include <cmath>

namespace cabsim::motion {

QpResult DenseQp::solve(const Eigen::MatrixXd& p, const Eigen::VectorXd& q, const Eigen::MatrixXd& a_in,
                        const Eigen::VectorXd& l_in, const Eigen::VectorXd& u_in, const Eigen::VectorXd& warm_x,
                        const Eigen::VectorXd& warm_y) {
  const QpSettings& s = settings_;
  const auto n = p.rows(), m = a_in.rows();
  // Row scaling: every constraint of unit size, so one ρ suits them all.
  Eigen::VectorXd row_scale(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    const double norm = a_in.row(i).lpNorm<Eigen::Infinity>();
    row_scale(i) = norm > 0.0 ? 1.0 / norm : 1.0;
  }
  const Eigen::MatrixXd a = row_scale.asDiagonal() * a_in;
  const Eigen::VectorXd l = row_scale.cwiseProduct(l_in), u = row_scale.cwiseProduct(u_in);

  const Eigen::MatrixXd ata = a.transpose() * a;
  // The last solve's ρ suits the next problem of a sequence (the cueing's) best.
  double& rho = rho_;
  if (!(rho > 0.0)) rho = s.rho;
  const auto factorise = [&] {
    Eigen::MatrixXd k = p + rho * ata;
    k.diagonal().array() += s.sigma;
    llt_.compute(k);
  };
  factorise();

  QpResult r;
  r.x = warm_x.size() == n ? warm_x : Eigen::VectorXd::Zero(n);
  Eigen::VectorXd y = warm_y.size() == m ? Eigen::VectorXd(warm_y.cwiseQuotient(row_scale)) : Eigen::VectorXd::Zero(m);
  Eigen::VectorXd z = (a * r.x).cwiseMax(l).cwiseMin(u);
  Eigen::VectorXd x_tilde(n), z_tilde(m), z_prev(m), rhs(n);
  for (int it = 1; it <= s.max_iterations; ++it) {
    rhs = s.sigma * r.x - q;
    rhs.noalias() += a.transpose() * (rho * z - y);
    x_tilde = llt_.solve(rhs);
    z_tilde.noalias() = a * x_tilde;
    r.x = s.alpha * x_tilde + (1.0 - s.alpha) * r.x;
    z_prev = z;
    const Eigen::VectorXd z_relaxed = s.alpha * z_tilde + (1.0 - s.alpha) * z_prev;
    z = (z_relaxed + y / rho).cwiseMax(l).cwiseMin(u);
    y += rho * (z_relaxed - z);
    r.iterations = it;
    if (it % s.check_every != 0 && it != s.max_iterations) continue;
    const Eigen::VectorXd ax = a * r.x;
    const Eigen::VectorXd px = p * r.x;
    const Eigen::VectorXd aty = a.transpose() * y;
    r.primal_residual = (ax - z).lpNorm<Eigen::Infinity>();
    r.dual_residual = (px + q + aty).lpNorm<Eigen::Infinity>();
    const double eps_primal = s.eps_abs + s.eps_rel * std::max(ax.lpNorm<Eigen::Infinity>(), z.lpNorm<Eigen::Infinity>());
    const double eps_dual = s.eps_abs + s.eps_rel * std::max({px.lpNorm<Eigen::Infinity>(), aty.lpNorm<Eigen::Infinity>(),
                                                              q.lpNorm<Eigen::Infinity>()});
    if (r.primal_residual <= eps_primal && r.dual_residual <= eps_dual) {
      r.solved = true;
      break;
    }
    // OSQP's step-size rule: ρ by the balance of the two residuals, each relative to its scale;
    // refactorised only when it moves by more than five times (the factorisation is the dear part).
    const double primal = r.primal_residual / std::max({ax.lpNorm<Eigen::Infinity>(), z.lpNorm<Eigen::Infinity>(), 1e-12});
    const double dual = r.dual_residual / std::max({px.lpNorm<Eigen::Infinity>(), aty.lpNorm<Eigen::Infinity>(),
                                                    q.lpNorm<Eigen::Infinity>(), 1e-12});
    const double proposed = std::clamp(rho * std::sqrt(std::max(primal, 1e-12) / std::max(dual, 1e-12)), 1e-6, 1e6);
    if (proposed > 5.0 * rho || proposed < 0.2 * rho) {
      rho = proposed;
      factorise();
    }
  }
  r.y = y.cwiseProduct(row_scale);
  return r;
}

}  // namespace cabsim::motion
