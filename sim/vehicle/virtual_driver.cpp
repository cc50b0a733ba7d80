#include "sim/vehicle/virtual_driver.hpp"

#include <algorithm>
#include <cmath>

namespace cabsim::vehicle {

VirtualDriver::VirtualDriver(const VirtualDriverDef& def, const SignalTable& signals)
    : def_(def),
      signals_(signals),
      x_(signals.resolve("vehicle/x")),
      y_(signals.resolve("vehicle/y")),
      yaw_(signals.resolve("vehicle/yaw")),
      speed_(signals.resolve("vehicle/speed")) {}

std::array<double, 2> VirtualDriver::preview_point(double x, double y, double distance) {
  const std::size_t n = def_.path.size();
  const std::size_t segments = def_.closed ? n : n - 1;
  // Advance the current segment while the next one is nearer (a local search keeps the driver
  // from jumping across a loop where two parts of the path pass close to each other).
  auto distance_to_segment = [&](std::size_t s, double& along) {
    const auto& a = def_.path[s % n];
    const auto& b = def_.path[(s + 1) % n];
    const double dx = b[0] - a[0], dy = b[1] - a[1];
    const double len2 = std::max(dx * dx + dy * dy, 1e-12);
    along = std::clamp(((x - a[0]) * dx + (y - a[1]) * dy) / len2, 0.0, 1.0);
    return std::hypot(a[0] + along * dx - x, a[1] + along * dy - y);
  };
  double along = 0.0;
  for (int guard = 0; guard < static_cast<int>(segments); ++guard) {
    double next_along;
    if (!def_.closed && segment_ + 1 >= segments) break;
    const double here = distance_to_segment(segment_, along);
    const double next = distance_to_segment((segment_ + 1) % segments, next_along);
    if (next <= here) segment_ = (segment_ + 1) % segments;
    else break;
  }
  distance_to_segment(segment_, along);
  // Walk `distance` along the path from the nearest point.
  std::size_t s = segment_;
  double remaining = distance;
  double t = along;
  for (std::size_t guard = 0; guard < 4 * n; ++guard) {
    const auto& a = def_.path[s % n];
    const auto& b = def_.path[(s + 1) % n];
    const double len = std::hypot(b[0] - a[0], b[1] - a[1]);
    const double left = (1.0 - t) * len;
    if (remaining <= left || (!def_.closed && s + 1 >= segments)) {
      const double f = len > 1e-9 ? std::min(1.0, t + remaining / len) : 1.0;
      return {a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])};
    }
    remaining -= left;
    t = 0.0;
    s = (s + 1) % segments;
  }
  return def_.path[s % n];
}

DriverInput VirtualDriver::sample(double time_s) {
  DriverInput in;
  const double x = signals_.value(x_), y = signals_.value(y_), yaw = signals_.value(yaw_);
  const double speed = signals_.value(speed_);
  const double dt = std::clamp(time_s - last_time_, 0.0, 0.1);
  last_time_ = time_s;
  if (def_.path.size() < 2) return in;

  const double preview = std::max(def_.min_preview_m, def_.preview_time_s * std::fabs(speed));
  const auto target = preview_point(x, y, preview);
  const double dx = target[0] - x, dy = target[1] - y;
  const double heading_error = std::remainder(std::atan2(dy, dx) - yaw, 2.0 * M_PI);
  const double distance = std::max(std::hypot(dx, dy), 1e-3);
  // Pure pursuit: the arc through the preview point has curvature 2 sin(e) / d.
  const double road_wheel = std::atan(2.0 * def_.wheelbase_m * std::sin(heading_error) / distance);
  in.steer = std::clamp(road_wheel / def_.max_road_wheel_angle_rad, -1.0, 1.0);

  // Slow down for the path's bend ahead: keep lateral acceleration below the set limit.
  const double curvature = std::fabs(2.0 * std::sin(heading_error) / distance);
  const double bend_speed = curvature > 1e-4 ? std::sqrt(def_.max_lateral_accel_mps2 / curvature) : def_.target_speed_mps;
  const double wanted = std::min(def_.target_speed_mps, bend_speed);
  const double error = wanted - speed;
  integral_ = std::clamp(integral_ + error * dt, -10.0, 10.0);
  const double command = def_.speed_gain * error + def_.speed_integral_gain * integral_;
  in.throttle = std::clamp(command, 0.0, 1.0);
  in.brake = std::clamp(-command * 0.5, 0.0, 1.0) * (error < -0.5 ? 1.0 : 0.0);
  in.gear = 1;
  return in;
}

