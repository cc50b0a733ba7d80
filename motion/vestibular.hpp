#pragma once
// What the driver perceives: a linear model of the vestibular system, the semicircular canals
// (angular velocity) and the otoliths (specific force), per head axis, with the parameters of the
// model Beghi, Bruschetta et al. use for model-predictive motion cueing on car simulators
// ("An MPC approach to the design of motion cueing algorithms for driving simulators", 2011, and
// Bruschetta et al. 2017), after Telban & Cardullo:
//
//   canals    ω̂/ω = τa·τl·s² / ((τa·s + 1)(τl·s + 1)(τs·s + 1)),  τa = 80 s (adaptation),
//                                                                 τl = 5.73 s (cupula long), τs = 0.005 s
//   otoliths  f̂/f = K·(τa·s + 1) / ((τs·s + 1)(τl·s + 1)),        K = 0.4, τa = 10 s, τs = 0.016 s, τl = 5 s
//
// The outputs are the model's afferent signals (the otolith's unit is m/s² times its gain), so a
// vehicle and a platform are compared through the same model, never against raw motion. Each
// transfer function becomes a state-space system (controllable canonical form) discretised by
// zero-order hold (the matrix exponential): exact at the sample times for an input held over the
// step, as the cueing's inputs are.
#include <array>
#include <vector>

#include <Eigen/Core>

#include "motion/settings.hpp"

namespace cabsim::motion {

struct CanalDef {
  double adaptation_s = 80.0;  // τa
  double long_s = 5.73;        // τl, the cupula's long time constant
  double short_s = 0.005;      // τs, the cupula's short time constant
};

struct OtolithDef {
  double gain = 0.4;      // K
  double lead_s = 10.0;   // τa
  double short_s = 0.016; // τs
  double long_s = 5.0;    // τl
};

struct VestibularDef {
  CanalDef canal{};
  OtolithDef otolith{};
};

// Polynomials in s, the highest power first.
struct TransferFunction {
  std::vector<double> num, den;
};
TransferFunction canal_transfer(const CanalDef& c);
TransferFunction otolith_transfer(const OtolithDef& o);

// One strictly proper single-input single-output system, x[k+1] = Ad·x[k] + Bd·u[k], y[k] = C·x[k].
struct DiscreteSystem {
  Eigen::MatrixXd a;
  Eigen::VectorXd b;
  Eigen::RowVectorXd c;
};
// Zero-order hold of `tf` at step `dt` (InputError for a transfer function that is not strictly proper).
DiscreteSystem discretise_zoh(const TransferFunction& tf, double dt);

class SisoFilter {
public:
  SisoFilter() = default;
  explicit SisoFilter(DiscreteSystem sys) : sys_(std::move(sys)), x_(Eigen::VectorXd::Zero(sys_.a.rows())) {}
  // The output at this sample (from the inputs before it), then the state advanced by `u`.
  double step(double u);
  // The steady state of a constant input `u` (none of these models has a pole at s = 0).
  void settle(double u);
  double output() const { return sys_.c.dot(x_); }
  const DiscreteSystem& system() const { return sys_; }

private:
  DiscreteSystem sys_{};
  Eigen::VectorXd x_{};
};

struct Perception {
  Vec3 specific_force = Vec3::Zero();    // otolith output per head axis
  Vec3 angular_velocity = Vec3::Zero();  // canal output per head axis, rad/s
};

// Three otoliths and three canals, one per head axis.
class VestibularModel {
public:
  VestibularModel(const VestibularDef& def, double dt);
  Perception step(const Vec3& specific_force, const Vec3& angular_velocity);
  void settle(const Vec3& specific_force, const Vec3& angular_velocity);

private:
  std::array<SisoFilter, 3> otolith_{}, canal_{};
};

// Where the driver's head sits in the platform frame: the platform's specific force at the head
// adds the lever arm's tangential and centripetal terms to the motion at the platform origin.
// A seated driver's head is about 0.8 m above the upper joint plane (an assumption: no cab file
// states it).
struct HeadDef {
  Vec3 position{0.0, 0.0, 0.8};  // m, platform frame
};

// Specific force at the head from the platform origin's (platform frame, gravity included),
// with the angular acceleration taken by backward difference of the angular velocity.
class LeverArm {
public:
  LeverArm(const HeadDef& head, double dt) : r_(head.position), dt_(dt) {}
  Vec3 step(const Vec3& specific_force_origin, const Vec3& angular_velocity);

private:
  Vec3 r_;
  double dt_;
  bool first_ = true;
  Vec3 w_prev_ = Vec3::Zero();
};

}  // namespace cabsim::motion
