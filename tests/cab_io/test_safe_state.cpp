// CONTRACT's safe state, rule by rule, on simulation time (no link, no clock).
#include <gtest/gtest.h>

#include "cab_io/cab_input_source.hpp"

using namespace cabsim;
using namespace cabsim::cab;

namespace {
DriverInput driving(double throttle, double brake) {
  DriverInput in;
  in.steer = 0.3;
  in.throttle = throttle;
  in.brake = brake;
  in.gear = 2;
  return in;
}
}  // namespace

TEST(SafeState, ActiveUntilTheFirstValidLineWithThrottleReleased) {
  SafeStateFilter f(SafeStateDef{0.1, 0.5, 0.02});
  EXPECT_TRUE(f.active());
  DriverInput out = f.apply(driving(0.0, 0.0), false, 0.0);
  EXPECT_TRUE(f.active());
  EXPECT_EQ(out.throttle, 0.0);
  out = f.apply(driving(0.6, 0.0), true, 0.01);  // link up, but pedal down: stay safe
  EXPECT_TRUE(f.active());
  EXPECT_EQ(out.throttle, 0.0);
  out = f.apply(driving(0.01, 0.0), true, 0.02);  // released (at or below 0.02)
  EXPECT_FALSE(f.active());
  EXPECT_EQ(out, driving(0.01, 0.0));
}

TEST(SafeState, LostLinkCutsThrottleAndRampsTheBrakeFromWhereTheFootWas) {
  SafeStateFilter f(SafeStateDef{0.1, 0.5, 0.02});
  f.apply(driving(0.0, 0.0), true, 0.0);
  DriverInput out = f.apply(driving(0.7, 0.2), true, 0.01);
  ASSERT_FALSE(f.active());
  EXPECT_EQ(out.throttle, 0.7);

  out = f.apply(driving(0.7, 0.2), false, 0.02);  // the stale last value, link down
  EXPECT_TRUE(f.active());
  EXPECT_EQ(out.throttle, 0.0);
  EXPECT_NEAR(out.brake, 0.2 + 0.01 / 0.5, 1e-12) << "the ramp starts where the driver's brake was, this step included";
  EXPECT_EQ(out.steer, 0.3);
  EXPECT_EQ(out.gear, 2);
  out = f.apply(driving(0.7, 0.2), false, 0.27);
  EXPECT_NEAR(out.brake, 0.22 + 0.5, 1e-12) << "0.25 s more of a 0.5 s ramp adds half the travel";
  out = f.apply(driving(0.7, 0.2), false, 1.0);
  EXPECT_EQ(out.brake, 1.0);

  // valid lines return with the throttle still down: still safe, brake held on
  out = f.apply(driving(0.4, 0.0), true, 1.01);
  EXPECT_TRUE(f.active());
  EXPECT_EQ(out.throttle, 0.0);
  EXPECT_EQ(out.brake, 1.0);
  // driver lets go: normal again, the driver's own brake
  out = f.apply(driving(0.0, 0.1), true, 1.02);
  EXPECT_FALSE(f.active());
  EXPECT_EQ(out.brake, 0.1);
}

TEST(SafeState, DriverMayBrakeHarderThanTheRampOnceTheLinkIsBack) {
  SafeStateFilter f(SafeStateDef{0.1, 2.0, 0.02});
  f.apply(driving(0.0, 0.0), false, 0.0);
  const DriverInput out = f.apply(driving(0.5, 0.9), true, 0.1);
  EXPECT_TRUE(f.active());
  EXPECT_EQ(out.brake, 0.9);
  EXPECT_EQ(out.throttle, 0.0);
}

TEST(SafeState, ZeroRampTimeBrakesAtOnce) {
  SafeStateFilter f(SafeStateDef{0.1, 0.0, 0.02});
  EXPECT_EQ(f.apply(driving(0.0, 0.0), false, 0.0).brake, 1.0);
}
