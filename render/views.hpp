#pragma once
// The views besides the driver's (the i3Drive set): chase camera behind the vehicle, a fixed
// camera on a post that turns to follow it, and a free camera flown independently of it. Poses
// only (no OSG): camera frame x forward, y left, z up, in the world (x east, y north, z up).
#include <string>

#include <Eigen/Geometry>

#include "render/channel_renderer.hpp"

namespace cabsim::render {

enum class ViewKind { driver, chase, fixed, free };
// "driver" | "chase" | "fixed" | "free"; anything else is nullopt-like: returns false.
bool parse_view_kind(const std::string& text, ViewKind& out);

struct ViewRig {
  double chase_distance_m = 9.0;  // behind the vehicle, along its heading
  double chase_height_m = 3.0;    // above the CG
  // The fixed camera's post, in the frame of the vehicle's first rendered pose (x ahead, y left):
  // ahead and to the left of where the vehicle starts, looking back at it as it comes.
  Eigen::Vector3d fixed_offset_m = Eigen::Vector3d(15.0, 12.0, 4.0);
};

// Looks from `from` at `target` with the horizon level (no roll); straight up/down keeps +x.
Eigen::Isometry3d look_at(const Eigen::Vector3d& from, const Eigen::Vector3d& target);
// Behind the vehicle along its heading (yaw only: the camera does not pitch and roll with the body).
Eigen::Isometry3d chase_camera(const Pose& vehicle, const Eigen::Vector3d& target, const ViewRig& rig);
// Free camera: position, heading yaw (from east, counter-clockwise) and pitch (positive up).
Eigen::Isometry3d free_camera(double x, double y, double z, double yaw, double pitch);

}  // namespace cabsim::render
