#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include <gtest/gtest.h>

#include "motion/cueing.hpp"
#include "motion/washout.hpp"
#include "sim/core/constants.hpp"

using namespace cabsim::motion;

namespace {
constexpr double kDt = 0.01;
constexpr double kG = cabsim::standard_gravity_mps2;

// Amplitude of the component of `y` at angular frequency w (least squares over whole periods).
double amplitude(const std::vector<double>& y, double w, double dt) {
  double s = 0, c = 0;
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double t = static_cast<double>(k) * dt;
    s += y[k] * std::sin(w * t);
    c += y[k] * std::cos(w * t);
  }
  return 2.0 * std::hypot(s, c) / static_cast<double>(y.size());
}

std::complex<double> hp2(double w, double wn, double z) {
  const std::complex<double> s(0, w);
  return s * s / (s * s + 2.0 * z * wn * s + wn * wn);
}
std::complex<double> hp1(double w, double wb) {
  const std::complex<double> s(0, w);
  return s / (s + wb);
}
std::complex<double> lp2(double w, double wn, double z) {
  const std::complex<double> s(0, w);
  return wn * wn / (s * s + 2.0 * z * wn * s + wn * wn);
}

// Runs a sine of amplitude `a` at `w` into one input and returns the amplitude of one output,
// measured over whole periods after the transient has died away.
double sine_gain(WashoutParams p, int input, int output, double w, double a) {
  ClassicalWashout wo(p, kDt);
  const double period = 2 * M_PI / w;
  const int settle = static_cast<int>(std::ceil(12.0 * period / kDt));
  const int periods = 8;
  const int n = static_cast<int>(std::lround(periods * period / kDt));
  std::vector<double> y;
  for (int k = 0; k < settle + n; ++k) {
    const double t = k * kDt;
    WashoutInput in;
    const double u = a * std::sin(w * t);
    if (input < 3) in.specific_force[input] += u;
    else in.angular_velocity[input - 3] = u;
    const Pose out = wo.step(in).pose;
    if (k >= settle) y.push_back(out.vector()[output]);
  }
  // Re-phase: amplitude() assumes t starts at 0; shift is irrelevant for the magnitude.
  return amplitude(y, w, kDt);
}
}  // namespace

TEST(Washout, SurgeStepReturnsToNeutralAndTiltsToAtanAOverG) {
  WashoutParams p;
  p.tilt.scale = 1.0;  // the full sustained cue through tilt
  ClassicalWashout wo(p, kDt);
  const double a = 1.5;
  WashoutInput in;
  in.specific_force = Vec3(a, 0.0, kG);
  double max_rate = 0.0, max_tilt = 0.0, max_surge = 0.0;
  WashoutOutput out;
  for (int k = 0; k < 6000; ++k) {  // 60 s
    out = wo.step(in);
    max_rate = std::max({max_rate, std::abs(out.tilt_pitch_rate), std::abs(out.tilt_roll_rate)});
    max_tilt = std::max(max_tilt, std::abs(out.tilt_pitch));
    max_surge = std::max(max_surge, std::abs(out.pose.x));
  }
  EXPECT_GT(max_surge, 0.02);                         // the onset was cued by surge...
  EXPECT_NEAR(out.pose.x, 0.0, 1e-3);                 // ...and washed out
  EXPECT_NEAR(out.pose.y, 0.0, 1e-9);
  EXPECT_NEAR(out.pose.z, 0.0, 1e-3);
  EXPECT_NEAR(out.pose.pitch, -std::atan(a / kG), 1e-4);  // nose up: gravity onto +x
  EXPECT_LE(max_tilt, std::atan(a / kG) + 1e-9);
  EXPECT_LE(max_rate, p.tilt.rate_limit * (1 + 1e-12));
  EXPECT_GT(max_rate, 0.99 * p.tilt.rate_limit);      // the limiter is what shaped it
}

TEST(Washout, FeltSpecificForceApproachesTheVehicles) {
  MotionSettings s;
  s.washout.tilt.scale = 1.0;
  MotionCueing cue(s, kDt);
  cue.envelope().engage();
  WashoutInput rest;
  int k = 0;
  for (; cue.frame().state != PlatformState::engaged && k < 100000; ++k) cue.step(k * kDt, rest);
  ASSERT_EQ(cue.frame().state, PlatformState::engaged);
  for (int n = 0; n < 300; ++n, ++k) cue.step(k * kDt, rest);  // washout faded in
  const double a = 1.5;
  WashoutInput brake;
  brake.specific_force = Vec3(-a, 0.0, kG);
  for (int n = 0; n < 6000; ++n, ++k) cue.step(k * kDt, brake);
  const Vec3 felt = cue.frame().felt_specific_force;
  // Same direction as the vehicle's gravito-inertial vector, magnitude within 2 %.
  EXPECT_NEAR(std::atan2(felt.x(), felt.z()), std::atan2(-a, kG), 1e-4);
  EXPECT_NEAR(felt.x(), -a, 0.02 * a);
  EXPECT_NEAR(cue.frame().pose.x, 0.0, 2e-3);
  EXPECT_GT(cue.frame().pose.pitch, 0.0);  // braking: nose down
}

