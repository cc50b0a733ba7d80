#include "cab_io/controller_input_source.hpp"

#include <algorithm>
#include <cmath>

namespace cabsim::cab {

namespace {

double axis_value(const ControllerSnapshot& s, int axis) {
  return axis >= 0 && axis < ControllerSnapshot::kMaxAxes ? s.axes[static_cast<std::size_t>(axis)] : 0.0;
}

// Moves `value` toward `target` by at most rate * dt, landing exactly on it (a released key gives
// a pedal at exactly 0, not a rounding residue).
double ramp(double value, double target, double rate_per_s, double dt_s) {
  const double step = rate_per_s * dt_s;
  if (std::abs(target - value) <= step) return target;
  return value + std::copysign(step, target - value);
}

bool is_h_slot(ControlAction a) { return a >= ControlAction::gear_reverse && a <= ControlAction::gear_9; }
int h_slot_gear(ControlAction a) {
  return a == ControlAction::gear_reverse ? -1 : static_cast<int>(a) - static_cast<int>(ControlAction::gear_1) + 1;
}

}  // namespace

ControllerMapper::ControllerMapper(ControllerMapping mapping)
    : mapping_(std::move(mapping)), was_held_(mapping_.bindings.size(), false), gear_(mapping_.start_gear) {
  for (const ButtonBinding& b : mapping_.bindings) {
    if (b.action != ControlAction::ignition) continue;
    ignition_bound_ = true;
    // A toggled ignition starts on, as DriverInput's default: the engine may be started at once.
    if (b.mode == BindingMode::toggle) toggled_ |= static_cast<std::uint16_t>(CabButton::ignition);
  }
}

bool ControllerMapper::sources_ok(const ControllerSnapshot& s) const {
  if (mapping_.uses_controller()) return s.connected;
  return s.keyboard_available;
}

bool ControllerMapper::held(const ButtonBinding& b, const ControllerSnapshot& s) const {
  switch (b.source) {
    case ButtonBinding::Source::button: return s.connected && s.button(b.index);
    case ButtonBinding::Source::hat:
      return s.connected && b.index < ControllerSnapshot::kMaxHats && (s.hats[static_cast<std::size_t>(b.index)] & b.hat_mask) != 0;
    case ButtonBinding::Source::key: return s.keyboard_available && s.key(b.index);
  }
  return false;
}

ControllerMapper::Analogue ControllerMapper::device_axes(const ControllerSnapshot& s) const {
  const ControllerMapping& m = mapping_;
  Analogue a;
  if (m.steer.axis >= 0) a.steer = calibrate_bipolar(m.steer.calibration, axis_value(s, m.steer.axis));
  if (m.throttle.axis >= 0) a.throttle = calibrate_unipolar(m.throttle.calibration, axis_value(s, m.throttle.axis));
  if (m.brake.axis >= 0) a.brake = calibrate_unipolar(m.brake.calibration, axis_value(s, m.brake.axis));
  if (m.clutch.axis >= 0) a.clutch = calibrate_unipolar(m.clutch.calibration, axis_value(s, m.clutch.axis));
  if (m.pedals.axis >= 0) {  // one axis for both: one half throttle, the other brake
    const double v = calibrate_bipolar(m.pedals.calibration, axis_value(s, m.pedals.axis));
    a.throttle = std::max(v, 0.0);
    a.brake = std::max(-v, 0.0);
  }
  return a;
}

ControllerMapper::Analogue ControllerMapper::keyboard_axes(const ControllerSnapshot& s, double dt_s) {
  const KeyboardDef& k = mapping_.keyboard;
  bool on[kControlActionCount] = {};
  for (const ButtonBinding& b : mapping_.bindings)
    if (b.source == ButtonBinding::Source::key && held(b, s)) on[static_cast<int>(b.action)] = true;
  auto is_on = [&](ControlAction a) { return on[static_cast<int>(a)]; };
  Analogue& a = keyboard_;
  // Positive steer turns left. Both arrows, or none: back to the centre.
  const double steer_target = (is_on(ControlAction::steer_left) ? 1.0 : 0.0) - (is_on(ControlAction::steer_right) ? 1.0 : 0.0);
  const bool returning = steer_target == 0.0 || steer_target * a.steer < 0.0;
  a.steer = ramp(a.steer, steer_target, returning ? std::max(k.steer_return_per_s, k.steer_rate_per_s) : k.steer_rate_per_s, dt_s);
  auto pedal = [&](double v, ControlAction action) {
    return is_on(action) ? ramp(v, 1.0, k.pedal_rise_per_s, dt_s) : ramp(v, 0.0, k.pedal_fall_per_s, dt_s);
  };
  a.throttle = pedal(a.throttle, ControlAction::throttle);
  a.brake = pedal(a.brake, ControlAction::brake);
  a.clutch = pedal(a.clutch, ControlAction::clutch);
  return a;
}

std::uint16_t ControllerMapper::buttons_and_gear(const ControllerSnapshot& s) {
  std::uint16_t held_bits = 0;
  for (std::size_t i = 0; i < mapping_.bindings.size(); ++i) {
    const ButtonBinding& b = mapping_.bindings[i];
    const bool now = held(b, s);
    const bool pressed = now && !was_held_[i];
    const bool released = !now && was_held_[i];
    was_held_[i] = now;
    if (is_cab_button(b.action)) {
      const auto bit = static_cast<std::uint16_t>(cab_button_of(b.action));
      if (b.mode == BindingMode::toggle && pressed) toggled_ ^= bit;
      if (b.mode == BindingMode::hold && now) held_bits |= bit;
    } else if (b.action == ControlAction::gear_up && pressed) {
      gear_ = std::min(gear_ + 1, mapping_.max_gear);
    } else if (b.action == ControlAction::gear_down && pressed) {
      gear_ = std::max(gear_ - 1, -1);
    } else if (b.action == ControlAction::gear_neutral && pressed) {
      gear_ = 0;
    } else if (is_h_slot(b.action)) {
      // An H-shifter's gate: in gear while the lever holds the switch, neutral when it leaves it.
      const int g = std::min(h_slot_gear(b.action), mapping_.max_gear);
      if (pressed) gear_ = g;
      if (released && gear_ == g) gear_ = 0;
    }
  }
  std::uint16_t bits = static_cast<std::uint16_t>(held_bits | toggled_);
  if (!ignition_bound_) bits |= static_cast<std::uint16_t>(CabButton::ignition);
  return bits;
}

DriverInput ControllerMapper::map(const ControllerSnapshot& s, double time_s) {
  const double dt = last_time_s_ ? std::max(0.0, time_s - *last_time_s_) : 0.0;
  last_time_s_ = time_s;
  // While the device is gone its last values stand (as a cab link's last frame): the safe state
  // decides what reaches the vehicle, and a released trigger never reads as half throttle.
  if (s.connected) device_ = device_axes(s);
  const Analogue k = keyboard_axes(s, dt);
  DriverInput in;
  in.buttons = buttons_and_gear(s);
  in.gear = gear_;
  in.steer = std::clamp(device_.steer + k.steer, -1.0, 1.0);
  in.throttle = std::max(device_.throttle, k.throttle);
  in.brake = std::max(device_.brake, k.brake);
  in.clutch = std::max(device_.clutch, k.clutch);
  return sanitized(in);
}

ControllerInputSource::ControllerInputSource(ControllerLink& link, ControllerMapping mapping)
    : link_(link), mapper_(mapping), filter_(mapping.safe_state), snapshot_(&link.latest()) {
  mapped_ = mapper_.map(*snapshot_, 0.0);
}

DriverInput ControllerInputSource::sample(double time_s) {
  snapshot_ = &link_.latest();
  mapped_ = mapper_.map(*snapshot_, time_s);
  return filter_.apply(mapped_, mapper_.sources_ok(*snapshot_), time_s);
}

}  // namespace cabsim::cab
