// The dense QP solver against Ipopt on random problems of the cueing's shape and on the cueing's own
// problems, and the model-predictive cueing inside MotionCueing: limits kept, fallback counted.
#include <cmath>
#include <random>
#include <vector>

#include <IpStdCInterface.h>
#include <gtest/gtest.h>

#include "motion/cueing.hpp"
#include "motion/mpc.hpp"
#include "motion/offline.hpp"
#include "motion/perceived.hpp"
#include "motion/qp.hpp"

using namespace cabsim::motion;

namespace {
constexpr double kDt = 0.01;

struct Qp {
  Eigen::MatrixXd p, a;
  Eigen::VectorXd q, l, u;
};

// Ipopt's callbacks for ½xᵀPx + qᵀx, l ≤ Ax ≤ u (dense Jacobian, lower triangle of the Hessian).
Bool eval_f(Index n, Number* x, Bool, Number* f, UserDataPtr d) {
  const Qp& qp = *static_cast<Qp*>(d);
  const Eigen::Map<const Eigen::VectorXd> v(x, n);
  *f = 0.5 * v.dot(qp.p * v) + qp.q.dot(v);
  return TRUE;
}
Bool eval_grad_f(Index n, Number* x, Bool, Number* g, UserDataPtr d) {
  const Qp& qp = *static_cast<Qp*>(d);
  Eigen::Map<Eigen::VectorXd>(g, n) = qp.p * Eigen::Map<const Eigen::VectorXd>(x, n) + qp.q;
  return TRUE;
}
Bool eval_g(Index n, Number* x, Bool, Index m, Number* g, UserDataPtr d) {
  const Qp& qp = *static_cast<Qp*>(d);
  Eigen::Map<Eigen::VectorXd>(g, m) = qp.a * Eigen::Map<const Eigen::VectorXd>(x, n);
  return TRUE;
}
Bool eval_jac_g(Index n, Number*, Bool, Index m, Index, Index* row, Index* col, Number* values, UserDataPtr d) {
  const Qp& qp = *static_cast<Qp*>(d);
  Index k = 0;
  for (Index i = 0; i < m; ++i)
    for (Index j = 0; j < n; ++j, ++k) {
      if (values) values[k] = qp.a(i, j);
      else {
        row[k] = i;
        col[k] = j;
      }
    }
  return TRUE;
}
Bool eval_h(Index n, Number*, Bool, Number obj_factor, Index, Number*, Bool, Index, Index* row, Index* col, Number* values,
            UserDataPtr d) {
  const Qp& qp = *static_cast<Qp*>(d);
  Index k = 0;
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j <= i; ++j, ++k) {
      if (values) values[k] = obj_factor * qp.p(i, j);
      else {
        row[k] = i;
        col[k] = j;
      }
    }
  return TRUE;
}

Eigen::VectorXd solve_with_ipopt(Qp qp) {
  const auto n = static_cast<Index>(qp.p.cols()), m = static_cast<Index>(qp.a.rows());
  std::vector<Number> xl(static_cast<std::size_t>(n), -1e20), xu(static_cast<std::size_t>(n), 1e20);
  IpoptProblem problem = CreateIpoptProblem(n, xl.data(), xu.data(), m, qp.l.data(), qp.u.data(), n * m, n * (n + 1) / 2,
                                            0, eval_f, eval_g, eval_grad_f, eval_jac_g, eval_h);
  AddIpoptNumOption(problem, const_cast<char*>("tol"), 1e-10);
  AddIpoptIntOption(problem, const_cast<char*>("print_level"), 0);
  AddIpoptStrOption(problem, const_cast<char*>("sb"), const_cast<char*>("yes"));
  AddIpoptStrOption(problem, const_cast<char*>("hessian_constant"), const_cast<char*>("yes"));
  AddIpoptStrOption(problem, const_cast<char*>("jac_c_constant"), const_cast<char*>("yes"));
  AddIpoptStrOption(problem, const_cast<char*>("jac_d_constant"), const_cast<char*>("yes"));
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  const ApplicationReturnStatus status = IpoptSolve(problem, x.data(), nullptr, nullptr, nullptr, nullptr, nullptr, &qp);
  FreeIpoptProblem(problem);
  EXPECT_TRUE(status == Solve_Succeeded || status == Solved_To_Acceptable_Level) << "Ipopt status " << status;
  return x;
}

