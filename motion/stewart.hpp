#pragma once
// Stewart platform kinematics (CONTRACT `cabsim stewart`): the length of actuator i is
// |(0, 0, neutral_z) + (x, y, z) + R·platform_joints[i] − base_joints[i]|, R = Rz(yaw)·Ry(pitch)·Rx(roll).
// Inverse kinematics is that formula; forward kinematics solves it for the pose by Newton
// iteration on the analytic Jacobian.
#include <array>

#include <Eigen/Core>

#include "motion/settings.hpp"

namespace cabsim::motion {

// Displacement from neutral (m) and roll, pitch, yaw (rad), platform frame as in ARCHITECTURE.
struct Pose {
  double x = 0, y = 0, z = 0, roll = 0, pitch = 0, yaw = 0;
  static Pose from(const Eigen::Matrix<double, 6, 1>& v) { return {v[0], v[1], v[2], v[3], v[4], v[5]}; }
  Eigen::Matrix<double, 6, 1> vector() const {
    Eigen::Matrix<double, 6, 1> v;
    v << x, y, z, roll, pitch, yaw;
    return v;
  }
};

using Lengths = std::array<double, 6>;

Eigen::Matrix3d rotation(double roll, double pitch, double yaw);

Lengths inverse_kinematics(const PlatformGeometry& g, const Pose& pose);
bool within_limits(const PlatformGeometry& g, const Lengths& lengths);

// d lengths / d pose (6×6), rows actuators, columns x, y, z, roll, pitch, yaw.
Eigen::Matrix<double, 6, 6> length_jacobian(const PlatformGeometry& g, const Pose& pose);
bool jacobian_well_conditioned(const PlatformGeometry& g, const Pose& pose);

struct ForwardResult {
  Pose pose;
  int iterations = 0;
  double residual = 0;  // max |length error|, m
  bool converged = false;
};

// Newton from `guess` (neutral by default); converged when the largest length error is below
// `tolerance`. Lengths that no pose can take end unconverged; the caller decides.
ForwardResult forward_kinematics(const PlatformGeometry& g, const Lengths& lengths, const Pose& guess = {},
                                 double tolerance = 1e-12, int max_iterations = 50);

}  // namespace cabsim::motion
