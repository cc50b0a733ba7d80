#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "motion/cueing.hpp"
#include "motion/envelope.hpp"

using namespace cabsim::motion;

namespace {
constexpr double kDt = 0.01;
constexpr double kG = cabsim::standard_gravity_mps2;

// Checks one step of output against the envelope and remembers it for the next.
struct EnvelopeChecker {
  const PlatformGeometry& g;
  Lengths last_v{};
  long violations = 0;
  double worst_length = 0, worst_speed = 0, worst_accel = 0;

  void check(const Lengths& l, const Lengths& v) {
    for (std::size_t i = 0; i < 6; ++i) {
      if (!std::isfinite(l[i]) || !std::isfinite(v[i])) {
        ++violations;
        continue;
      }
      worst_length = std::max({worst_length, g.min_length - l[i], l[i] - g.max_length});
      worst_speed = std::max(worst_speed, std::abs(v[i]) - g.max_speed);
      worst_accel = std::max(worst_accel, std::abs(v[i] - last_v[i]) / kDt - g.max_accel);
      if (l[i] < g.min_length || l[i] > g.max_length || std::abs(v[i]) > g.max_speed * (1 + 1e-12) ||
          std::abs(v[i] - last_v[i]) / kDt > g.max_accel * (1 + 1e-9))
        ++violations;
    }
    last_v = v;
  }
};

int steps_until(MotionCueing& cue, PlatformState wanted, int limit) {
  WashoutInput rest;
  for (int k = 0; k < limit; ++k) {
    if (cue.step(k * kDt, rest).state == wanted) return k;
  }
  return -1;
}
}  // namespace

TEST(Envelope, EngagesSlowlyParksAndEstops) {
  MotionSettings s;
  MotionCueing cue(s, kDt);
  const Lengths park = cue.frame().lengths;
  for (double l : park) EXPECT_NEAR(l, s.geometry.min_length + s.safety.end_margin, 1e-12);
  EXPECT_EQ(cue.step(0, {}).state, PlatformState::parked);
  cue.envelope().engage();
  EnvelopeChecker check{s.geometry};
  WashoutInput rest;
  int k = 0;
  double fastest = 0;
  for (; k < 100000 && cue.frame().state != PlatformState::engaged; ++k) {
    const auto& f = cue.step(k * kDt, rest);
    for (double v : f.velocities) fastest = std::max(fastest, std::abs(v));
    check.check(f.lengths, f.velocities);
  }
  ASSERT_EQ(cue.frame().state, PlatformState::engaged);
  const double travel = 1.25 - park[0];
  EXPECT_NEAR(k * kDt, travel / s.safety.ramp_speed, 0.5);  // the slow ramp set the pace
  EXPECT_LE(fastest, s.safety.ramp_speed * (1 + 1e-9));
  for (double l : cue.frame().lengths) EXPECT_NEAR(l, inverse_kinematics(s.geometry, Pose{})[0], 1e-6);

  cue.envelope().park();
  EXPECT_EQ(cue.frame().state, PlatformState::engaged);  // takes effect at the next step
  const int parked_after = steps_until(cue, PlatformState::parked, 100000);
  ASSERT_GT(parked_after, 0);
  EXPECT_NEAR(parked_after * kDt, travel / s.safety.ramp_speed, 0.5);  // the slow ramp down
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(cue.frame().lengths[i], park[i], 1e-6);

  // E-stop from engaged: much faster than parking, and latched until reset.
  cue.envelope().engage();
  ASSERT_GT(steps_until(cue, PlatformState::engaged, 100000), 0);
  cue.envelope().estop();
  int settled = -1;
  for (int n = 0; n < 1000; ++n) {
    const auto& f = cue.step(n * kDt, rest);
    check.check(f.lengths, f.velocities);
    if (settled < 0 && std::abs(f.lengths[0] - park[0]) < 1e-6 && std::abs(f.velocities[0]) < 1e-9) settled = n;
  }
  EXPECT_EQ(cue.frame().state, PlatformState::estop);
  ASSERT_GT(settled, 0);
  EXPECT_LT(settled * kDt, 1.5);
  cue.envelope().engage();  // refused while latched
  cue.step(0, rest);
  EXPECT_EQ(cue.frame().state, PlatformState::estop);
  cue.envelope().reset();
  EXPECT_EQ(cue.envelope().state(), PlatformState::parked);
  EXPECT_EQ(check.violations, 0);
}

TEST(Envelope, NonFiniteInputFaultsAndResetsOnlyWhenSettled) {
  MotionSettings s;
  MotionCueing cue(s, kDt);
  cue.envelope().engage();
  ASSERT_GT(steps_until(cue, PlatformState::engaged, 100000), 0);
  WashoutInput bad;
  bad.specific_force.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(cue.step(0, bad).state, PlatformState::fault);
  cue.envelope().reset();  // still moving: refused
  EXPECT_EQ(cue.envelope().state(), PlatformState::fault);
  EXPECT_GT(steps_until(cue, PlatformState::parked, 10), -2);  // never leaves fault by itself
  EXPECT_EQ(cue.frame().state, PlatformState::fault);
  for (int n = 0; n < 500; ++n) cue.step(0, {});
  cue.envelope().reset();
  EXPECT_EQ(cue.envelope().state(), PlatformState::parked);
}

