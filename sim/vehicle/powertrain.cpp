#include "sim/vehicle/powertrain.hpp"

#include <algorithm>
#include <cmath>

namespace cabsim::vehicle {

namespace {
constexpr double kRpmPerRadS = 60.0 / (2.0 * M_PI);
}

double clutch_engagement(double pedal) { return std::clamp((0.85 - pedal) / 0.7, 0.0, 1.0); }

double oil_pressure_pa(double engine_rpm, const OilPressureDef& def) {
  return std::clamp(def.pa_per_rpm * engine_rpm, 0.0, def.relief_pa);
}

Powertrain::Powertrain(const EngineDef& engine, const TransmissionDef& transmission)
    : engine_(engine), trans_(transmission) {
  reset(true);
}

void Powertrain::reset(bool running) {
  s_ = PowertrainState{};
  s_.running = running;
  s_.engine_omega = running ? engine_.idle_rpm / kRpmPerRadS : 0.0;
  s_.gear = 1;
  shift_timer_s_ = 0.0;
  idle_integral_ = 0.0;
}

double Powertrain::transfer_ratio() const {
  const double transfer = low_range_ ? trans_.transfer_low_ratio : trans_.transfer_high_ratio;
  return transfer * trans_.final_drive_ratio * trans_.hub_ratio;
}

void Powertrain::preselect_gear(double driven_wheel_omega) {
  const double output_omega = driven_wheel_omega * transfer_ratio();
  const int top = forward_gears();
  int gear = 1;
  while (gear < top && output_omega * gear_ratio(gear) * kRpmPerRadS > trans_.upshift_rpm_light) ++gear;
  s_.gear = gear;
  if (s_.running) s_.engine_omega = std::max(s_.engine_omega, output_omega * gear_ratio(gear));
}

double Powertrain::rpm() const { return s_.engine_omega * kRpmPerRadS; }

double Powertrain::gear_ratio(int gear) const {
  if (gear < 0) return trans_.reverse_ratio;
  if (gear == 0) return 0.0;
  return trans_.forward_ratios[static_cast<std::size_t>(std::min(gear, forward_gears()) - 1)];
}

double Powertrain::total_ratio() const { return gear_ratio(s_.gear) * transfer_ratio(); }

void Powertrain::shift_logic(const PowertrainInput& in, double turbine_omega, double dt_s) {
  if (trans_.manual()) {  // the lever is the gear; no synchromesh or shift time is modelled
    s_.gear = std::clamp(in.gear_request, -1, forward_gears());
    return;
  }
  shift_timer_s_ = std::max(0.0, shift_timer_s_ - dt_s);
  if (in.gear_request <= 0) {  // reverse and neutral are the driver's choice
    s_.gear = in.gear_request;
    return;
  }
  if (s_.gear <= 0) s_.gear = 1;
  if (shift_timer_s_ > 0.0) return;
  const double turbine_rpm = turbine_omega * kRpmPerRadS;
  const double th = std::clamp(in.throttle, 0.0, 1.0);
  const double up = trans_.upshift_rpm_light + th * (trans_.upshift_rpm_full - trans_.upshift_rpm_light);
  const double down = trans_.downshift_rpm_light + th * (trans_.downshift_rpm_full - trans_.downshift_rpm_light);
  const int top = forward_gears();
  if (s_.gear < top && turbine_rpm > up) {
    ++s_.gear;
    shift_timer_s_ = trans_.shift_time_s;
  } else if (s_.gear > 1 && turbine_rpm * gear_ratio(s_.gear - 1) / gear_ratio(s_.gear) < up * 0.85 &&
             turbine_rpm < down) {
    --s_.gear;
    shift_timer_s_ = trans_.shift_time_s;
  }
}

void Powertrain::start_and_stop(const PowertrainInput& in) {
  if (!in.ignition || in.engine_failure) {
    s_.running = false;
    return;
  }
  // The engine catches once turned above its firing speed with the ignition on: by the starter,
  // or by the wheels through an engaged clutch (a push start).
  if (!s_.running && rpm() > engine_.firing_rpm) {
    s_.running = true;
    s_.stalled = false;
  }
}

double Powertrain::engine_torque(double throttle_demand, bool starter, double dt_s) {
  const double rpm_now = rpm();
  double throttle = std::clamp(throttle_demand, 0.0, 1.0);
  s_.idle_throttle = 0.0;
  // Idle governor: a PI loop that opens the throttle when rpm falls below idle.
  if (s_.running) {
    const double error = (engine_.idle_rpm - rpm_now) / engine_.idle_rpm;
    idle_integral_ = std::clamp(idle_integral_ + error * dt_s * 4.0, 0.0, 0.5);
    s_.idle_throttle = std::clamp(2.0 * error + idle_integral_, 0.0, 0.6);
    throttle = std::max(throttle, s_.idle_throttle);
    if (rpm_now > engine_.max_rpm) throttle = 0.0;  // governor cut-off
  } else {
    idle_integral_ = 0.0;
  }
  const double full = engine_.full_load_torque_nm(rpm_now);
  const double drag = engine_.drag_torque_nm(rpm_now);
  // A stopped engine keeps its friction and compression losses down to rest: at least the drag
  // at idle (the map's drag vanishes at low rpm, where a real engine's compression stops it
  // within a second or two), fading over the last 50 rpm so that it comes to rest smoothly.
  const double stopped_drag = std::min(drag, engine_.drag_torque_nm(engine_.idle_rpm)) * std::min(1.0, rpm_now / 50.0);
  double torque = s_.running ? drag + throttle * (full - drag) : stopped_drag;
  if (starter && !s_.running) torque += engine_.starter_torque_nm;
  return torque;
}

double Powertrain::converter_pump_torque(double engine_omega, double turbine_omega, double& turbine_torque) const {
  // Capacity factor K = omega_pump / sqrt(T_pump). When the turbine overruns the pump (engine
  // braking) the roles swap and the same maps are used with the inverse speed ratio.
  const double we = std::max(engine_omega, 0.0);
  const double wt = turbine_omega;
  if (we < 1e-3 && std::fabs(wt) < 1e-3) {
    turbine_torque = 0.0;
    return 0.0;
  }
  if (wt <= we) {
    const double sr = std::clamp(wt / std::max(we, 1e-3), 0.0, 1.0);
    const double k = trans_.converter_capacity(sr);
    const double pump = (we / k) * (we / k);
    turbine_torque = pump * trans_.converter_torque_ratio(sr);
    return pump;
  }
  const double sr = std::clamp(we / wt, 0.0, 1.0);
  const double k = trans_.converter_capacity(sr);
  const double t = (wt / k) * (wt / k);
  turbine_torque = -t;
  return -t;
}

double Powertrain::clutch_torque(const PowertrainInput& in, double engine_torque_nm, double ratio, double dt_s) {
  const double capacity = trans_.clutch_max_torque_nm * clutch_engagement(in.clutch_pedal);
  s_.clutch_locked = false;
  if (s_.gear == 0 || capacity <= 0.0) return 0.0;
  // Engine side: inertia I_e, torque T_e. Gearbox side, seen at the clutch: speed n w, inertia
  // J / (eta n^2), free acceleration n a. The torque that ends the tick at one speed:
  //   w_e + dt (T_e - T) / I_e = n (w + dt (a + eta n T / J)).
  const DrivelineLoad& l = in.load;
  auto needed = [&](double eta) {
    return (s_.engine_omega - ratio * l.omega + dt_s * (engine_torque_nm / engine_.inertia_kgm2 - ratio * l.free_accel)) /
           (dt_s * (1.0 / engine_.inertia_kgm2 + eta * ratio * ratio / l.inertia_kgm2));
  };
  double torque = needed(trans_.efficiency);
  if (torque < 0.0) torque = needed(1.0 / trans_.efficiency);  // overrun: the losses act the other way
  s_.clutch_locked = std::fabs(torque) <= capacity;
  return std::clamp(torque, -capacity, capacity);
}

double Powertrain::advance(const PowertrainInput& in, double dt_s) {
  low_range_ = in.low_range;
  const double output_omega = in.load.omega * transfer_ratio();
  shift_logic(in, output_omega * gear_ratio(s_.gear), dt_s);
  const double ratio = gear_ratio(s_.gear) * transfer_ratio();  // engine side per wheel
  start_and_stop(in);
  const double engine_torque_nm = engine_torque(in.throttle, in.starter && in.ignition && !in.engine_failure, dt_s);
  s_.engine_torque_nm = engine_torque_nm;

  double gearbox_input_torque = 0.0;  // turbine or clutch, driving the gearbox
  double engine_load = 0.0;           // pump or clutch, braking the engine
  if (trans_.manual()) {
    gearbox_input_torque = engine_load = clutch_torque(in, engine_torque_nm, ratio, dt_s);
  } else if (s_.gear != 0) {
    engine_load = converter_pump_torque(s_.engine_omega, in.load.omega * ratio, gearbox_input_torque);
  }
  s_.turbine_torque_nm = gearbox_input_torque;

  s_.engine_omega += dt_s * (engine_torque_nm - engine_load) / engine_.inertia_kgm2;
  s_.engine_omega = std::max(0.0, s_.engine_omega);
  if (s_.running && rpm() < engine_.stall_rpm) {
    s_.running = false;
    s_.stalled = true;
  }

  const double efficiency = gearbox_input_torque >= 0.0 ? trans_.efficiency : 1.0 / trans_.efficiency;
  s_.wheel_torque_total_nm = gearbox_input_torque * ratio * efficiency;
  return s_.wheel_torque_total_nm;
}

}  // namespace cabsim::vehicle
