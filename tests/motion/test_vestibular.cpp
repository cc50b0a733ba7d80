// The vestibular model against its transfer functions' analytic responses, and the perceived
// comparison of `cabsim washout --perceived` on cases whose answer is known.
#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "motion/offline.hpp"
#include "motion/perceived.hpp"
#include "motion/vestibular.hpp"
#include "sim/core/constants.hpp"

using namespace cabsim::motion;

namespace {
constexpr double kDt = 0.01;

// Unit-step response of the canal τa·τl·s² / ((τa·s+1)(τl·s+1)(τs·s+1)) by partial fractions:
// Y(s) = (1/τs)·s / ((s+pa)(s+pl)(s+ps)), p = 1/τ, so y(t) = Σ_i (1/τs)·(−p_i)/Π_{j≠i}(p_j − p_i)·e^(−p_i·t).
double canal_step(const CanalDef& c, double t) {
  const double p[3] = {1.0 / c.adaptation_s, 1.0 / c.long_s, 1.0 / c.short_s};
  double y = 0.0;
  for (int i = 0; i < 3; ++i) {
    double den = 1.0;
    for (int j = 0; j < 3; ++j)
      if (j != i) den *= p[j] - p[i];
    y += (1.0 / c.short_s) * (-p[i]) / den * std::exp(-p[i] * t);
  }
  return y;
}

// Unit-step response of the otolith K(τa·s+1)/((τs·s+1)(τl·s+1)):
// Y(s) = G(s)/s = K/s + Σ_{i∈{s,l}} r_i/(s+p_i), r_i = (K·τa/(τs·τl))·(1/τa − p_i) / ((−p_i)(p_j − p_i)).
double otolith_step(const OtolithDef& o, double t) {
  const double ps = 1.0 / o.short_s, pl = 1.0 / o.long_s, k = o.gain * o.lead_s / (o.short_s * o.long_s);
  const double rs = k * (1.0 / o.lead_s - ps) / ((-ps) * (pl - ps));
  const double rl = k * (1.0 / o.lead_s - pl) / ((-pl) * (ps - pl));
  return o.gain + rs * std::exp(-ps * t) + rl * std::exp(-pl * t);
}

std::complex<double> canal_response(const CanalDef& c, double w) {
  const std::complex<double> s(0, w);
  return c.adaptation_s * c.long_s * s * s / ((c.adaptation_s * s + 1.0) * (c.long_s * s + 1.0) * (c.short_s * s + 1.0));
}
}  // namespace

