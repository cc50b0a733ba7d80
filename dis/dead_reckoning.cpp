#include "dis/dead_reckoning.hpp"

#include <cmath>

namespace cabsim::dis {

namespace {
// Below this turn rate the closed forms lose their digits; their limits (no turn) are used.
constexpr double kStillRadS = 1e-6;

Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d m;
  m << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return m;
}

// exp(Omega t): the body's turn over t at body rates w.
Eigen::Matrix3d turn(const Eigen::Vector3d& w, double t) {
  const double n = w.norm();
  if (n < kStillRadS) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(n * t, w / n).toRotationMatrix();
}

// R1 = integral of exp(Omega tau) over [0, t]; R2 = integral of tau exp(Omega tau) (Annex E).
Eigen::Matrix3d r1(const Eigen::Vector3d& w, double t) {
  const double n = w.norm();
  if (n < kStillRadS) return t * Eigen::Matrix3d::Identity();
  const double nt = n * t;
  return (nt - std::sin(nt)) / (n * n * n) * (w * w.transpose()) + std::sin(nt) / n * Eigen::Matrix3d::Identity() +
         (1.0 - std::cos(nt)) / (n * n) * skew(w);
}

Eigen::Matrix3d r2(const Eigen::Vector3d& w, double t) {
  const double n = w.norm();
  if (n < kStillRadS) return 0.5 * t * t * Eigen::Matrix3d::Identity();
  const double nt = n * t, c = std::cos(nt), s = std::sin(nt);
  return (0.5 * nt * nt - c - nt * s + 1.0) / (n * n * n * n) * (w * w.transpose()) +
         (c + nt * s - 1.0) / (n * n) * Eigen::Matrix3d::Identity() + (s - nt * c) / (n * n * n) * skew(w);
}
}  // namespace

Extrapolated dead_reckon(const KinematicState& s, double t) {
  const bool rotates = s.algorithm == 3 || s.algorithm == 4 || s.algorithm == 7 || s.algorithm == 8;
  const Eigen::Matrix3d orientation = rotates ? Eigen::Matrix3d(s.body_to_world * turn(s.angular_velocity_rad_s, t)) : s.body_to_world;
  switch (s.algorithm) {
    case 2:  // FPW
    case 3:  // RPW
      return {s.position_m + s.velocity_mps * t, orientation};
    case 4:  // RVW
    case 5:  // FVW
      return {s.position_m + s.velocity_mps * t + 0.5 * s.acceleration_mps2 * t * t, orientation};
    case 6:    // FPB
    case 7:    // RPB
    case 8:    // RVB
    case 9: {  // FVB
      const Eigen::Vector3d w = rotates ? s.angular_velocity_rad_s : Eigen::Vector3d::Zero();
      const Eigen::Vector3d v_body = s.body_to_world.transpose() * s.velocity_mps;
      Eigen::Vector3d moved = r1(w, t) * v_body;
      if (s.algorithm == 8 || s.algorithm == 9) moved += r2(w, t) * s.acceleration_mps2;
      return {s.position_m + s.body_to_world * moved, orientation};
    }
    default:  // 0 other, 1 static
      return {s.position_m, s.body_to_world};
  }
}

}  // namespace cabsim::dis
