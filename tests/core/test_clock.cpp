#include <gtest/gtest.h>

#include "sim/core/clock.hpp"
#include "sim/core/error.hpp"

using namespace cabsim;

TEST(Clock, DefaultsAreOneMillisecondTickAndTenMillisecondStep) {
  Clock c;
  EXPECT_DOUBLE_EQ(c.tick_s(), 0.001);
  EXPECT_EQ(c.ticks_per_step(), 10);
  EXPECT_DOUBLE_EQ(c.external_step_s(), 0.01);
}

TEST(Clock, AcceptsWholeMultiples) {
  EXPECT_EQ(Clock(ClockDef{0.001, 0.001}).ticks_per_step(), 1);
  EXPECT_EQ(Clock(ClockDef{0.0005, 0.02}).ticks_per_step(), 40);
  EXPECT_EQ(Clock(ClockDef{0.002, 1.0 / 60.0 * 0.12}).ticks_per_step(), 1);
}

TEST(Clock, RefusesAStepThatIsNotAWholeMultiple) {
  try {
    Clock(ClockDef{0.001, 0.0105});
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a whole multiple"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Clock(ClockDef{0.003, 0.01}), InputError);
  EXPECT_THROW(Clock(ClockDef{0.01, 0.005}), InputError);  // step shorter than a tick
  EXPECT_THROW(Clock(ClockDef{0.0, 0.01}), InputError);
  EXPECT_THROW(Clock(ClockDef{-0.001, 0.01}), InputError);
}

TEST(Clock, TimeIsTickCountTimesTickWithoutDrift) {
  Clock c;
  for (int i = 0; i < 3'600'000; ++i) c.advance_tick();  // one simulated hour
  EXPECT_EQ(c.time_s(), 3600.0);
}
