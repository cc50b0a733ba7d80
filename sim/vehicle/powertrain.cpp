#include "sim/vehicle/powertrain.hpp"

#include <algorithm>
#include <cmath>

namespace cabsim::vehicle {

namespace {
constexpr double kRpmPerRadS = 60.0 / (2.0 * M_PI);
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

void Powertrain::preselect_gear(double driven_wheel_omega) {
  const double transfer = low_range_ ? trans_.transfer_low_ratio : trans_.transfer_high_ratio;
  const double output_omega = driven_wheel_omega * trans_.hub_ratio * trans_.final_drive_ratio * transfer;
  const int top = static_cast<int>(trans_.forward_ratios.size());
  int gear = 1;
  while (gear < top && output_omega * gear_ratio(gear) * kRpmPerRadS > trans_.upshift_rpm_light) ++gear;
  s_.gear = gear;
  if (s_.running) s_.engine_omega = std::max(s_.engine_omega, output_omega * gear_ratio(gear));
}

double Powertrain::rpm() const { return s_.engine_omega * kRpmPerRadS; }

double Powertrain::gear_ratio(int gear) const {
  if (gear < 0) return trans_.reverse_ratio;
  if (gear == 0) return 0.0;
  return trans_.forward_ratios[static_cast<std::size_t>(std::min<int>(gear, static_cast<int>(trans_.forward_ratios.size())) - 1)];
}

double Powertrain::total_ratio() const {
  const double transfer = low_range_ ? trans_.transfer_low_ratio : trans_.transfer_high_ratio;
  return gear_ratio(s_.gear) * trans_.final_drive_ratio * transfer * trans_.hub_ratio;
}

void Powertrain::shift_logic(const PowertrainInput& in, double turbine_omega, double dt_s) {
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
  const int top = static_cast<int>(trans_.forward_ratios.size());
  if (s_.gear < top && turbine_rpm > up) {
    ++s_.gear;
    shift_timer_s_ = trans_.shift_time_s;
  } else if (s_.gear > 1 && turbine_rpm * gear_ratio(s_.gear - 1) / gear_ratio(s_.gear) < up * 0.85 &&
             turbine_rpm < down) {
    --s_.gear;
    shift_timer_s_ = trans_.shift_time_s;
  }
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

double Powertrain::advance(const PowertrainInput& in, double dt_s) {
  low_range_ = in.low_range;
  const double transfer = low_range_ ? trans_.transfer_low_ratio : trans_.transfer_high_ratio;
  const double output_omega = in.driven_wheel_omega_mean * trans_.hub_ratio * trans_.final_drive_ratio * transfer;
  shift_logic(in, output_omega * gear_ratio(s_.gear), dt_s);
  const double ratio = gear_ratio(s_.gear);
  const double turbine_omega = output_omega * ratio;

  // Engine: combustion torque scales with throttle between the drag curve and full load.
  const double rpm_now = rpm();
  if (!in.ignition) s_.running = false;
  if (!s_.running && in.ignition && in.starter && rpm_now > engine_.stall_rpm * 1.2) {
    s_.running = true;
    s_.stalled = false;
  }
  double throttle = std::clamp(in.throttle, 0.0, 1.0);
  // Idle governor: a PI loop that opens the throttle when rpm falls below idle.
  if (s_.running) {
    const double error = (engine_.idle_rpm - rpm_now) / engine_.idle_rpm;
    idle_integral_ = std::clamp(idle_integral_ + error * dt_s * 4.0, 0.0, 0.5);
    s_.idle_throttle = std::clamp(2.0 * error + idle_integral_, 0.0, 0.6);
    throttle = std::max(throttle, s_.idle_throttle);
    if (rpm_now > engine_.max_rpm) throttle = 0.0;  // governor cut-off
  }
  const double full = engine_.full_load_torque_nm(rpm_now);
  const double drag = engine_.drag_torque_nm(rpm_now);
  double engine_torque = s_.running ? drag + throttle * (full - drag) : drag * std::min(1.0, rpm_now / 200.0);
  if (in.starter && in.ignition && !s_.running) engine_torque += engine_.starter_torque_nm;
  s_.engine_torque_nm = engine_torque;

  double turbine_torque = 0.0;
  double pump_torque = 0.0;
  if (s_.gear != 0) pump_torque = converter_pump_torque(s_.engine_omega, turbine_omega, turbine_torque);
  s_.turbine_torque_nm = turbine_torque;

  s_.engine_omega += dt_s * (engine_torque - pump_torque) / engine_.inertia_kgm2;
  s_.engine_omega = std::max(0.0, s_.engine_omega);
  if (s_.running && rpm() < engine_.stall_rpm) {
    s_.running = false;
    s_.stalled = true;
  }

  const double efficiency = turbine_torque >= 0.0 ? trans_.efficiency : 1.0 / trans_.efficiency;
  s_.wheel_torque_total_nm = turbine_torque * ratio * trans_.final_drive_ratio * transfer * trans_.hub_ratio * efficiency;
  return s_.wheel_torque_total_nm;
}

}  // namespace cabsim::vehicle
