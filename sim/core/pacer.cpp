#include "sim/core/pacer.hpp"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <cstring>
#include <thread>

namespace cabsim {

RealTimePacer::RealTimePacer(Clock::time_point start) : start_(start), bins_(kBins, 0) {}

void RealTimePacer::wait_until(double sim_time_s) {
  const auto target = start_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(sim_time_s));
  if (Clock::now() < target) std::this_thread::sleep_until(target);
  const double late_s = std::max(0.0, std::chrono::duration<double>(Clock::now() - target).count());
  const auto bin = std::min(kBins - 1, static_cast<std::size_t>(late_s / kBinS));
  ++bins_[bin];
  ++waits_;
  if (late_s > 1e-3) ++over_1ms_;
  if (late_s > 10e-3) ++over_10ms_;
  if (late_s > max_s_) {
    max_s_ = late_s;
    max_at_s_ = sim_time_s;
  }
}

void RealTimePacer::resume(Clock::time_point now, double sim_time_s) {
  start_ = now - std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(sim_time_s));
}

LatenessFigures RealTimePacer::lateness() const {
  LatenessFigures f;
  f.waits = waits_;
  f.over_1ms = over_1ms_;
  f.over_10ms = over_10ms_;
  f.max_ms = max_s_ * 1e3;
  f.max_at_s = max_at_s_;
  if (waits_ == 0) return f;
  // The upper edge of the bin holding the quantile (an upper bound, 10 us fine), capped by the max.
  auto quantile_ms = [&](double q) {
    const auto rank = static_cast<std::int64_t>(q * static_cast<double>(waits_ - 1));
    std::int64_t seen = 0;
    for (std::size_t b = 0; b < kBins; ++b) {
      seen += bins_[b];
      if (seen > rank) return std::min(static_cast<double>(b + 1) * kBinS, max_s_) * 1e3;
    }
    return f.max_ms;
  };
  f.median_ms = quantile_ms(0.5);
  f.p99_ms = quantile_ms(0.99);
  return f;
}

RealTimePriority::RealTimePriority(int priority) {
  sched_param old{};
  if (pthread_getschedparam(pthread_self(), &old_policy_, &old) != 0) {
    why_not_ = "cannot read the thread's scheduling policy";
    return;
  }
  old_priority_ = old.sched_priority;
  sched_param p{};
  p.sched_priority = std::clamp(priority, sched_get_priority_min(SCHED_FIFO), sched_get_priority_max(SCHED_FIFO));
  const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
  if (error != 0) {
    why_not_ = std::string("no real-time priority for the simulation thread (") + std::strerror(error) +
               "; run as root or give the user an rtprio limit)";
    return;
  }
  active_ = true;
}

RealTimePriority::~RealTimePriority() {
  if (!active_) return;
  sched_param p{};
  p.sched_priority = old_priority_;
  pthread_setschedparam(pthread_self(), old_policy_, &p);
}

}  // namespace cabsim
