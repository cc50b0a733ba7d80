#pragma once
// Engine, clutch (manual) or torque converter (automatic), gearbox, transfer case with high and
// low range, final drive and hub reduction. Each element passes torque one way and speed the
// other through its ratio; an element a vehicle lacks has ratio 1. What the gearbox drives is the
// differential tree (driveline.hpp), seen at the wheels as one speed, inertia and free
// acceleration.
//
// The clutch is a friction coupling, like the locking differentials: the torque that would bring
// the engine and the gearbox input to one speed within this tick (from the engine's inertia and
// the driveline's, reflected through the gears), clamped to the capacity the pedal leaves. It
// slips when that torque exceeds the capacity and is locked otherwise; no stiff spring, so it is
// stable at the 1 kHz tick with any gear.
#include "sim/vehicle/driveline.hpp"
#include "sim/vehicle/vehicle_def.hpp"

namespace cabsim::vehicle {

struct PowertrainInput {
  double throttle = 0.0;
  int gear_request = 1;     // -1 reverse, 0 neutral, >= 1: the gear (manual) or drive (automatic)
  double clutch_pedal = 0.0;  // 0 up (engaged) .. 1 down (disengaged); manual only
  bool ignition = true;
  bool starter = false;
  bool low_range = false;
  bool engine_failure = false;  // the engine dies and cannot be started while set
  DrivelineLoad load;           // the differential tree at the wheels
};

struct PowertrainState {
  double engine_omega = 0.0;     // rad/s
  double engine_torque_nm = 0.0; // combustion minus drag (plus starter), at the crank
  double turbine_torque_nm = 0.0;  // automatic: the converter's; manual: the clutch's
  double wheel_torque_total_nm = 0.0;  // to all driven wheels together
  int gear = 0;                  // engaged: -1, 0, 1..n
  bool running = true;
  bool stalled = false;          // stopped by load below the stall speed (not by the key)
  bool clutch_locked = false;    // manual: the clutch transmitted without slip this tick
  double idle_throttle = 0.0;    // what the idle governor adds
};

// The share of the clutch's capacity that the pedal leaves: full up to 15 % of the travel (free
// play), none past 85 % (the release bearing has lifted the plate), linear between.
double clutch_engagement(double pedal);

// Engine lubrication: a gear pump on the crankshaft, so the pressure follows engine speed (a
// stopped engine pumps nothing, a cranking one a little) up to the relief valve's setting; the
// oil warning lamp's switch closes below its threshold. Figures of a warm diesel's circuit: about
// 1.4 bar at a 700 rpm idle, the relief valve at 4.5 bar, the lamp's switch at 0.5 bar.
struct OilPressureDef {
  double pa_per_rpm = 200.0;       // 2 bar per 1000 rpm below the relief valve
  double relief_pa = 4.5e5;
  double low_switch_pa = 0.5e5;    // the warning lamp lights below this
};
double oil_pressure_pa(double engine_rpm, const OilPressureDef& def = {});

class Powertrain {
public:
  explicit Powertrain(const EngineDef& engine, const TransmissionDef& transmission);
  void reset(bool running);
  // Engages the forward gear the shift map would hold at this driven-wheel speed (light
  // throttle), so that a vehicle started at speed does not begin in first gear.
  void preselect_gear(double driven_wheel_omega);
  // One tick. Returns the torque at the wheels to split among the driven wheels.
  double advance(const PowertrainInput& in, double dt_s);
  const PowertrainState& state() const { return s_; }
  double total_ratio() const;  // engine (turbine) revolutions per wheel revolution, signed
  double rpm() const;
  int forward_gears() const { return static_cast<int>(trans_.forward_ratios.size()); }

private:
  double gear_ratio(int gear) const;
  double transfer_ratio() const;  // gearbox output to wheel: transfer case, final drive, hub
  void shift_logic(const PowertrainInput& in, double turbine_omega, double dt_s);
  void start_and_stop(const PowertrainInput& in);
  double engine_torque(double throttle_demand, bool starter, double dt_s);
  double converter_pump_torque(double engine_omega, double turbine_omega, double& turbine_torque) const;
  double clutch_torque(const PowertrainInput& in, double engine_torque_nm, double ratio, double dt_s);

  EngineDef engine_;
  TransmissionDef trans_;
  PowertrainState s_;
  double shift_timer_s_ = 0.0;
  double idle_integral_ = 0.0;
  bool low_range_ = false;
};

}  // namespace cabsim::vehicle
