#pragma once
// The vehicle's wheels as the renderer draws them: a tyre (dark tread and sidewalls) on a
// light rim with five spokes and dark gaps between them on both faces, so that the wheel's spin
// reads in a still image; posed every frame from the simulation (steer, spin, suspension travel).
//
// Wheel frame: origin at the wheel centre, y along the axle (the vehicle's left), x forward and
// z up when the wheel is neither steered nor spun. vehicle_from_wheel places it in the vehicle
// frame (ISO 8855, origin at the CG): first spun about its axle, then steered about the
// vehicle's z axis, then moved up that axis by the suspension travel (the simulation's
// suspension ray runs straight down the body's z axis, sim/vehicle/vehicle.cpp).
//
// No OSG in this header (the scene's node set is behind a pointer), so that channel_renderer.hpp
// can carry these plain values in its API.
#include <memory>
#include <vector>

#include <Eigen/Geometry>

namespace osg {
class Group;
}

namespace cabsim::render {

struct VehicleBody;  // channel_renderer.hpp

struct WheelDef {
  // Wheel centre in the vehicle frame (from the CG) at static ride, where the suspension is
  // compressed by ride_compression_m.
  Eigen::Vector3d center_m = Eigen::Vector3d(0.0, 0.0, 0.0);
  double ride_compression_m = 0.0;
  double radius_m = 0.45;      // unloaded tyre radius
  double width_m = 0.30;       // tyre section width
  double rim_radius_m = 0.0;   // 0: 0.6 of the tyre radius (a rim a tyre file does not give)
};

struct WheelPose {
  double steer_rad = 0.0;  // road-wheel angle about the vehicle's z axis, + left (wheel/N/steer)
  double spin_rad = 0.0;   // rotation about the axle, + rolling forward (integral of wheel/N/omega)
  // Suspension compression (wheel/N/compression): the wheel sits compression_m -
  // ride_compression_m higher along the vehicle's z axis than at static ride.
  double compression_m = 0.0;
};

// The pose at static ride: not steered, not spun, compressed by ride_compression_m.
WheelPose ride_pose(const WheelDef& def);
Eigen::Isometry3d vehicle_from_wheel(const WheelDef& def, const WheelPose& pose);

// Raises the bottom of the body box (its top stays) to 0.3 of a tyre radius above the highest
// wheel centre at static ride, so that the lower two thirds of each wheel show below it, as a
// wheel shows below its arch; a box already above that is left as it is. Never thinner than
// 0.2 m (the top moves up if it must).
void raise_body_above_wheels(VehicleBody& body, const std::vector<WheelDef>& wheels);

// The wheels' scene nodes: one transform per wheel under group(). Internal to render/.
class WheelSet {
public:
  WheelSet();
  ~WheelSet();
  WheelSet(const WheelSet&) = delete;
  WheelSet& operator=(const WheelSet&) = delete;

  osg::Group* group() const;
  // Replaces the wheels (drawn at static ride until posed). A radius or width that is not
  // finite or outside 0.05..3 m, a rim radius not below the tyre radius, or a centre that is
  // not finite: InputError naming the wheel.
  void set(const std::vector<WheelDef>& wheels);
  // The same, drawing the meshes `meshes` built for these wheels (a set() of the same
  // definitions): many vehicles of one kind share one kind's meshes.
  void set(const std::vector<WheelDef>& wheels, const WheelSet& meshes);
  // One pose per wheel, in set()'s order (InputError on a count that differs); a pose with a
  // value that is not finite keeps that wheel's last good pose.
  void set_poses(const std::vector<WheelPose>& poses);
  // Places every wheel in the world for the frame (world_from_vehicle: the body's pose).
  void place(const Eigen::Isometry3d& world_from_vehicle, bool visible);
  std::size_t size() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cabsim::render
