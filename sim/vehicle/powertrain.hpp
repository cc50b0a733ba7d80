#pragma once
// Engine, torque converter, automatic gearbox, transfer case, final drive and hub reduction.
// Each element passes torque one way and speed the other through its ratio; an element a
// vehicle lacks has ratio 1. The wheels' side is the driven wheels' mean speed: open
// differentials split torque equally, so their mean speed is what the gearbox output sees.
#include "sim/vehicle/vehicle_def.hpp"

namespace cabsim::vehicle {

struct PowertrainInput {
  double throttle = 0.0;
  int gear_request = 1;     // -1 reverse, 0 neutral, >= 1 drive
  bool ignition = true;
  bool starter = false;
  bool low_range = false;
  double driven_wheel_omega_mean = 0.0;  // rad/s
};

struct PowertrainState {
  double engine_omega = 0.0;     // rad/s
  double engine_torque_nm = 0.0; // combustion minus drag, at the crank
  double turbine_torque_nm = 0.0;
  double wheel_torque_total_nm = 0.0;  // to all driven wheels together
  int gear = 0;                  // engaged: -1, 0, 1..n
  bool running = true;
  bool stalled = false;
  double idle_throttle = 0.0;    // what the idle governor adds
};

class Powertrain {
public:
  explicit Powertrain(const EngineDef& engine, const TransmissionDef& transmission);
  void reset(bool running);
  // Engages the forward gear the shift map would hold at this driven-wheel speed (light
  // throttle), so that a vehicle started at speed does not begin in first gear.
  void preselect_gear(double driven_wheel_omega);
  // One tick. Returns the torque to split among the driven wheels.
  double advance(const PowertrainInput& in, double dt_s);
  const PowertrainState& state() const { return s_; }
  double total_ratio() const;  // engine (turbine) revolutions per wheel revolution, signed
  double rpm() const;

private:
  double gear_ratio(int gear) const;
  void shift_logic(const PowertrainInput& in, double turbine_omega, double dt_s);
  double converter_pump_torque(double engine_omega, double turbine_omega, double& turbine_torque) const;

  EngineDef engine_;
  TransmissionDef trans_;
  PowertrainState s_;
  double shift_timer_s_ = 0.0;
  double idle_integral_ = 0.0;
  bool low_range_ = false;
};

}  // namespace cabsim::vehicle
