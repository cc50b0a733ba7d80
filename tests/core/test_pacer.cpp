// The real-time pacer's figures (sim/core/pacer.hpp): a loop that starts half a second behind
// wakes late for its first two targets and on time for the third; the figures say how late, how
// often over 1 ms and over 10 ms, and which target the worst wake-up was for (the soak and the
// summary's pacing use it to find a stall in an hour's run).
#include <gtest/gtest.h>

#include <chrono>

#include "sim/core/pacer.hpp"

using namespace cabsim;

TEST(RealTimePacer, CountsStallsAndSaysWhenTheWorstWas) {
  RealTimePacer pacer(RealTimePacer::Clock::now() - std::chrono::milliseconds(500));
  pacer.wait_until(0.1);  // about 400 ms late
  pacer.wait_until(0.3);  // about 200 ms late
  pacer.wait_until(0.9);  // sleeps about 400 ms, then wakes (nearly) on time
  const LatenessFigures f = pacer.lateness();
  EXPECT_EQ(f.waits, 3);
  EXPECT_DOUBLE_EQ(f.max_at_s, 0.1);
  EXPECT_GE(f.max_ms, 400.0);
  EXPECT_GE(f.over_10ms, 2);
  EXPECT_GE(f.over_1ms, f.over_10ms);
  EXPECT_LE(f.median_ms, f.max_ms);
}
