#pragma once
// The vehicle's handles into the signal table (private to sim/vehicle: vehicle.cpp declares them,
// the wheel steps in wheel_model.cpp read the settings and faults among them).
#include <vector>

#include "sim/vehicle/vehicle.hpp"

namespace cabsim::vehicle {

struct Vehicle::Signals {
  Signal x, y, z, roll, pitch, yaw, speed, vx_world, vy_world, vz_world;
  Signal fx, fy, fz, p, q, r, head_fx, head_fy, head_fz;
  Signal rpm, engine_torque, engine_running, gear, wheel_torque, steer_torque, abs_active, physics_ok, impact;
  Signal in_steer, in_throttle, in_brake, in_clutch, in_gear, in_buttons, lamp_left, lamp_right;
  struct Wheel {
    Signal omega, slip, slip_angle, fz, fx, fy, sinkage, surface, steer, compression;
  };
  std::vector<Wheel> wheel;
  std::vector<SignalId> mu_scale;  // per surface index, writable by console and scripts
  std::vector<SignalId> rolling_scale;
  // Driveline state, and the faults the instructor console and exercises set.
  Signal engine_stalled, clutch_torque, clutch_locked, low_range, diff_lock;
  Signal oil_pressure, oil_pressure_low, engine_fault;  // the engine's warning lamps (cab outputs)
  Signal fault_engine_failure, fault_throttle_stuck, fault_brake_fade;
  Signal fault_puncture_wheel;  // index of the flat tyre, -1 none
  std::vector<Signal> wheel_drive;  // per wheel: the driveline's torque on it
};

}  // namespace cabsim::vehicle
