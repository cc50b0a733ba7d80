#pragma once
// Model-predictive motion cueing (after Bruschetta, Beghi et al.): each step, the platform's six
// accelerations over the horizon (move blocking: constant over each of `blocks` equal blocks) are
// chosen to minimise
//   Σ_k |perceived platform − perceived vehicle|²_W  +  pose and velocity (back to neutral)  +  acceleration
// subject to, at each block's end, every leg's length within the usable stroke (inverse kinematics
// linearised about the current pose), and every leg's speed and acceleration within `limit_share`
// of the platform's limits. The platform model is a double integrator per degree of freedom; what
// the driver feels on it is linearised (f = a + g·tilt + α × r_head, ω = Euler rates) and fed to the vestibular
// model (motion/vestibular.hpp); the vehicle's perceived motion over the horizon assumes its input
// held. The first step of the plan is applied; the safety envelope still follows.
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "motion/qp.hpp"
#include "motion/settings.hpp"
#include "motion/stewart.hpp"
#include "motion/vestibular.hpp"
#include "motion/washout.hpp"

namespace cabsim::motion {

struct MpcStep {
  Pose pose{};            // the plan's pose at the end of this step
  bool solved = false;    // false: not converged, or late (then the pose continues the last plan)
  bool late = false;
  int iterations = 0;
  double solve_s = 0.0;   // wall time of this step's solve
};

class MpcCueing {
public:
  MpcCueing(const MpcDef& def, const VestibularDef& vestibular, const HeadDef& head, const PlatformGeometry& geometry,
            const SafetyDef& safety, double dt);
  MpcStep step(const WashoutInput& in);
  void reset();
  int horizon_steps() const { return horizon_; }
  // Block b holds the steps [block_start()[b], block_start()[b + 1]).
  const std::vector<int>& block_start() const { return block_start_; }

  // The QP of this step, for tests and the benchmark (built, not solved).
  struct Problem {
    Eigen::MatrixXd p, a;
    Eigen::VectorXd q, l, u;
  };
  Problem problem(const WashoutInput& in) const;

private:
  void build_prediction();

  MpcDef def_;
  PlatformGeometry geometry_;
  double dt_, lower_, upper_;
  int horizon_ = 0;
  std::vector<int> block_start_;
  std::vector<int> block_of_step_;
  static constexpr int kPlatformStates = 27, kVehicleStates = 15, kInputs = 6;
  // Augmented platform model: pose(6), velocity(6), otoliths (2 × 3), canals (3 × 3).
  Eigen::MatrixXd a_, b_, c_;
  Eigen::MatrixXd av_, bv_, cv_;  // the vehicle's perception: otoliths, canals
  // Predictions: perceived outputs over the horizon, pose and velocity at each block's end.
  Eigen::MatrixXd hessian_, grad_x_, grad_v_, grad_u_;
  Eigen::MatrixXd phi_pose_, gamma_pose_, phi_vel_, gamma_vel_;  // rows: block-major, 6 each
  Eigen::VectorXd x_, xv_;          // platform model state, vehicle perception state
  Eigen::VectorXd plan_, duals_;    // the last solution (accelerations per block), warm start
  int plan_age_ = 0;                // steps since the plan was made (for the fallback's tail)
  DenseQp qp_;
};

}  // namespace cabsim::motion
