#pragma once
// One motion step: washout → inverse kinematics → safety envelope, and what the driver then
// feels on the platform. The same object serves the live session (MotionComponent), the offline
// tool (`cabsim washout`) and the benchmark, so all three compute the same numbers.
#include <cstdint>
#include <optional>
#include <vector>

#include "motion/envelope.hpp"
#include "motion/mpc.hpp"
#include "motion/settings.hpp"
#include "motion/washout.hpp"
#include "sim/core/constants.hpp"

namespace cabsim::motion {

// What goes to the motion computer and the log each step.
struct MotionFrame {
  double time_s = 0.0;
  PlatformState state = PlatformState::parked;
  Pose pose{};
  Lengths lengths{};
  Lengths velocities{};
  Vec3 felt_specific_force{0.0, 0.0, standard_gravity_mps2};  // platform frame, gravity included through tilt
  Vec3 felt_angular_velocity{0.0, 0.0, 0.0};    // platform frame
};

// The specific force and angular velocity at the platform origin from its pose history
// (backward differences, so one step behind the pose).
class FeltMotion {
public:
  FeltMotion(double dt, double gravity) : dt_(dt), g_(gravity) {}
  void step(const Pose& pose, Vec3& specific_force, Vec3& angular_velocity);

private:
  double dt_, g_;
  int history_ = 0;
  Pose p1_{}, p2_{};
};

// How the model-predictive cueing fared: every solve counted, a fallback being a solve that did not
// converge within its iterations or (with a deadline) came late; the wall times kept for the
// distribution (the first million).
struct MpcStats {
  long solves = 0, fallbacks = 0, late = 0;
  int max_iterations = 0;
  std::vector<double> solve_s;
};

class MotionCueing {
public:
  MotionCueing(const MotionSettings& settings, double dt);

  // Inputs at the driver's head. Non-finite inputs fault the envelope (and never enter the filters).
  const MotionFrame& step(double time_s, const WashoutInput& in);
  // Applies new washout tuning smoothly. Geometry and safety limits change only while parked
  // (a running platform keeps the envelope it engaged with); returns false if they were deferred.
  bool reload(const MotionSettings& settings);

  SafetyEnvelope& envelope() { return envelope_; }
  const ClassicalWashout& washout() const { return washout_; }
  // Null unless [cueing] algorithm = "mpc".
  const MpcStats* mpc_stats() const { return mpc_ ? &mpc_stats_ : nullptr; }
  const MotionFrame& frame() const { return frame_; }
  const MotionSettings& settings() const { return settings_; }

private:
  void make_mpc();
  Pose command(const WashoutInput& in);

  MotionSettings settings_;
  std::optional<MotionSettings> pending_;
  double dt_;
  ClassicalWashout washout_;
  // With MPC the classical filter runs beside it, so that a fallback finds it warm; the command is
  // the two blended by `mpc_share_`, moving toward the MPC while it solves and away when it fails.
  std::optional<MpcCueing> mpc_;
  MpcStats mpc_stats_;
  double mpc_share_ = 1.0;
  SafetyEnvelope envelope_;
  FeltMotion felt_;
  MotionFrame frame_{};
};

}  // namespace cabsim::motion
