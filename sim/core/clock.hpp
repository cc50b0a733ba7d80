#pragma once
// The simulation clock: an internal tick (physics, default 1 ms) and an external step (outputs,
// default 10 ms) that is a whole number of ticks. Time is tick_count * tick_s, never a running
// sum, so it does not drift and is the same number in a run and its replay.
#include <cstdint>

namespace cabsim {

struct ClockDef {
  double tick_s = 0.001;
  double external_step_s = 0.01;
};

class Clock {
public:
  // Throws InputError when the external step is not a whole multiple of the tick, or either is
  // not positive and finite.
  explicit Clock(const ClockDef& def = {});

  double tick_s() const { return tick_s_; }
  double external_step_s() const { return tick_s_ * ticks_per_step_; }
  std::int64_t ticks_per_step() const { return ticks_per_step_; }
  std::int64_t tick_count() const { return ticks_; }
  double time_s() const { return static_cast<double>(ticks_) * tick_s_; }
  void advance_tick() { ++ticks_; }
  void reset() { ticks_ = 0; }

private:
  double tick_s_;
  std::int64_t ticks_per_step_;
  std::int64_t ticks_ = 0;
};

}  // namespace cabsim
