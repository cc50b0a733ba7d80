#pragma once
// The motion platform in a session: each external step reads the driver's-head specific force
// and the vehicle's rates from the signal table, runs washout → kinematics → safety envelope,
// publishes the platform's pose, actuator lengths, state and felt motion, and hands the frame to
// the link (if any).
//
// Reads: driver/fx, driver/fy, driver/fz (m/s², vehicle frame, (0, 0, +9.81) at rest),
// vehicle/p, vehicle/q, vehicle/r (rad/s), session/safe_state (1: go to neutral and park),
// motion/command (writable: 1 engage, 2 park, 3 e-stop, 4 reset; consumed and set back to 0),
// input/buttons where the table has it (bit 9, the cab's emergency-stop button, CONTRACT:
// e-stop, latched until a reset).
// Those are their owners' (the vehicle, the session): a missing one is an InputError.
// Publishes: motion/x, y, z, roll, pitch, yaw, motion/actuator/N/length and /velocity (N 0..5),
// motion/state (CONTRACT numbering), motion/felt/fx, fy, fz, p, q, r; with a Moog link also
// motion/link_ok, motion/moog/state (the base's machine state) and motion/moog/faults (its fault
// word). A Moog base that stops answering after it had answered e-stops the platform; one that
// reports a fault state is handed to on_base_fault(). After a failure ends the session
// (on_safe_stop) the platform is e-stopped to park before the link closes.
#include <array>
#include <functional>
#include <memory>
#include <optional>

#include "motion/cueing.hpp"
#include "sim/core/game_manager.hpp"
#include "sim/core/signals.hpp"

namespace cabsim::motion {
class PlatformLink;

class MotionComponent : public cabsim::Component {
public:
  // `link_uri` null: no link. The link opens here (InputError on a bad URI, RuntimeFailure if it
  // cannot be opened).
  MotionComponent(SignalTable& signals, const MotionSettings& settings, const char* link_uri,
                  double external_step_s = 0.01);
  ~MotionComponent() override;

  void on_external_step(const StepContext& ctx) override;
  // After a failure: the platform e-stopped (its fastest ramp within the envelope) to park, one
  // frame a step on the link; true once it rests there.
  bool on_safe_stop(const StepContext& ctx) override;
  // New tuning applied smoothly; geometry changes wait until the platform is parked.
  void reload(const MotionSettings& settings) {
    settings_ = settings;
    cue_->reload(settings);
  }

  // Called once when the Moog base enters a fault state, with what it says ("fault 2: envelope,
  // comm"). The application puts the session into its safe state through recorded requests,
  // so a replay (which has no base) does the same at the same step; without a handler the
  // platform is e-stopped here.
  void on_base_fault(std::function<void(const std::string& why)> handler) { on_base_fault_ = std::move(handler); }

  const MotionFrame& frame() const { return cue_->frame(); }
  SafetyEnvelope& envelope() { return cue_->envelope(); }

private:
  void publish(const MotionFrame& f);

  SignalTable& signals_;
  MotionSettings settings_;
  double dt_;
  std::unique_ptr<MotionCueing> cue_;
  std::unique_ptr<PlatformLink> link_;
  std::array<SignalId, 6> in_{};  // fx, fy, fz, p, q, r
  SignalId safe_state_{};
  std::optional<SignalId> buttons_;
  Signal command_;
  std::array<Signal, 6> pose_{};
  std::array<Signal, 6> length_{}, velocity_{};
  std::array<Signal, 6> felt_{};
  Signal state_;
  Signal link_ok_, moog_state_, moog_faults_;  // bound only with a Moog link
  bool moog_answered_ = false;
  bool moog_fault_ = false;
  std::function<void(const std::string&)> on_base_fault_;
  bool started_ = false;
  bool auto_engage_ = false;  // engage_on_start not yet done (waiting for the safe state to end)
};

}  // namespace cabsim::motion

namespace cabsim {
using motion::MotionComponent;
using motion::MotionSettings;
using motion::load_motion_settings;  // calibration/platform.toml + washout.toml, InputError on a bad file
}
