#pragma once
// A small dense convex QP solver for the model-predictive cueing:
//   minimise ½·xᵀP·x + qᵀx  subject to  l ≤ A·x ≤ u,
// by the alternating direction method of multipliers in the form of OSQP (Stellato et al.,
// "OSQP: an operator splitting solver for quadratic programs", 2020): one Cholesky factorisation of
// P + σI + ρAᵀA per problem, then iterations of a triangular solve and two products with A. Debian 12
// packages no QP solver (OSQP, qpOASES, HiGHS's QP are absent); Ipopt is, and the tests check this
// solver against it on random problems of the cueing's shape.
#include <Eigen/Core>
#include <Eigen/Cholesky>

namespace cabsim::motion {

struct QpSettings {
  double rho = 0.1;        // ADMM penalty
  double sigma = 1e-6;     // regularisation of the x-update
  double alpha = 1.6;      // over-relaxation
  double eps_abs = 1e-4;
  double eps_rel = 1e-4;
  int max_iterations = 400;
  int check_every = 10;    // residuals are checked every so many iterations (they cost two products)
};

struct QpResult {
  Eigen::VectorXd x, y;    // primal solution and constraint multipliers
  int iterations = 0;
  bool solved = false;     // residuals within the tolerances
  double primal_residual = 0.0, dual_residual = 0.0;
};

class DenseQp {
public:
  explicit DenseQp(QpSettings settings = {}) : settings_(settings) {}
  // Factorises for this P and A (rows of A are scaled to unit infinity norm first, which the
  // result undoes). `warm_x`/`warm_y` (may be empty) start the iteration.
  QpResult solve(const Eigen::MatrixXd& p, const Eigen::VectorXd& q, const Eigen::MatrixXd& a, const Eigen::VectorXd& l,
                 const Eigen::VectorXd& u, const Eigen::VectorXd& warm_x = {}, const Eigen::VectorXd& warm_y = {});
  const QpSettings& settings() const { return settings_; }

private:
  QpSettings settings_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  double rho_ = 0.0;  // adapted, kept from one solve to the next
};

}  // namespace cabsim::motion
