#include "render/views.hpp"

#include <cmath>

namespace cabsim::render {

bool parse_view_kind(const std::string& text, ViewKind& out) {
  if (text == "driver") out = ViewKind::driver;
  else if (text == "chase") out = ViewKind::chase;
  else if (text == "fixed") out = ViewKind::fixed;
  else if (text == "free") out = ViewKind::free;
  else return false;
  return true;
}

Eigen::Isometry3d look_at(const Eigen::Vector3d& from, const Eigen::Vector3d& target) {
  const Eigen::Vector3d d = target - from;
  const double yaw = std::atan2(d.y(), d.x()), pitch = std::atan2(d.z(), std::hypot(d.x(), d.y()));
  return free_camera(from.x(), from.y(), from.z(), yaw, pitch);
}

Eigen::Isometry3d chase_camera(const Pose& v, const Eigen::Vector3d& target, const ViewRig& rig) {
  const Eigen::Vector3d from(v.x - rig.chase_distance_m * std::cos(v.yaw), v.y - rig.chase_distance_m * std::sin(v.yaw),
                             v.z + rig.chase_height_m);
  return look_at(from, target);
}

Eigen::Isometry3d free_camera(double x, double y, double z, double yaw, double pitch) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(x, y, z));
  // Pitch positive up is a negative rotation about the camera's y (left) axis.
  t.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-pitch, Eigen::Vector3d::UnitY()));
  return t;
}

}  // namespace cabsim::render
