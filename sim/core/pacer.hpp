#pragma once
// Paces a loop against the wall clock and measures how late it wakes: wait_until(t) sleeps until
// `t` seconds of simulation time after the start have passed on the steady clock, then records
// now - target (0 or more: a loop that is behind does not sleep and records how far behind it is).
// The lateness is kept as a histogram of 10 us bins (to 100 ms, the rest in the last bin) and an
// exact maximum, so a session of hours costs a fixed 80 kB and no allocation while running.
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace cabsim {

struct LatenessFigures {
  std::int64_t waits = 0;
  double median_ms = 0.0, p99_ms = 0.0, max_ms = 0.0;
  double max_at_s = 0.0;       // the simulation time the latest wake-up was for
  std::int64_t over_1ms = 0;   // waits that woke more than 1 ms late
  std::int64_t over_10ms = 0;  // and more than 10 ms: a stall rather than a late tick
};

class RealTimePacer {
public:
  using Clock = std::chrono::steady_clock;
  explicit RealTimePacer(Clock::time_point start = Clock::now());
  void wait_until(double sim_time_s);
  // Goes on after a pause: simulation time `sim_time_s` is now, so the pause is not counted as
  // lateness. The figures so far are kept (the pause itself makes no wake-ups to count).
  void resume(Clock::time_point now, double sim_time_s);
  LatenessFigures lateness() const;
  Clock::time_point start() const { return start_; }

private:
  static constexpr double kBinS = 10e-6;
  static constexpr std::size_t kBins = 10000;
  Clock::time_point start_;
  std::vector<std::uint32_t> bins_;
  std::int64_t waits_ = 0, over_1ms_ = 0, over_10ms_ = 0;
  double max_s_ = 0.0, max_at_s_ = 0.0;
};

// The calling thread at a real-time priority (SCHED_FIFO) while this lives, its old policy back
// after: a simulation thread that wakes every tick then preempts the render thread, Mesa's
// llvmpipe workers and a local X server, which otherwise delay its wake-up by milliseconds on a
// machine with fewer cores than busy threads. Threads the holder creates meanwhile would inherit
// the policy, so the session holds it only around its loop. Without the privilege (not root, no
// rtprio limit) it does nothing and says why.
class RealTimePriority {
public:
  explicit RealTimePriority(int priority);
  ~RealTimePriority();
  RealTimePriority(const RealTimePriority&) = delete;
  RealTimePriority& operator=(const RealTimePriority&) = delete;
  bool active() const { return active_; }
  const std::string& why_not() const { return why_not_; }

private:
  bool active_ = false;
  int old_policy_ = 0;
  int old_priority_ = 0;
  std::string why_not_;
};

}  // namespace cabsim
