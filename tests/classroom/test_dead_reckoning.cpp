#include <gtest/gtest.h>

#include <cmath>

#include "classroom/dead_reckoning.hpp"

using namespace cabsim::classroom;

namespace {
EntityState moving(double x, double vx, double ax = 0.0, double yaw = 0.0, double yaw_rate = 0.0) {
  EntityState s;
  s.cab_id = "lead";
  s.position_m = {x, 5.0, 1.0};
  s.velocity_mps = {vx, 0.0, 0.0};
  s.acceleration_mps2 = {ax, 0.0, 0.0};
  s.attitude_rad = {0.0, 0.0, yaw};
  s.angular_velocity_rad_s = {0.0, 0.0, yaw_rate};
  return s;
}
}  // namespace

TEST(DeadReckoning, ExtrapolatesFromTheSampleItsAgeAndTheTimeSince) {
  DeadReckoning r;
  r.correct(moving(100.0, 10.0, 2.0, 0.5, 0.1), 0.02, 3.0);
  const Pose p = r.pose_at(3.08);  // the pose is 0.1 s old then
  EXPECT_NEAR(p.position_m.x, 100.0 + 10.0 * 0.1 + 0.5 * 2.0 * 0.01, 1e-9);
  EXPECT_NEAR(p.position_m.y, 5.0, 1e-12);
  EXPECT_NEAR(p.attitude_rad.z, 0.5 + 0.1 * 0.1, 1e-12);
  EXPECT_NEAR(r.age_at(3.08), 0.1, 1e-12);
}

TEST(DeadReckoning, HoldsAStaleCabInsteadOfDrivingItAway) {
  DeadReckoning r;
  r.correct(moving(0.0, 10.0), 0.0, 0.0);
  EXPECT_NEAR(r.pose_at(1.0).position_m.x, 10.0, 1e-9);
  EXPECT_NEAR(r.pose_at(30.0).position_m.x, 10.0, 1e-9) << "beyond the horizon the pose holds";
}

// A sample 100 ms late that corrects the estimate by 0.5 m: at 60 Hz no frame moves the cab by
// more than its own motion plus a small share of the correction (no jump), and after the blend
// the pose is the new sample's extrapolation exactly.
TEST(DeadReckoning, ACorrectionIsBlendedNotJumped) {
  DeadReckoning r;
  r.correct(moving(0.0, 10.0), 0.0, 0.0);
  const double frame_s = 1.0 / 60.0;
  const double t_fix = 0.1;
  const double before = r.pose_at(t_fix).position_m.x;  // 1.0
  r.correct(moving(1.5, 10.0), 0.0, t_fix);           // where it really is: 0.5 m further
  EXPECT_NEAR(r.pose_at(t_fix).position_m.x, before, 1e-9) << "continuous at the correction";
  double last = before;
  for (double t = t_fix + frame_s; t < t_fix + 0.3; t += frame_s) {
    const double x = r.pose_at(t).position_m.x;
    EXPECT_LT(x - last, 10.0 * frame_s + 0.5 * frame_s / 0.2 + 1e-9) << "at t = " << t;
    EXPECT_GT(x - last, 0.0);
    last = x;
  }
  EXPECT_NEAR(r.pose_at(t_fix + 0.25).position_m.x, 1.5 + 10.0 * 0.25, 1e-9);
}

TEST(DeadReckoning, YawBlendsTheShortWayRoundPi) {
  DeadReckoning r;
  r.correct(moving(0.0, 0.0, 0.0, 3.1), 0.0, 0.0);
  r.correct(moving(0.0, 0.0, 0.0, -3.1), 0.0, 0.0);
  const double mid = r.pose_at(0.1).attitude_rad.z;  // half-way between 3.1 and -3.1 through pi
  EXPECT_GT(std::abs(mid), 3.1);
  EXPECT_NEAR(wrapped_angle_rad(r.pose_at(0.2).attitude_rad.z - (-3.1)), 0.0, 1e-12);
}