double objective(const Qp& qp, const Eigen::VectorXd& x) { return 0.5 * x.dot(qp.p * x) + qp.q.dot(x); }

// A problem of the cueing's shape (48 accelerations, 144 two-sided rows), feasible by construction,
// with a share of the constraints active at the unconstrained optimum.
Qp random_problem(std::mt19937& rng) {
  std::normal_distribution<double> n01(0.0, 1.0);
  const int n = 48, m = 144;
  Qp qp;
  const Eigen::MatrixXd f = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return n01(rng); });
  qp.p = f.transpose() * f / n + 1e-3 * Eigen::MatrixXd::Identity(n, n);
  qp.q = Eigen::VectorXd::NullaryExpr(n, [&] { return 3.0 * n01(rng); });
  qp.a = Eigen::MatrixXd::NullaryExpr(m, n, [&] { return n01(rng); });
  const Eigen::VectorXd inside = Eigen::VectorXd::NullaryExpr(n, [&] { return 0.1 * n01(rng); });
  const Eigen::VectorXd centre = qp.a * inside;
  qp.l = centre - Eigen::VectorXd::NullaryExpr(m, [&] { return 0.5 + std::abs(n01(rng)); });
  qp.u = centre + Eigen::VectorXd::NullaryExpr(m, [&] { return 0.5 + std::abs(n01(rng)); });
  return qp;
}

QpSettings tight() {
  QpSettings s;
  s.eps_abs = s.eps_rel = 1e-7;
  s.max_iterations = 200000;
  return s;
}

MotionSettings mpc_settings() {
  MotionSettings s;
  s.cueing.algorithm = CueingAlgorithm::mpc;
  return s;
}
}  // namespace

TEST(DenseQp, AgreesWithIpoptOnRandomProblemsOfTheCueingsShape) {
  std::mt19937 rng(19);
  for (int trial = 0; trial < 10; ++trial) {
    const Qp qp = random_problem(rng);
    DenseQp solver(tight());
    const QpResult r = solver.solve(qp.p, qp.q, qp.a, qp.l, qp.u);
    ASSERT_TRUE(r.solved) << "trial " << trial << " after " << r.iterations;
    const Eigen::VectorXd ref = solve_with_ipopt(qp);
    const Eigen::VectorXd ax = qp.a * r.x;
    EXPECT_LT((ax - qp.u).maxCoeff(), 1e-5) << trial;
    EXPECT_LT((qp.l - ax).maxCoeff(), 1e-5) << trial;
    EXPECT_NEAR(objective(qp, r.x), objective(qp, ref), 1e-5 * (1.0 + std::abs(objective(qp, ref)))) << trial;
    EXPECT_LT((r.x - ref).lpNorm<Eigen::Infinity>(), 1e-3 * (1.0 + ref.lpNorm<Eigen::Infinity>())) << trial;
    // The problem is constrained: the unconstrained optimum breaks some row.
    const Eigen::VectorXd free = qp.p.llt().solve(-qp.q);
    const Eigen::VectorXd af = qp.a * free;
    EXPECT_TRUE(((af - qp.u).array() > 0).any() || ((qp.l - af).array() > 0).any()) << trial;
  }
}

TEST(DenseQp, AgreesWithIpoptOnTheCueingsOwnProblems) {
  const MotionSettings s = mpc_settings();
  MpcCueing mpc(s.cueing.mpc, VestibularDef{}, HeadDef{}, s.geometry, s.safety, kDt);
  const auto samples = synthetic_profile("braking", 6.0, kDt);
  int compared = 0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    if (k % 50 == 0) {
      const MpcCueing::Problem pr = mpc.problem(samples[k].in);
      const Qp qp{pr.p, pr.a, pr.q, pr.l, pr.u};
      DenseQp solver(tight());
      const QpResult r = solver.solve(qp.p, qp.q, qp.a, qp.l, qp.u);
      ASSERT_TRUE(r.solved) << "step " << k;
      const Eigen::VectorXd ref = solve_with_ipopt(qp);
      EXPECT_NEAR(objective(qp, r.x), objective(qp, ref), 1e-6 * (1.0 + std::abs(objective(qp, ref)))) << "step " << k;
      ++compared;
    }
    mpc.step(samples[k].in);
  }
  EXPECT_EQ(compared, 13);  // steps 0, 50, …, 600
}