TEST(Envelope, SmoothLimitingOfAnImpossibleCommand) {
  MotionSettings s;
  SafetyEnvelope env(s.geometry, s.safety, kDt);
  env.engage();
  for (int k = 0; k < 100000 && env.state() != PlatformState::engaged; ++k) env.step(nullptr);
  ASSERT_EQ(env.state(), PlatformState::engaged);
  // Heave far beyond the stroke, suddenly: lengths creep onto the margin, never past it, with
  // continuous velocity (bounded acceleration).
  EnvelopeChecker check{s.geometry};
  const Pose up{0, 0, 2.0, 0, 0, 0};
  double highest = 0;
  for (int k = 0; k < 1000; ++k) {
    const auto& out = env.step(&up);
    check.check(out.lengths, out.velocities);
    highest = std::max(highest, out.lengths[0]);
  }
  EXPECT_EQ(check.violations, 0);
  EXPECT_LE(highest, env.upper() + 1e-12);
  EXPECT_GT(highest, env.upper() - s.safety.soft_zone);
  EXPECT_NEAR(env.output().velocities[0], 0.0, 1e-9);
}

// The property of the issue: a million steps of random and hostile input (NaN, inf, 50 g
// spikes, steps, random commands) and no output ever leaves the envelope.
TEST(Envelope, MillionStepsOfHostileInputNeverLeaveTheEnvelope) {
  MotionSettings s;
  MotionCueing cue(s, kDt);
  EnvelopeChecker check{s.geometry};
  std::mt19937_64 rng(20240607);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  WashoutInput held;
  long faults = 0, engaged_steps = 0;
  for (long k = 0; k < 1000000; ++k) {
    WashoutInput in = held;
    const double r = unit(rng);
    if (r < 0.00005) in.specific_force.x() = std::numeric_limits<double>::quiet_NaN();
    else if (r < 0.0001) in.angular_velocity.z() = -std::numeric_limits<double>::infinity();
    else if (r < 0.01) in.specific_force[static_cast<int>(unit(rng) * 3) % 3] += (unit(rng) < 0.5 ? -50 : 50) * kG;
    else if (r < 0.012) {  // a new step level, held
      held.specific_force = Vec3(normal(rng) * 8, normal(rng) * 8, kG + normal(rng) * 5);
      held.angular_velocity = Vec3(normal(rng), normal(rng), normal(rng)) * 2.0;
    } else if (r < 0.5) {  // noise on top
      in.specific_force += Vec3(normal(rng), normal(rng), normal(rng)) * 3.0;
      in.angular_velocity += Vec3(normal(rng), normal(rng), normal(rng)) * 0.5;
    }
    const double c = unit(rng);
    if (c < 0.002) cue.envelope().engage();
    else if (c < 0.0021) cue.envelope().park();
    else if (c < 0.00015 + 0.0021) cue.envelope().estop();
    else if (c < 0.004) cue.envelope().reset();
    const auto& f = cue.step(static_cast<double>(k) * kDt, in);
    check.check(f.lengths, f.velocities);
    faults += f.state == PlatformState::fault;
    engaged_steps += f.state == PlatformState::engaged;
  }
  EXPECT_EQ(check.violations, 0) << "worst excess: length " << check.worst_length << " m, speed "
                                 << check.worst_speed << " m/s, accel " << check.worst_accel << " m/s^2";
  EXPECT_GT(faults, 10000);         // the hostile input really faulted it...
  EXPECT_GT(engaged_steps, 100000); // ...and the platform really was cueing much of the time
}

TEST(Envelope, StoppableSpeedBrakesWithinTheDistance) {
  for (double d : {0.0, 1e-6, 1e-4, 0.001, 0.0123, 0.1, 0.5}) {
    const double v0 = largest_stoppable_speed(d, 10.0, kDt);
    double v = v0, travelled = 0;
    while (v > 0) {
      travelled += v * kDt;
      v -= 10.0 * kDt;
    }
    EXPECT_LE(travelled, d * (1 + 1e-12) + 1e-15) << d;
    EXPECT_GE(largest_stoppable_speed(d * 1.01 + 1e-6, 10.0, kDt), v0) << d;
  }
}

TEST(Envelope, RandomHugePoseCommandsNeverLeaveTheEnvelope) {
  MotionSettings s;
  SafetyEnvelope env(s.geometry, s.safety, kDt);
  env.engage();
  for (int k = 0; k < 100000 && env.state() != PlatformState::engaged; ++k) env.step(nullptr);
  EnvelopeChecker check{s.geometry};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> big(-10.0, 10.0);
  for (int k = 0; k < 200000; ++k) {
    const Pose p{big(rng), big(rng), big(rng), big(rng), big(rng), big(rng)};
    const auto& out = env.step(&p);
    check.check(out.lengths, out.velocities);
  }
  EXPECT_EQ(check.violations, 0);
  EXPECT_EQ(env.state(), PlatformState::engaged);
}
