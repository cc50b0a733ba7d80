#pragma once
// A virtual driver that follows a path at a target speed: steering by preview (pure pursuit on a
// point ahead on the path), speed by a PI loop on throttle and a proportional brake. It reads the
// vehicle only through the signal table, like any other reader, and is an InputSource.
#include <array>
#include <vector>

#include "sim/core/input_source.hpp"
#include "sim/core/signals.hpp"
#include "sim/vehicle/vehicle_def.hpp"

namespace cabsim::vehicle {

struct VirtualDriverDef {
  std::vector<std::array<double, 2>> path;  // world x, y (m)
  bool closed = true;                       // a loop: after the last point comes the first
  double target_speed_mps = 10.0;
  double wheelbase_m = 3.0;                 // for the pure-pursuit geometry
  double max_road_wheel_angle_rad = 0.55;   // the vehicle's full steering input
  double preview_time_s = 0.9;
  double min_preview_m = 6.0;
  double speed_gain = 0.25;                 // throttle per m/s of speed error
  double speed_integral_gain = 0.05;
  double max_lateral_accel_mps2 = 3.0;      // the driver slows for bends to stay below this
};

class VirtualDriver final : public InputSource {
public:
  VirtualDriver(const VirtualDriverDef& def, const SignalTable& signals);
  DriverInput sample(double time_s) override;
  // Index of the path segment the vehicle is nearest to (progress along the path).
  std::size_t segment() const { return segment_; }
  // A maneuver changes the target speed as it goes (the circle test's slow speed ramp).
  void set_target_speed(double speed_mps) { def_.target_speed_mps = speed_mps; }

private:
  std::array<double, 2> preview_point(double x, double y, double distance);

  VirtualDriverDef def_;
  const SignalTable& signals_;
  SignalId x_, y_, yaw_, speed_;
  std::size_t segment_ = 0;
  double integral_ = 0.0;
  double last_time_ = 0.0;
};

// The clutch foot and gear hand of a driver of a manual vehicle: turns an input that asks for
// "drive" (gear >= 1, as the virtual driver and the maneuvers give it) into clutch pedal and gear
// lever. Upshifts and downshifts at the file's shift speeds (between the light- and the
// full-throttle figure by throttle), each shift with the clutch down and the throttle closed for
// the first half of shift_time_s and the clutch let up over the second half. Below the speed
// where the gear would hold the engine near idle the clutch slips: its engagement follows the
// engine speed above idle (the engine is not let down into a stall); with no throttle it is held
// down. Braking, it stays up (engine braking) until the engine nears idle, then goes down.
// Reverse and neutral pass through unchanged.
class ManualShifter {
public:
  ManualShifter(const VehicleDef& def, double wheel_radius_m, int initial_gear);
  DriverInput apply(const DriverInput& wanted, double speed_mps, double engine_rpm, double dt_s);
  int gear() const { return gear_; }

private:
  double engine_rpm_in(int gear, double speed_mps) const;
  void start_shift(int to);

  VehicleDef def_;
  double radius_m_;
  int gear_ = 1;
  int target_ = 1;
  double shift_left_s_ = 0.0;
  double pedal_ = 1.0;
  bool low_range_ = false;
};

}  // namespace cabsim::vehicle
