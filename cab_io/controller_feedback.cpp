#include "cab_io/controller_feedback.hpp"

#include <algorithm>
#include <cmath>

#include "sim/core/driver_input.hpp"

namespace cabsim::cab {

double FeedbackShaper::next(double wanted_torque_nm, double dt_s, bool must_be_zero) {
  if (must_be_zero || !def_.enabled) {
    torque_nm_ = 0.0;  // a motor pushing a wheel nobody controls is the hazard: no ramp down
    return 0.0;
  }
  double wanted = std::isfinite(wanted_torque_nm) ? wanted_torque_nm : 0.0;
  wanted = std::clamp(wanted, -def_.max_torque_nm, def_.max_torque_nm);
  const double step = def_.torque_rate_nm_per_s * std::max(0.0, dt_s);
  torque_nm_ = std::clamp(wanted, torque_nm_ - step, torque_nm_ + step);
  const double level = torque_nm_ / def_.max_torque_nm * def_.gain;
  return std::clamp(def_.invert ? -level : level, -1.0, 1.0);
}

ControllerFeedbackComponent::ControllerFeedbackComponent(SignalTable& signals, ControllerLink& link, FeedbackDef def)
    : signals_(signals), link_(link), shaper_(def) {
  torque_ = signals.resolve("steering/wheel_torque_nm");  // the vehicle's and the session's
  safe_state_ = signals.resolve("session/safe_state");
  buttons_ = signals.resolve("input/buttons");
  // Real-valued, as a replay re-declares the recorded externals: the log reads the same in both.
  connected_ = signals.add("controller/connected", {.unit = "bool", .description = "1 while the mapped game controller or wheel is open"});
  level_signal_ = signals.add("controller/ffb_level", {.description = "force asked of the wheel, -1..1 of its full force, + left"});
}

// The link may already be gone (the application keeps it beside the session); its own
// destructor zeroes the force.
ControllerFeedbackComponent::~ControllerFeedbackComponent() = default;

void ControllerFeedbackComponent::on_external_step(const StepContext& ctx) {
  const ControllerSnapshot& s = link_.latest();
  const auto buttons = static_cast<std::uint32_t>(signals_.value(buttons_));
  const bool estop = (buttons & static_cast<std::uint32_t>(CabButton::emergency_stop)) != 0;
  const bool zero = signals_.value(safe_state_) != 0.0 || estop || !s.connected;
  level_ = shaper_.next(signals_.value(torque_), ctx.dt_s, zero);
  connected_.set(s.connected ? 1.0 : 0.0);
  level_signal_.set(level_);
  link_.set_feedback_level(level_);
}

void ControllerFeedbackComponent::on_paused(const StepContext&) {
  level_ = shaper_.next(0.0, 0.0, true);
  level_signal_.set(level_);
  link_.set_feedback_level(level_);
}

}  // namespace cabsim::cab
