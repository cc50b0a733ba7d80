#pragma once
// Where a session's DriverInput comes from: a cab link, a game controller, a script, a recording
// or the virtual driver. The session samples its source on the simulation thread once per
// external step, or before every tick when the source says sampled_every_tick() (a cab or a
// controller: a line is then applied within a tick of its arrival, not up to a whole step
// later); what it samples is what the recorder stores, so a replay applies exactly the same
// inputs at exactly the same ticks.
#include "sim/core/driver_input.hpp"

namespace cabsim {

class InputSource {
public:
  virtual ~InputSource() = default;
  // `time_s` is the simulation time at the start of the step about to be computed.
  virtual DriverInput sample(double time_s) = 0;
  // True while the source is healthy; a cab link that timed out says false and the session goes
  // to its safe state (CONTRACT).
  virtual bool link_ok() const { return true; }
  // True for a live source: the session then also paces itself tick by tick in real time.
  virtual bool sampled_every_tick() const { return false; }
};

}  // namespace cabsim
