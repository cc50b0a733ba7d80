#include "motion/stewart.hpp"

#include <cmath>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>

namespace cabsim::motion {

namespace {
struct Rotations {
  Eigen::Matrix3d r, d_roll, d_pitch, d_yaw;
};

Rotations rotations(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll), sr = std::sin(roll);
  const double cp = std::cos(pitch), sp = std::sin(pitch);
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  Eigen::Matrix3d rx, ry, rz, drx, dry, drz;
  rx << 1, 0, 0, 0, cr, -sr, 0, sr, cr;
  ry << cp, 0, sp, 0, 1, 0, -sp, 0, cp;
  rz << cy, -sy, 0, sy, cy, 0, 0, 0, 1;
  drx << 0, 0, 0, 0, -sr, -cr, 0, cr, -sr;
  dry << -sp, 0, cp, 0, 0, 0, -cp, 0, -sp;
  drz << -sy, -cy, 0, cy, -sy, 0, 0, 0, 0;
  return {rz * ry * rx, rz * ry * drx, rz * dry * rx, drz * ry * rx};
}

Vec3 leg(const PlatformGeometry& g, const Pose& p, const Eigen::Matrix3d& r, std::size_t i) {
  return Vec3(p.x, p.y, g.neutral_z + p.z) + r * g.platform_joints[i] - g.base_joints[i];
}
}  // namespace

Eigen::Matrix3d rotation(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
          Eigen::AngleAxisd(roll, Vec3::UnitX()))
      .toRotationMatrix();
}

Lengths inverse_kinematics(const PlatformGeometry& g, const Pose& pose) {
  const Eigen::Matrix3d r = rotation(pose.roll, pose.pitch, pose.yaw);
  Lengths out{};
  for (std::size_t i = 0; i < 6; ++i) out[i] = leg(g, pose, r, i).norm();
  return out;
}

bool within_limits(const PlatformGeometry& g, const Lengths& lengths) {
  for (double l : lengths)
    if (!(l >= g.min_length && l <= g.max_length)) return false;
  return true;
}

Eigen::Matrix<double, 6, 6> length_jacobian(const PlatformGeometry& g, const Pose& pose) {
  const Rotations rs = rotations(pose.roll, pose.pitch, pose.yaw);
  Eigen::Matrix<double, 6, 6> j;
  for (std::size_t i = 0; i < 6; ++i) {
    const Vec3 d = leg(g, pose, rs.r, i);
    const Vec3 u = d / d.norm();  // unit vector along the actuator
    const auto row = static_cast<Eigen::Index>(i);
    j.block<1, 3>(row, 0) = u.transpose();
    j(row, 3) = u.dot(rs.d_roll * g.platform_joints[i]);
    j(row, 4) = u.dot(rs.d_pitch * g.platform_joints[i]);
    j(row, 5) = u.dot(rs.d_yaw * g.platform_joints[i]);
  }
  return j;
}

bool jacobian_well_conditioned(const PlatformGeometry& g, const Pose& pose) {
  const Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>> svd(length_jacobian(g, pose));
  const auto& s = svd.singularValues();
  return s[5] > 1e-6 * s[0];
}

ForwardResult forward_kinematics(const PlatformGeometry& g, const Lengths& lengths, const Pose& guess,
                                 double tolerance, int max_iterations) {
  ForwardResult result;
  Eigen::Matrix<double, 6, 1> q = guess.vector();
  for (double l : lengths)
    if (!std::isfinite(l) || l <= 0.0) {
      result.pose = guess;
      result.residual = std::numeric_limits<double>::infinity();
      return result;
    }
  for (int it = 0; it <= max_iterations; ++it) {
    const Pose p = Pose::from(q);
    const Lengths now = inverse_kinematics(g, p);
    Eigen::Matrix<double, 6, 1> error;
    for (std::size_t i = 0; i < 6; ++i) error[static_cast<Eigen::Index>(i)] = lengths[i] - now[i];
    result.pose = p;
    result.iterations = it;
    result.residual = error.cwiseAbs().maxCoeff();
    if (result.residual <= tolerance) {
      result.converged = true;
      return result;
    }
    if (it == max_iterations || !std::isfinite(result.residual)) break;
    const Eigen::PartialPivLU<Eigen::Matrix<double, 6, 6>> lu(length_jacobian(g, p));
    Eigen::Matrix<double, 6, 1> step = lu.solve(error);
    if (!step.allFinite()) break;
    // Damp steps that would swing the angles by more than 0.5 rad: far from the solution the
    // linearisation is poor and a full step can jump to a mirrored pose.
    const double biggest = step.tail<3>().cwiseAbs().maxCoeff();
    if (biggest > 0.5) step *= 0.5 / biggest;
    q += step;
  }
  return result;
}

}  // namespace cabsim::motion