TEST(Washout, TiltAngleIsLimited) {
  WashoutParams p;
  p.tilt.scale = 1.0;
  ClassicalWashout wo(p, kDt);
  WashoutInput in;
  in.specific_force = Vec3(0.0, 8.0, kG);  // hard cornering
  WashoutOutput out;
  for (int k = 0; k < 12000; ++k) out = wo.step(in);
  EXPECT_NEAR(out.tilt_roll, p.tilt.angle_limit, 1e-12);
}

TEST(Washout, TranslationalFrequencyResponseMatchesItsFilter) {
  WashoutParams p;
  p.tilt.scale = 0.0;  // the translational channel alone
  const double a = 0.2;
  for (int axis = 0; axis < 3; ++axis) {
    const auto& c = p.translation[static_cast<std::size_t>(axis)];
    for (double w : {1.0, 3.0, 10.0}) {
      const double expected =
          c.scale * a * std::abs(hp2(w, c.hp_omega, c.hp_zeta) * hp1(w, c.hp_break)) / (w * w);
      EXPECT_NEAR(sine_gain(p, axis, axis, w, a), expected, 0.02 * expected) << "axis " << axis << " w " << w;
    }
  }
}

TEST(Washout, RotationalFrequencyResponseMatchesItsFilter) {
  WashoutParams p;
  p.tilt.scale = 0.0;
  const double a = 0.05;
  for (int axis = 0; axis < 3; ++axis) {
    const auto& c = p.rotation[static_cast<std::size_t>(axis)];
    for (double w : {0.5, 2.0, 8.0}) {
      const double expected = c.scale * a * std::abs(hp2(w, c.hp_omega, c.hp_zeta)) / w;
      EXPECT_NEAR(sine_gain(p, 3 + axis, 3 + axis, w, a), expected, 0.02 * expected) << "axis " << axis << " w " << w;
    }
  }
}

TEST(Washout, TiltFrequencyResponseMatchesItsLowPass) {
  WashoutParams p;
  p.tilt.scale = 1.0;
  const double a = 0.05;  // small: stays linear and below the rate limit
  for (double w : {0.3, 1.0, 3.0}) {
    const double expected = a / kG * std::abs(lp2(w, p.tilt.lp_omega, p.tilt.lp_zeta));
    EXPECT_NEAR(sine_gain(p, 1, 3, w, a), expected, 0.02 * expected) << "roll from sway, w " << w;
  }
}

TEST(Washout, ReloadBlendsWithoutAJump) {
  WashoutParams p;
  ClassicalWashout wo(p, kDt);
  Pose prev{};
  double max_after_reload = 0, max_new_tuning = 0;
  for (int k = 0; k < 5000; ++k) {
    if (k == 2000) {
      WashoutParams q;
      q.translation[0].scale = 1.0;
      q.translation[0].hp_omega = 1.0;
      q.tilt.scale = 1.0;
      wo.reload(q);
    }
    WashoutInput in;
    in.specific_force.x() = 2.0 * std::sin(1.5 * k * kDt);
    const Pose out = wo.step(in).pose;
    const double step = std::max(std::abs(out.x - prev.x), std::abs(out.pitch - prev.pitch));
    if (k >= 2000 && k < 2300) max_after_reload = std::max(max_after_reload, step);
    if (k >= 4000) max_new_tuning = std::max(max_new_tuning, step);
    prev = out;
  }
  // During the blend no step moves more than the new tuning does in its steady state.
  EXPECT_GT(max_new_tuning, 0.0);
  EXPECT_LE(max_after_reload, 1.05 * max_new_tuning);
  EXPECT_DOUBLE_EQ(wo.params().translation[0].scale, 1.0);
}

TEST(Washout, FieldListCoversEveryTuningNumber) {
  // WashoutParams is tuning numbers only: the list must name each of them once.
  WashoutParams p;
  const auto* begin = reinterpret_cast<const char*>(&p);
  std::vector<std::ptrdiff_t> offsets;
  for (const WashoutField& f : washout_fields()) offsets.push_back(reinterpret_cast<const char*>(&f.of(p)) - begin);
  std::sort(offsets.begin(), offsets.end());
  EXPECT_EQ(std::adjacent_find(offsets.begin(), offsets.end()), offsets.end()) << "a field listed twice";
  EXPECT_EQ(offsets.size() * sizeof(double), sizeof(WashoutParams)) << "a field of WashoutParams is not in washout_fields()";
  for (std::size_t i = 0; i < offsets.size(); ++i) EXPECT_EQ(offsets[i], static_cast<std::ptrdiff_t>(i * sizeof(double)));
}

TEST(Washout, ReloadBlendsEveryField) {
  // Every field changed at once; halfway through the blend each is halfway, none has jumped.
  WashoutParams from;
  WashoutParams to = from;
  for (const WashoutField& f : washout_fields()) f.of(to) *= 1.5;
  ClassicalWashout wo(from, kDt);
  wo.reload(to, 100 * kDt);
  for (int k = 0; k < 50; ++k) wo.step({});
  WashoutParams now = wo.params();
  for (const WashoutField& f : washout_fields())
    EXPECT_NEAR(f.of(now), 0.5 * (f.of(from) + f.of(to)), 1e-9 * std::abs(f.of(to))) << "[" << f.table << "] " << f.key;
  for (int k = 0; k < 60; ++k) wo.step({});
  now = wo.params();
  for (const WashoutField& f : washout_fields()) EXPECT_DOUBLE_EQ(f.of(now), f.of(to)) << "[" << f.table << "] " << f.key;
}
