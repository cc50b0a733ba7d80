#pragma once
// Force feedback for a desk wheel: the vehicle's steering-wheel torque
// (`steering/wheel_torque_nm`, positive turning the wheel to the left) shaped exactly as the
// cab's counter-torque motor gets it in $CABOUT — limited to ±max_torque_nm, rate-limited to
// torque_rate_nm_per_s, and zero at once (not ramped) in the safe state, on the emergency-stop
// button, or when the device is gone — then scaled to the device's force (-1..1 of its full
// force, times gain) and handed to the ControllerLink, which updates the SDL effect at 50 Hz.
#include <optional>

#include "cab_io/controller_link.hpp"
#include "cab_io/controller_mapping.hpp"
#include "sim/core/game_manager.hpp"
#include "sim/core/signals.hpp"

namespace cabsim::cab {

// The torque → device level computation on its own, on simulation time.
class FeedbackShaper {
public:
  explicit FeedbackShaper(FeedbackDef def) : def_(def) {}
  // Returns the device level, -1..1. `must_be_zero`: safe state, e-stop or no device.
  double next(double wanted_torque_nm, double dt_s, bool must_be_zero);
  double torque_nm() const { return torque_nm_; }  // as last commanded, after limits

private:
  FeedbackDef def_;
  double torque_nm_ = 0.0;
};

class ControllerFeedbackComponent : public cabsim::Component {
public:
  ControllerFeedbackComponent(SignalTable& signals, ControllerLink& link, FeedbackDef def);
  ~ControllerFeedbackComponent() override;

  void on_external_step(const StepContext& ctx) override;
  // Paused: time stands still and nobody holds the vehicle: no force.
  void on_paused(const StepContext& ctx) override;

  double level() const { return level_; }

private:
  SignalTable& signals_;
  ControllerLink& link_;
  FeedbackShaper shaper_;
  SignalId torque_, safe_state_, buttons_;
  Signal connected_, level_signal_;
  double level_ = 0.0;
};

}  // namespace cabsim::cab
