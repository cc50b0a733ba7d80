#pragma once
// Where the wheels sit and how big their tyres are: the one source that the physics, the drawing
// and the sound take them from. Body frame (x forward, y left, z up, from the CG); wheel N as
// everywhere: 2k the left and 2k+1 the right wheel of axle k.
#include <array>
#include <vector>

namespace cabsim::vehicle {

struct VehicleDef;
class AxleTyres;

struct WheelPlace {
  std::array<double, 3> hardpoint_m{};  // top of the suspension, fixed to the body (the ray's start)
  double ride_compression_m = 0.0;      // the suspension under its share of the weight (m g / wheels)
  std::array<double, 3> centre_m{};     // hub centre at that ride height
  double radius_m = 0.0;                // the tyre's unloaded radius
  double width_m = 0.0;                 // section width (the soil's contact width)
  double rim_radius_m = 0.0;
};

std::vector<WheelPlace> wheel_layout(const VehicleDef& def, const AxleTyres& tyres);

}  // namespace cabsim::vehicle
