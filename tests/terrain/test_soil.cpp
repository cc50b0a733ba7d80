// Bekker-Wong / Mohr-Coulomb / Janosi soil on the parameters of the Chrono SCM sample files.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/terrain/soil.hpp"

using namespace cabsim;
using namespace cabsim::terrain;

namespace {
// The soils of Chrono's SCM sample files (projectchrono/chrono data/vehicle/cosim/terrain/): scm_soft.json (Bekker Kphi 2e6,
// Kc 0, n 1.1, Mohr cohesion 0, friction 30 deg, Janosi 0.01 m, elastic stiffness 4e7) and
// scm_hard.json (Kphi 2e7, friction 20 deg, elastic stiffness 2e8, the rest the same).
SoilParams scm_soil(double k_phi, double friction_deg, double elastic_pa_per_m) {
  SoilParams s;
  s.k_c = 0.0;
  s.k_phi = k_phi;
  s.n = 1.1;
  s.cohesion_pa = 0.0;
  s.friction_rad = friction_deg * M_PI / 180.0;
  s.janosi_k_m = 0.01;
  s.elastic_pa_per_m = elastic_pa_per_m;
  return s;
}
const SoilParams soft_soil = scm_soil(2e6, 30.0, 4e7);
SoilParams hard_soil() { return scm_soil(2e7, 20.0, 2e8); }

// Vertical reaction of Bekker pressure integrated over the contact arc of a rigid wheel sunk z:
// W = b R integral_0^theta0 k (R (cos t - cos theta0))^n cos t dt. Independent of the closed form.
double integrated_load(const SoilParams& s, double radius, double width, double z) {
  const double k = s.k_c / width + s.k_phi, t0 = std::acos(1.0 - z / radius);
  const int steps = 20000;
  double sum = 0.0;
  for (int i = 0; i < steps; ++i) {
    const double t = (i + 0.5) / steps * t0;
    sum += width * k * std::pow(radius * (std::cos(t) - std::cos(t0)), s.n) * radius * std::cos(t) * t0 / steps;
  }
  return sum;
}
}  // namespace

TEST(Soil, StaticSinkageIsBekkersAndCarriesTheLoad) {
  const SoilParams soft = soft_soil;
  WheelOnSoil w;
  w.radius_m = 0.45;
  w.width_m = 0.3;
  w.load_n = 5000.0;
  const SoilContact c = wheel_on_soil(soft, {}, w);
  // Bekker's closed form, evaluated by hand for these numbers: 0.0689907 m.
  EXPECT_NEAR(c.sinkage_m, 0.0689907, 1e-6);
  EXPECT_NEAR(c.sinkage_m, bekker_static_sinkage(soft, 0.45, 0.3, 5000.0), 1e-12);
  // Pressure integrated over the arc at that sinkage gives back the load (Bekker's approximation
  // of the arc is good to a fraction of a percent at this depth).
  EXPECT_NEAR(integrated_load(soft, 0.45, 0.3, c.sinkage_m), 5000.0, 50.0);
  // Bekker's compaction resistance b k z^(n+1) / (n+1).
  EXPECT_NEAR(c.compaction_resistance_n, 0.3 * 2e6 * std::pow(c.sinkage_m, 2.1) / 2.1, 1e-6);
  // Harder soil, lighter load or wider wheel: less sinkage.
  const SoilParams hard = hard_soil();
  EXPECT_LT(wheel_on_soil(hard, {}, w).sinkage_m, c.sinkage_m / 3);
  WheelOnSoil light = w;
  light.load_n = 2500.0;
  EXPECT_LT(wheel_on_soil(soft, {}, light).sinkage_m, c.sinkage_m);
  WheelOnSoil wide = w;
  wide.width_m = 0.6;
  EXPECT_LT(wheel_on_soil(soft, {}, wide).sinkage_m, c.sinkage_m);
}

TEST(Soil, SecondPassSinksLess) {
  const SoilParams soft = soft_soil;
  WheelOnSoil w;
  w.load_n = 8000.0;
  const SoilContact first = wheel_on_soil(soft, {}, w);
  const SoilContact second = wheel_on_soil(soft, first.after, w);
  const SoilContact third = wheel_on_soil(soft, second.after, w);
  EXPECT_GT(first.sinkage_m, 0.05);
  EXPECT_LT(second.sinkage_m, first.sinkage_m / 5);
  EXPECT_LE(third.sinkage_m, second.sinkage_m);
  EXPECT_LT(second.compaction_resistance_n, first.compaction_resistance_n / 5);
  EXPECT_GT(first.after.compacted_depth_m, 0.9 * first.sinkage_m) << "most of the sinkage stays as a rut";
  // A heavier vehicle in the same rut sinks deeper again.
  WheelOnSoil heavy = w;
  heavy.load_n = 16000.0;
  EXPECT_GT(wheel_on_soil(soft, second.after, heavy).sinkage_m, second.sinkage_m * 5);
}

TEST(Soil, TractionFollowsJanosiUpToTheMohrCoulombLimit) {
  const SoilParams soft = soft_soil;
  WheelOnSoil w;
  w.load_n = 8000.0;
  w.slip = 0.0;
  EXPECT_DOUBLE_EQ(wheel_on_soil(soft, {}, w).traction_n, 0.0);
  double last = 0.0;
  for (double s : {0.02, 0.05, 0.1, 0.3, 1.0}) {
    w.slip = s;
    const SoilContact c = wheel_on_soil(soft, {}, w);
    EXPECT_GT(c.traction_n, last);
    EXPECT_LT(c.traction_n, c.traction_limit_n);
    last = c.traction_n;
  }
  // Cohesionless soil: the limit is W tan(phi).
  EXPECT_NEAR(wheel_on_soil(soft, {}, w).traction_limit_n, 8000.0 * std::tan(30.0 * M_PI / 180.0), 1e-9);
  w.slip = -0.3;
  EXPECT_LT(wheel_on_soil(soft, {}, w).traction_n, 0.0) << "braking slip gives braking force";
  w.radius_m = 0.0;
  EXPECT_THROW(wheel_on_soil(soft, {}, w), std::invalid_argument);
}
