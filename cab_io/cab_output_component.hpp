#pragma once
// The cab's instruments and steering feel: every external step it reads the vehicle's signals
// (names resolved once), sends $CABOUT at 50 Hz on the cab link, optionally LFS OutGauge to a
// dashboard, and publishes the link's health as cab/* signals.
//
// Steering torque (`steering/wheel_torque_nm`, positive turning the wheel to the left) is
// limited to ±max_torque_nm and rate-limited to torque_rate_nm_per_s, and is zero at once —
// not ramped — when `session/safe_state` is 1, the emergency-stop button is pressed or the
// link is down: a motor that keeps pushing a wheel nobody controls is the hazard.
//
// It owns the cab/* signals and reads the others from their owners (the vehicle, the session):
// a missing one is an InputError when the component is made. motion/state alone is optional
// (no motion room, no "engaged" lamp); it is looked up at the first step, once every component
// of the session has declared its signals.
#include <memory>
#include <optional>

#include "cab_io/cab_link.hpp"
#include "sim/core/game_manager.hpp"
#include "sim/core/signals.hpp"

namespace cabsim::cab {

struct CabOutputDef {
  double send_period_s = 0.02;          // CONTRACT: 50 Hz
  double max_torque_nm = 8.0;           // what the counter-torque motor may give
  double torque_rate_nm_per_s = 80.0;   // fastest change the motor is asked for
  std::optional<LinkUri> outgauge;      // udp:HOST:PORT of a dashboard, if any
};

class CabOutputComponent : public cabsim::Component {
public:
  // Throws InputError when the OutGauge URI is not udp or does not resolve.
  CabOutputComponent(SignalTable& signals, CabLink& link, CabOutputDef def = {});
  ~CabOutputComponent() override;

  void on_external_step(const StepContext& ctx) override;

  double torque_nm() const { return torque_nm_; }  // as last commanded
  std::uint64_t lines_sent() const { return lines_sent_; }

private:
  struct Inputs {
    SignalId speed, rpm, gear, torque, abs, oil_low, fault, buttons, safe_state;
    SignalId indicator_left, indicator_right;  // the lamps as the flasher lights them
    SignalId throttle, brake, clutch;          // for OutGauge
    std::optional<SignalId> motion_state;      // only with the motion room
  };
  struct OutGaugeSocket;

  double read(SignalId id) const { return signals_.value(id); }
  double next_torque(double dt_s, bool must_be_zero);
  void send_cabout();
  void send_outgauge(const StepContext& ctx);

  SignalTable& signals_;
  CabLink& link_;
  CabOutputDef def_;
  Inputs in_{};
  Signal link_ok_, lines_ok_, lines_bad_, seq_gaps_;
  std::unique_ptr<OutGaugeSocket> outgauge_;
  double torque_nm_ = 0.0;
  double next_send_s_ = 0.0;
  bool started_ = false;
  std::uint16_t seq_ = 0;
  std::uint64_t lines_sent_ = 0;
};

}  // namespace cabsim::cab
