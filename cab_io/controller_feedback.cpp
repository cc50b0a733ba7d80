#include "cab_io/controller_feedback.hpp"

#include <algorithm>
#include <cmath>

#include "sim/core/driver_input.hpp"

namespace cabsim::cab {

namespace {

// As CabOutputComponent: a signal this component reads is declared (read-only, 0) when its
// owner has not declared it yet; the owner declaring it later re-binds to the same slot.
SignalId bind(SignalTable& t, std::string_view name, SignalKind kind, std::string_view unit) {
  if (auto id = t.find(name)) return *id;
  t.add(name, SignalSpec{.unit = unit, .kind = kind});
  return t.resolve(name);
}

}  // namespace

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
  torque_ = bind(signals, "steering/wheel_torque_nm", SignalKind::real, "N*m");
  safe_state_ = bind(signals, "session/safe_state", SignalKind::boolean, "bool");
  buttons_ = bind(signals, "input/buttons", SignalKind::integer, "");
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