TEST(Vestibular, CanalStepResponseIsTheAnalyticOneAtEverySample) {
  const CanalDef c;
  SisoFilter f(discretise_zoh(canal_transfer(c), kDt));
  double worst = 0.0, peak = 0.0;
  for (int k = 0; k <= 60000; ++k) {  // 600 s: through the 80 s adaptation
    const double y = f.step(1.0);
    worst = std::max(worst, std::abs(y - canal_step(c, k * kDt)));
    peak = std::max(peak, y);
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(peak, 0.9);  // a rate step is felt almost in full at first ...
  EXPECT_NEAR(f.output(), 0.0, 1e-3);  // ... and not at all once the canals have adapted (DC gain 0)
}

TEST(Vestibular, OtolithStepResponseAndDcGain) {
  const OtolithDef o;
  SisoFilter f(discretise_zoh(otolith_transfer(o), kDt));
  double worst = 0.0;
  for (int k = 0; k <= 10000; ++k) worst = std::max(worst, std::abs(f.step(1.0) - otolith_step(o, k * kDt)));
  EXPECT_LT(worst, 1e-9);
  EXPECT_NEAR(f.output(), o.gain, 1e-6);  // DC gain K after 100 s (20 τl)
  f.settle(2.5);
  EXPECT_NEAR(f.output(), 2.5 * o.gain, 1e-12);
}

TEST(Vestibular, CanalFrequencyResponseMatchesTheTransferFunction) {
  const CanalDef c;
  for (double w : {0.05, 0.5, 3.0}) {
    SisoFilter f(discretise_zoh(canal_transfer(c), kDt));
    std::vector<double> y;
    const int periods = 20, n = static_cast<int>(std::round(periods * 2 * std::numbers::pi / w / kDt));
    // Long enough for the 80 s adaptation to settle before the measured window.
    const int settle = static_cast<int>(400.0 / kDt);
    double s = 0, co = 0;
    for (int k = 0; k < settle + n; ++k) {
      const double t = k * kDt;
      const double out = f.step(std::sin(w * t));
      if (k >= settle) {
        s += out * std::sin(w * t);
        co += out * std::cos(w * t);
      }
    }
    const double amplitude = 2.0 * std::hypot(s, co) / n;
    EXPECT_NEAR(amplitude, std::abs(canal_response(c, w)), 0.01 * std::abs(canal_response(c, w)) + 1e-3) << "w=" << w;
  }
}

TEST(Vestibular, ATransferFunctionThatIsNotStrictlyProperIsRefused) {
  EXPECT_THROW(discretise_zoh({{1.0, 0.0}, {1.0, 1.0}}, kDt), cabsim::InputError);
}

TEST(Vestibular, LeverArmAddsCentripetalAndTangentialTerms) {
  HeadDef head;
  head.position = Vec3(0, 0, 1.0);
  LeverArm lever(head, kDt);
  const Vec3 f0(0, 0, cabsim::standard_gravity_mps2);
  EXPECT_NEAR((lever.step(f0, Vec3::Zero()) - f0).norm(), 0.0, 1e-12);
  // Rolling at 1 rad/s after rest: α = 100 rad/s² about x for one step → α × r = (0, −100, 0);
  // ω × (ω × r) = −ω²·r_⊥ = (0, 0, −1).
  const Vec3 f = lever.step(f0, Vec3(1, 0, 0));
  EXPECT_NEAR(f.y(), -100.0, 1e-9);
  EXPECT_NEAR(f.z(), cabsim::standard_gravity_mps2 - 1.0, 1e-9);
}

TEST(Perceived, FalseCuesAreEventsOfTheMinimumDuration) {
  // 30 samples opposite and above threshold, a gap, 5 samples (too short), then 12 samples.
  std::vector<double> v(100, 1.0), p(100, 1.0);
  for (int k = 10; k < 40; ++k) p[k] = -0.5;
  for (int k = 50; k < 55; ++k) p[k] = -0.5;
  for (int k = 70; k < 82; ++k) p[k] = -0.5;
  EXPECT_EQ(count_false_cues(v, p, 0.0, 0.17, 0.1, kDt), 2);
  for (int k = 70; k < 82; ++k) p[k] = -0.1;  // below the threshold
  EXPECT_EQ(count_false_cues(v, p, 0.0, 0.17, 0.1, kDt), 1);
  // The rest is subtracted first: both above 1 g's perceived value is no false cue.
  EXPECT_EQ(count_false_cues(std::vector<double>(50, 5.0), std::vector<double>(50, 4.0), 3.9, 0.05, 0.1, kDt), 0);
}

TEST(Perceived, BrakingOnTheClassicalWashoutIsCorrelatedInSurgeAndUsesTheWorkspace) {
  const MotionSettings s;
  const OfflineRun run = run_offline(s, synthetic_profile("braking", 10.0, kDt), kDt);
  const PerceivedComparison c = compare_perceived(run, s, kDt);
  ASSERT_EQ(c.vehicle.size(), run.frames.size());
  const AxisScore& fx = c.axes[0];
  // The platform brakes the same way (translation, then tilt), but the tilt's rate limit delays the
  // sustained cue, so the correlation is positive but far from one.
  EXPECT_GT(fx.correlation, 0.0);
  EXPECT_LT(fx.correlation, 0.9);
  EXPECT_GT(fx.rmse, 0.0);
  // The RMSE is that of the perceived difference, recomputed here.
  double sum = 0;
  for (std::size_t k = 0; k < c.vehicle.size(); ++k)
    sum += std::pow(c.vehicle[k].specific_force.x() - c.platform[k].specific_force.x(), 2);
  EXPECT_NEAR(fx.rmse, std::sqrt(sum / static_cast<double>(c.vehicle.size())), 1e-12);
  EXPECT_GT(c.workspace_used, 0.0);
  EXPECT_LT(c.workspace_used, 1.0);
  // No yaw in the drive, none on the platform: both perceived constant, no correlation.
  EXPECT_TRUE(std::isnan(c.axes[5].correlation));
  EXPECT_EQ(c.axes[5].false_cues, 0);
}

TEST(Perceived, APlatformThatReproducesTheVehicleIsPerceivedTheSame) {
  // The platform's motion at the head made equal to the vehicle's: identical inputs through
  // identical models, so no error, full correlation and no false cue.
  OfflineRun run;
  const auto samples = synthetic_profile("step", 5.0, kDt);
  for (const auto& smp : samples) {
    run.input.push_back(smp);
    MotionFrame f;
    f.time_s = smp.t;
    f.felt_specific_force = smp.in.specific_force;
    f.felt_angular_velocity = smp.in.angular_velocity;
    run.frames.push_back(f);
  }
  HeadDef at_origin;
  at_origin.position = Vec3::Zero();
  const PerceivedComparison c = compare_perceived(run, MotionSettings{}, kDt, {}, at_origin);
  EXPECT_NEAR(c.axes[0].rmse, 0.0, 1e-12);
  EXPECT_NEAR(c.axes[0].correlation, 1.0, 1e-12);
  EXPECT_EQ(c.axes[0].false_cues, 0);
}
