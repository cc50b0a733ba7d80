#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "motion/settings.hpp"
#include "motion/stewart.hpp"

using namespace cabsim::motion;

namespace {
// Vertical legs: each platform joint straight above its base joint, all on the unit circle.
PlatformGeometry vertical_legs() {
  PlatformGeometry g;
  for (int i = 0; i < 6; ++i) {
    const double a = i * M_PI / 3.0;
    g.base_joints[static_cast<std::size_t>(i)] = Vec3(std::cos(a), std::sin(a), 0.0);
    g.platform_joints[static_cast<std::size_t>(i)] = Vec3(std::cos(a), std::sin(a), 0.0);
  }
  g.neutral_z = 1.2;
  return g;
}
}  // namespace

TEST(Stewart, HandComputedPoses) {
  const PlatformGeometry g = vertical_legs();
  // Neutral: every leg is vertical, neutral_z long.
  for (double l : inverse_kinematics(g, Pose{})) EXPECT_NEAR(l, 1.2, 1e-15);
  // Surge 0.1 m: every leg leans by 0.1 m horizontally.
  for (double l : inverse_kinematics(g, Pose{0.1, 0, 0, 0, 0, 0})) EXPECT_NEAR(l, std::sqrt(0.01 + 1.44), 1e-15);
  // Heave −0.2 m.
  for (double l : inverse_kinematics(g, Pose{0, 0, -0.2, 0, 0, 0})) EXPECT_NEAR(l, 1.0, 1e-15);
  // Yaw 90°: joint 0 at (1,0,0) moves to (0,1,0): leg (−1, 1, 1.2).
  EXPECT_NEAR(inverse_kinematics(g, Pose{0, 0, 0, 0, 0, M_PI / 2})[0], std::sqrt(2.0 + 1.44), 1e-14);
  // Roll 0.1: a joint at (cos 60°, sin 60°, 0) goes to (cos 60°, sin 60° cos 0.1, sin 60° sin 0.1).
  const double s60 = std::sin(M_PI / 3.0);
  const double expected = std::hypot(s60 * std::cos(0.1) - s60, 1.2 + s60 * std::sin(0.1));
  EXPECT_NEAR(inverse_kinematics(g, Pose{0, 0, 0, 0.1, 0, 0})[1], expected, 1e-14);
  // Pitch 0.1 (positive = nose down in ISO 8855): the joint ahead at (1,0,0) goes down by sin 0.1.
  EXPECT_NEAR(inverse_kinematics(g, Pose{0, 0, 0, 0, 0.1, 0})[0], std::hypot(std::cos(0.1) - 1.0, 1.2 - std::sin(0.1)), 1e-14);
}

TEST(Stewart, DefaultGeometryIsMidStrokeAtNeutral) {
  const PlatformGeometry g = default_geometry();
  EXPECT_DOUBLE_EQ(g.max_length - g.min_length, 0.5);  // 500 mm stroke
  const Lengths l = inverse_kinematics(g, Pose{});
  for (double v : l) EXPECT_NEAR(v, 1.25, 1e-3);
  for (double v : l) EXPECT_NEAR(v, l[0], 1e-12);  // threefold symmetry
  EXPECT_TRUE(within_limits(g, l));
  EXPECT_FALSE(within_limits(g, inverse_kinematics(g, Pose{0, 0, 0.4, 0, 0, 0})));
  EXPECT_TRUE(jacobian_well_conditioned(g, Pose{}));
}

TEST(Stewart, JacobianMatchesFiniteDifferences) {
  const PlatformGeometry g = default_geometry();
  const Pose p{0.05, -0.03, 0.02, 0.05, -0.04, 0.1};
  const auto j = length_jacobian(g, p);
  for (int k = 0; k < 6; ++k) {
    auto plus = p.vector(), minus = p.vector();
    plus[k] += 1e-6;
    minus[k] -= 1e-6;
    const Lengths a = inverse_kinematics(g, Pose::from(plus)), b = inverse_kinematics(g, Pose::from(minus));
    for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(j(static_cast<int>(i), k), (a[i] - b[i]) / 2e-6, 1e-7);
  }
}

TEST(Stewart, ForwardKinematicsRoundTripsTo1e9) {
  const PlatformGeometry g = default_geometry();
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> pos(-0.15, 0.15), ang(-0.2, 0.2);
  for (int n = 0; n < 500; ++n) {
    const Pose p{pos(rng), pos(rng), pos(rng), ang(rng), ang(rng), ang(rng)};
    const Lengths l = inverse_kinematics(g, p);
    const ForwardResult fk = forward_kinematics(g, l);
    ASSERT_TRUE(fk.converged);
    EXPECT_LE(fk.residual, 1e-9);
    EXPECT_NEAR(fk.pose.x, p.x, 1e-9);
    EXPECT_NEAR(fk.pose.y, p.y, 1e-9);
    EXPECT_NEAR(fk.pose.z, p.z, 1e-9);
    EXPECT_NEAR(fk.pose.roll, p.roll, 1e-9);
    EXPECT_NEAR(fk.pose.pitch, p.pitch, 1e-9);
    EXPECT_NEAR(fk.pose.yaw, p.yaw, 1e-9);
    EXPECT_LT(fk.iterations, 10);
  }
}

TEST(Stewart, ForwardKinematicsRefusesImpossibleLengths) {
  const PlatformGeometry g = default_geometry();
  EXPECT_FALSE(forward_kinematics(g, Lengths{1.2, 1.2, 1.2, 1.2, 1.2, NAN}).converged);
  EXPECT_FALSE(forward_kinematics(g, Lengths{0.1, 5.0, 0.1, 5.0, 0.1, 5.0}).converged);
}