TEST(Mpc, HorizonAndBlocksAsConfigured) {
  const MotionSettings s = mpc_settings();
  MpcCueing mpc(s.cueing.mpc, VestibularDef{}, HeadDef{}, s.geometry, s.safety, kDt);
  EXPECT_EQ(mpc.horizon_steps(), 80);  // 0.8 s at 100 Hz
  const std::vector<int>& start = mpc.block_start();
  ASSERT_EQ(start.size(), 9u);  // eight blocks of 0.1 s
  for (std::size_t b = 0; b < start.size(); ++b) EXPECT_EQ(start[b], 10 * static_cast<int>(b));
}

TEST(Mpc, BrakingKeepsTheLimitsAndCuesTheDecelerationBetterThanTheClassicalFilter) {
  MotionSettings classical;
  const MotionSettings mpc = mpc_settings();
  const auto samples = synthetic_profile("braking", 10.0, kDt);
  const OfflineRun a = run_offline(classical, samples, kDt);
  const OfflineRun b = run_offline(mpc, samples, kDt);
  ASSERT_TRUE(b.mpc);
  EXPECT_GT(b.mpc->solves, 1000);
  const auto& g = mpc.geometry;
  for (const MotionFrame& f : b.frames) {
    ASSERT_EQ(f.state, PlatformState::engaged) << f.time_s;
    for (std::size_t i = 0; i < 6; ++i) {
      EXPECT_GE(f.lengths[i], g.min_length + mpc.safety.end_margin - 1e-9);
      EXPECT_LE(f.lengths[i], g.max_length - mpc.safety.end_margin + 1e-9);
      EXPECT_LE(std::abs(f.velocities[i]), g.max_speed + 1e-9);
    }
  }
  const PerceivedComparison pa = compare_perceived(a, classical, kDt), pb = compare_perceived(b, mpc, kDt);
  EXPECT_LT(pb.axes[0].rmse, pa.axes[0].rmse);
}

TEST(Mpc, AnUnsolvedPlanFallsBackSmoothlyAndIsCounted) {
  MotionSettings s = mpc_settings();
  s.cueing.mpc.max_iterations = 10;  // far too few: most solves fail
  const auto samples = synthetic_profile("braking", 6.0, kDt);
  const OfflineRun run = run_offline(s, samples, kDt);
  ASSERT_TRUE(run.mpc);
  EXPECT_GT(run.mpc->fallbacks, 0);
  EXPECT_LE(run.mpc->fallbacks, run.mpc->solves);
  // No jump: the commanded pose moves little from one step to the next.
  for (std::size_t k = 1; k < run.frames.size(); ++k)
    EXPECT_LT((run.frames[k].pose.vector() - run.frames[k - 1].pose.vector()).lpNorm<Eigen::Infinity>(), 0.01) << k;
}

TEST(Mpc, WashoutTomlSelectsTheAlgorithm) {
  const cabsim::TomlDocument doc = cabsim::parse_toml_text("[cueing]\nalgorithm = \"mpc\"\n[cueing.mpc]\nblocks = 10\n", "w.toml");
  CueingDef c;
  (void)read_washout_params(doc, &c);
  EXPECT_EQ(c.algorithm, CueingAlgorithm::mpc);
  EXPECT_EQ(c.mpc.blocks, 10);
  EXPECT_THROW(read_washout_params(cabsim::parse_toml_text("[cueing]\nalgorithm = \"lqr\"\n", "w.toml")), cabsim::InputError);
  EXPECT_THROW(read_washout_params(cabsim::parse_toml_text("[cueing.mpc]\nhorizon_s = 0.5\n", "w.toml")), cabsim::InputError);
}