ManualShifter::ManualShifter(const VehicleDef& def, double wheel_radius_m, int initial_gear)
    : def_(def), radius_m_(wheel_radius_m), gear_(std::max(1, initial_gear)), target_(gear_) {}

double ManualShifter::engine_rpm_in(int gear, double speed_mps) const {
  const TransmissionDef& t = def_.transmission;
  const double ratio = t.forward_ratios[static_cast<std::size_t>(gear - 1)] *
                       (low_range_ ? t.transfer_low_ratio : t.transfer_high_ratio) *
                       t.final_drive_ratio * t.hub_ratio;
  return std::fabs(speed_mps) / radius_m_ * ratio * 60.0 / (2.0 * M_PI);
}

void ManualShifter::start_shift(int to) {
  target_ = to;
  shift_left_s_ = def_.transmission.shift_time_s;
}

DriverInput ManualShifter::apply(const DriverInput& wanted, double speed_mps, double engine_rpm, double dt_s) {
  DriverInput out = wanted;
  if (wanted.gear <= 0) return out;
  low_range_ = wanted.pressed(CabButton::low_range);
  const TransmissionDef& t = def_.transmission;
  const EngineDef& e = def_.engine;
  const int top = static_cast<int>(t.forward_ratios.size());
  const double th = std::clamp(wanted.throttle, 0.0, 1.0);
  const double up = t.upshift_rpm_light + th * (t.upshift_rpm_full - t.upshift_rpm_light);
  const double down = t.downshift_rpm_light + th * (t.downshift_rpm_full - t.downshift_rpm_light);
  // Slower than the gear can pull from just above idle: the clutch has to slip (or be down).
  const double slipping_rpm = 1.1 * e.idle_rpm;
  int best = 1;  // the highest gear that keeps the engine above the slipping speed
  while (best < top && engine_rpm_in(best + 1, speed_mps) > slipping_rpm) ++best;
  if (wanted.brake > 0.05 && th < 0.02) {
    // Braking: brake first, clutch late. The engine brakes with the wheels until it nears idle
    // (or the wheels lock and drag it down), then the clutch goes down and stays down, and the
    // lever is put in the gear for the speed. No shifts while braking.
    shift_left_s_ = 0.0;
    if (pedal_ > 0.5 || engine_rpm < 1.15 * e.idle_rpm || engine_rpm_in(gear_, speed_mps) < slipping_rpm) {
      pedal_ = 1.0;
      gear_ = target_ = best;
    }
  } else if (shift_left_s_ > 0.0) {
    // Clutch down and throttle shut for the first half; the lever moves at half time; the
    // clutch comes up over the second half.
    shift_left_s_ = std::max(0.0, shift_left_s_ - dt_s);
    const double half = 0.5 * t.shift_time_s;
    if (shift_left_s_ <= half) gear_ = target_;
    pedal_ = shift_left_s_ > half ? 1.0 : shift_left_s_ / std::max(half, 1e-3);
    out.throttle = shift_left_s_ > half ? 0.0 : wanted.throttle;
  } else if (engine_rpm_in(gear_, speed_mps) < slipping_rpm && th < 0.02) {
    // Rolling to a stop or standing: clutch down, in the gear for the speed.
    pedal_ = 1.0;
    gear_ = target_ = best;
  } else if (gear_ < top && engine_rpm_in(gear_, speed_mps) > up && engine_rpm_in(gear_ + 1, speed_mps) > slipping_rpm) {
    start_shift(gear_ + 1);
    pedal_ = 1.0;
    out.throttle = 0.0;
  } else if (gear_ > 1 && engine_rpm_in(gear_, speed_mps) < down && engine_rpm_in(gear_ - 1, speed_mps) < 0.85 * up) {
    start_shift(gear_ - 1);  // not back into the gear it just left at the upshift speed
    pedal_ = 1.0;
    out.throttle = 0.0;
  } else if (engine_rpm_in(gear_, speed_mps) < slipping_rpm) {
    // Moving off: engagement rises with the engine's speed above idle, so the engine is held
    // where its torque balances what the clutch passes.
    const double engagement = std::clamp((engine_rpm - 1.05 * e.idle_rpm) / (0.6 * e.idle_rpm), 0.0, 1.0);
    pedal_ = 0.85 - 0.7 * engagement;
  } else {
    pedal_ = 0.0;
  }
  out.clutch = std::clamp(pedal_, 0.0, 1.0);
  out.gear = gear_;
  return out;
}

}  // namespace cabsim::vehicle
