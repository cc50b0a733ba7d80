// Magic Formula tyre on the five real .tir files of tests/data/tyres.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <ostream>
#include <numbers>
#include <sstream>
#include <string>

#include "sim/core/error.hpp"
#include "sim/vehicle/magic_formula.hpp"
#include "tests/support/test_support.hpp"
#include "tests/vehicle/tyre_inputs.hpp"

using cabsim::test::at;
using cabsim::test::error_of;

using cabsim::InputError;
using cabsim::vehicle::MagicFormulaTyre;
using cabsim::vehicle::MfEquations;
using cabsim::vehicle::TirFile;
using cabsim::vehicle::TyreInput;

namespace {

const std::string kTyres = std::string(CABSIM_SAMPLE_DATA) + "/tyres/";
constexpr double kDeg = std::numbers::pi / 180.0;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Peak {
  double force = 0.0;  // magnitude
  double slip = 0.0;   // where
};

// Largest |Fx| over kappa in [0, sign*1] (pure slip).
Peak fx_peak(const MagicFormulaTyre& t, double fz, double sign, double mu = 1.0) {
  Peak p;
  for (int i = 1; i <= 1000; ++i) {
    const double k = sign * i * 0.001;
    const double f = std::fabs(t.forces(at(fz, k, 0.0, 16.0, mu)).fx_n);
    if (f > p.force) p = {f, k};
  }
  return p;
}

// Largest |Fy| over alpha in [0, sign*40 deg] (pure slip).
Peak fy_peak(const MagicFormulaTyre& t, double fz, double sign, double mu = 1.0) {
  Peak p;
  for (int i = 1; i <= 800; ++i) {
    const double a = sign * i * 0.05 * kDeg;
    const double f = std::fabs(t.forces(at(fz, 0.0, a, 16.0, mu)).fy_n);
    if (f > p.force) p = {f, a};
  }
  return p;
}

// What each real file gives. The brief asks for peaks at 3-12 deg and mu 0.8-1.3; where a file's
// own coefficients say otherwise the window says what the file gives, and why:
//  - MF 5.2 (a 235/85 R16 light-truck set): PKY2 = 7.576 keeps Kya low against D, the Fy peak
//    lies at 14-16 deg at FNOMIN.
//  - HMMWV PAC2002 (37x12.5 R16.5, scaled from a truck file): By*Cy = 7.7 at every load, the Fy
//    peak lies at 19-23 deg; PDY1 = 0.73957 gives mu_y 0.79 at its 6 kN static load.
//  - MF-Tyre 5 truck tyre: PDY1 = -0.70977, so mu_y is 0.71 at FNOMIN.
struct Fixture {
  const char* file;
  double load;  // a representative static load, N
  double alpha_min_deg, alpha_max_deg;
  double muy_min;
};
const Fixture kFixtures[] = {
    {"MagicFormula52_Parameters.tir", 9416.6, 3.0, 18.0, 0.8},
    {"MagicFormula61_Parameters.tir", 6752.0, 3.0, 12.0, 0.8},
    {"MagicFormula62_Parameters.tir", 6752.0, 3.0, 12.0, 0.8},
    {"HMMWV_Pac02Tire.tir", 6000.0, 3.0, 25.0, 0.75},
    {"335_65R22_5_G275MSA_40psi.tir", 16929.0, 3.0, 12.0, 0.65},
};

void PrintTo(const Fixture& f, std::ostream* os) { *os << f.file << " at " << f.load << " N"; }

class RealTyre : public ::testing::TestWithParam<Fixture> {
protected:
  MagicFormulaTyre tyre() const { return MagicFormulaTyre::from_file(kTyres + GetParam().file); }
};

// The real file with the value of `key` replaced (the first line that starts with it).
std::string with_value(const std::string& file, const std::string& key, const std::string& value) {
  std::string text = slurp(kTyres + file);
  std::size_t pos = 0;
  while ((pos = text.find(key, pos)) != std::string::npos) {
    if ((pos == 0 || text[pos - 1] == '\n') && (text[pos + key.size()] == ' ' || text[pos + key.size()] == '=')) break;
    pos += key.size();
  }
  EXPECT_NE(pos, std::string::npos) << key;
  const std::size_t eq = text.find('=', pos);
  const std::size_t end = text.find_first_of("$\r\n", eq);
  return text.substr(0, eq + 1) + " " + value + " " + text.substr(end);
}

}  // namespace

TEST(MagicFormula, RecognisesTheVersionOfEachFile) {
  const auto t52 = MagicFormulaTyre::from_file(kTyres + "MagicFormula52_Parameters.tir");
  EXPECT_EQ(t52.equations(), MfEquations::mf52);
  EXPECT_EQ(t52.fittyp(), 6);
  const auto t61 = MagicFormulaTyre::from_file(kTyres + "MagicFormula61_Parameters.tir");
  EXPECT_EQ(t61.equations(), MfEquations::mf61);
  const auto t62 = MagicFormulaTyre::from_file(kTyres + "MagicFormula62_Parameters.tir");
  EXPECT_EQ(t62.equations(), MfEquations::mf62);
  const auto pac = MagicFormulaTyre::from_file(kTyres + "HMMWV_Pac02Tire.tir");
  EXPECT_EQ(pac.equations(), MfEquations::mf52);
  EXPECT_EQ(pac.fittyp(), 0);  // PROPERTY_FILE_FORMAT 'PAC2002', no FITTYP
  EXPECT_FALSE(pac.friction_ellipse());
  const auto truck = MagicFormulaTyre::from_file(kTyres + "335_65R22_5_G275MSA_40psi.tir");
  EXPECT_EQ(truck.fittyp(), 5);
  EXPECT_TRUE(truck.friction_ellipse());  // FE_METHOD = 'YES'

  EXPECT_DOUBLE_EQ(pac.unloaded_radius_m(), 0.4699);
  EXPECT_DOUBLE_EQ(pac.vertical_stiffness_n_per_m(), 1e6 * 0.4419);  // VERTICAL_STIFFNESS * LCZ
  EXPECT_NEAR(pac.nominal_load_n(), 35000 * 0.580904846, 1e-6);      // FNOMIN * LFZO
  EXPECT_DOUBLE_EQ(pac.width_m(), 0.3175);  // [DIMENSION] WIDTH, RIM_RADIUS: what the wheel is drawn with
  EXPECT_DOUBLE_EQ(pac.rim_radius_m(), 0.20955);
  EXPECT_DOUBLE_EQ(truck.width_m(), 0.3350);
  EXPECT_DOUBLE_EQ(truck.rim_radius_m(), 0.2858);
}

// Values computed by hand from the files' own coefficients at Fz = Fz0' (dfz = 0), with the
// equations of Pacejka 2012 (4.E9-4.E30, 4.E50-4.E57) and the PAC2002 Kya (sin(2 atan)) written
// out in a separate Python script. MFeval (matheusft/MFeval_julia) ships these fixtures but no
// published output values (its reference CSVs are generated locally), so none could be cited.
TEST(MagicFormula, MatchesHandComputedValuesMf61) {
  const auto t = MagicFormulaTyre::from_file(kTyres + "MagicFormula61_Parameters.tir");
  const double fz = 6752.0;  // FNOMIN, LFZO = 1
  // Pure Fx at kappa 0.05: SHx = PHX1, Ex = PEX1 (1 - PEX4), SVx = Fz PVX1.
  EXPECT_NEAR(t.evaluate(at(fz, 0.05, 0.0)).fx0, 7471.078083, 1e-3);
  // Pure Fy at alpha 0.05 rad: Kya = PKY1 Fz0 sin(PKY4 atan(1/PKY2)), Ey = PEY1 (1 - PEY3).
  const auto d = t.evaluate(at(fz, 0.0, 0.05));
  EXPECT_NEAR(d.fy0, -5356.369952, 1e-3);
  EXPECT_NEAR(d.kya, -137436.332672, 1e-3);
  // Combined Fx at kappa 0.05, alpha 0.05: Gxa from RBX1, RBX2, RCX1, REX1, RHX1.
  EXPECT_NEAR(t.forces(at(fz, 0.05, 0.05)).fx_n, 5811.148057, 1e-3);
  // Relaxation lengths from slip stiffness over carcass stiffness ([STRUCTURAL]).
  EXPECT_NEAR(t.longitudinal_relaxation_m(fz), 0.567992, 1e-5);
  EXPECT_NEAR(t.lateral_relaxation_m(fz), 0.723838, 1e-5);
}

TEST(MagicFormula, MatchesHandComputedValuesPac2002) {
  const auto t = MagicFormulaTyre::from_file(kTyres + "HMMWV_Pac02Tire.tir");
  const double fz0p = 35000 * 0.580904846;
  EXPECT_NEAR(t.evaluate(at(fz0p, -0.1, 0.0)).fx0, -15398.669117, 1e-3);
  const auto d = t.evaluate(at(fz0p, 0.0, 0.1));
  EXPECT_NEAR(d.fy0, -9797.894186, 1e-3);
  EXPECT_NEAR(d.kya, -115123.988146, 1e-3);
  // PTX1..3 and PTY1..2 at 6 kN.
  EXPECT_NEAR(t.longitudinal_relaxation_m(6000.0), 0.1439986, 1e-6);
  EXPECT_NEAR(t.lateral_relaxation_m(6000.0), 0.0762694, 1e-6);
}

TEST_P(RealTyre, CurvesAreOddAndSigned) {
  const auto t = tyre();
  const double fz = GetParam().load;
  // Odd-ish: the even part (ply steer, conicity, rolling resistance shifts of the real files) is
  // small against the peak.
  const double fx_max = fx_peak(t, fz, 1.0).force, fy_max = fy_peak(t, fz, 1.0).force;
  for (double k : {0.02, 0.05, 0.1, 0.2, 0.5}) {
    const double pos = t.forces(at(fz, k, 0.0)).fx_n, neg = t.forces(at(fz, -k, 0.0)).fx_n;
    EXPECT_GT(pos, 0.0) << k;
    EXPECT_LT(neg, 0.0) << k;
    EXPECT_LT(std::fabs(pos + neg), 0.15 * fx_max) << "kappa " << k;
  }
  for (double a : {1.0, 3.0, 6.0, 10.0, 20.0}) {
    const double pos = t.forces(at(fz, 0.0, a * kDeg)).fy_n, neg = t.forces(at(fz, 0.0, -a * kDeg)).fy_n;
    EXPECT_LT(pos, 0.0) << a;  // ISO: positive slip angle, force to the right
    EXPECT_GT(neg, 0.0) << a;
    EXPECT_LT(std::fabs(pos + neg), 0.15 * fy_max) << "alpha " << a;
  }
}

TEST_P(RealTyre, PeaksAtRealisticSlipsWithRealisticMu) {
  const auto t = tyre();
  const Fixture& f = GetParam();
  for (double sign : {1.0, -1.0}) {
    const Peak px = fx_peak(t, f.load, sign);
    EXPECT_GE(std::fabs(px.slip), 0.05) << sign;
    EXPECT_LE(std::fabs(px.slip), 0.20) << sign;
    EXPECT_GE(px.force / f.load, 0.8);
    EXPECT_LE(px.force / f.load, 1.3);
    const Peak py = fy_peak(t, f.load, sign);
    EXPECT_GE(std::fabs(py.slip) / kDeg, f.alpha_min_deg) << sign;
    EXPECT_LE(std::fabs(py.slip) / kDeg, f.alpha_max_deg) << sign;
    EXPECT_GE(py.force / f.load, f.muy_min);
    EXPECT_LE(py.force / f.load, 1.3);
  }
  // peak_mu_* is D/Fz; the curve's peak adds the vertical shift only.
  EXPECT_NEAR(t.peak_mu_x(f.load), fx_peak(t, f.load, 1.0).force / f.load, 0.1);
  EXPECT_NEAR(t.peak_mu_y(f.load), fy_peak(t, f.load, 1.0).force / f.load, 0.1);
}

TEST_P(RealTyre, FrictionFallsWithLoad) {
  const auto t = tyre();
  const double fz = GetParam().load;
  EXPECT_GT(t.peak_mu_x(0.5 * fz), t.peak_mu_x(fz));
  EXPECT_GT(t.peak_mu_x(fz), t.peak_mu_x(1.3 * fz));
  EXPECT_GT(t.peak_mu_y(0.5 * fz), t.peak_mu_y(fz));
  EXPECT_GT(t.peak_mu_y(fz), t.peak_mu_y(1.3 * fz));
  // And so do the measured peaks, while the forces themselves grow with load.
  const Peak lo = fy_peak(t, 0.5 * fz, 1.0), hi = fy_peak(t, 1.3 * fz, 1.0);
  EXPECT_GT(lo.force / (0.5 * fz), hi.force / (1.3 * fz));
  EXPECT_GT(hi.force, lo.force);
}

TEST_P(RealTyre, CombinedSlipReducesEachForce) {
  const auto t = tyre();
  const double fz = GetParam().load;
  const double alpha = 4.0 * kDeg;
  double last = std::fabs(t.forces(at(fz, 0.0, alpha)).fy_n);
  for (double k : {0.05, 0.1, 0.2, 0.5}) {
    const double fy = std::fabs(t.forces(at(fz, k, alpha)).fy_n);
    EXPECT_LT(fy, last) << "kappa " << k;
    last = fy;
  }
  last = std::fabs(t.forces(at(fz, -0.1, 0.0)).fx_n);
  for (double a : {2.0, 5.0, 10.0, 20.0}) {
    const double fx = std::fabs(t.forces(at(fz, -0.1, a * kDeg)).fx_n);
    EXPECT_LT(fx, last) << "alpha " << a;
    last = fx;
  }
  // Friction-ellipse-like: the combined force stays near the ellipse of the two peaks.
  const double dx = t.peak_mu_x(fz) * fz, dy = t.peak_mu_y(fz) * fz;
  for (double k = -0.5; k <= 0.5; k += 0.05)
    for (double a = -15.0; a <= 15.0; a += 2.5) {
      const auto o = t.forces(at(fz, k, a * kDeg));
      EXPECT_LT(std::hypot(o.fx_n / dx, o.fy_n / dy), 1.15) << k << " " << a;
    }
}

TEST_P(RealTyre, AligningTorqueTurnsOverPastItsPeak) {
  const auto t = tyre();
  const double fz = GetParam().load;
  double peak = 0.0, peak_alpha = 0.0, zero_alpha = 0.0;
  for (int i = 1; i <= 900; ++i) {
    const double a = i * 0.05 * kDeg;
    const double mz = t.forces(at(fz, 0.0, a)).mz_nm;
    if (mz > peak) {
      peak = mz;
      peak_alpha = a;
    }
  }
  for (int i = 1; i <= 900 && zero_alpha == 0.0; ++i) {
    const double a = i * 0.05 * kDeg;
    if (a > peak_alpha && t.forces(at(fz, 0.0, a)).mz_nm < 0.0) zero_alpha = a;
  }
  EXPECT_GT(t.forces(at(fz, 0.0, 1.0 * kDeg)).mz_nm, 0.0);  // restoring below the peak
  EXPECT_GT(peak, 0.0);
  ASSERT_GT(zero_alpha, 0.0) << "Mz never changes sign";
  EXPECT_GT(zero_alpha, peak_alpha);
  EXPECT_LT(t.forces(at(fz, 0.0, 40.0 * kDeg)).mz_nm, 0.0);
  // Odd in alpha, as Fy.
  EXPECT_LT(t.forces(at(fz, 0.0, -1.0 * kDeg)).mz_nm, 0.0);
}

TEST_P(RealTyre, MuScaleCutsThePeaks) {
  const auto t = tyre();
  const double fz = GetParam().load;
  const double rx = fx_peak(t, fz, -1.0, 0.3).force / fx_peak(t, fz, -1.0).force;
  const double ry = fy_peak(t, fz, 1.0, 0.3).force / fy_peak(t, fz, 1.0).force;
  EXPECT_NEAR(rx, 0.3, 0.04);
  EXPECT_NEAR(ry, 0.3, 0.04);
  // Nothing left on a surface without friction.
  EXPECT_NEAR(t.forces(at(fz, 0.2, 0.1, 16.0, 0.0)).fx_n, 0.0, 1e-6 * fz);
  EXPECT_NEAR(t.forces(at(fz, 0.2, 0.1, 16.0, 0.0)).fy_n, 0.0, 1e-6 * fz);
}

TEST_P(RealTyre, StandstillAndZeroLoadAreFiniteAndQuiet) {
  const auto t = tyre();
  const double fz = GetParam().load;
  for (double gamma : {0.0, 0.05}) {
    const auto o = t.forces(at(fz, 0.0, 0.0, 0.0, 1.0, gamma));
    EXPECT_EQ(o.fx_n, 0.0);
    EXPECT_EQ(o.fy_n, 0.0);
    EXPECT_EQ(o.mz_nm, 0.0);
  }
  // Relaxed slip at standstill still holds the vehicle.
  const auto held = t.forces(at(fz, -0.02, 0.0, 0.0));
  EXPECT_TRUE(std::isfinite(held.fx_n));
  EXPECT_LT(held.fx_n, -0.1 * fz);
  // The low-speed fade is continuous at VXLOW.
  const double vxlow = t.coefficients().VXLOW;
  const auto below = t.forces(at(fz, 0.0, 0.0, vxlow * 0.999)), above = t.forces(at(fz, 0.0, 0.0, vxlow));
  EXPECT_NEAR(below.fy_n, above.fy_n, 0.01 * fz);
  // No load, negative load, NaN load: no force.
  for (double load : {0.0, -100.0, std::nan("")}) {
    const auto o = t.forces(at(load, 0.1, 0.1));
    EXPECT_EQ(o.fx_n, 0.0);
    EXPECT_EQ(o.fy_n, 0.0);
    EXPECT_EQ(o.mz_nm, 0.0);
  }
  // Extreme inputs stay finite: a locked wheel at 90 deg, a huge load, reversing.
  for (const auto& in : {at(fz, -1.0, 1.5707963), at(50 * fz, 1.0, -0.5), at(fz, 0.1, 0.1, -5.0),
                         at(1.0, 10.0, 0.3, 1e-9)}) {
    const auto o = t.forces(in);
    EXPECT_TRUE(std::isfinite(o.fx_n) && std::isfinite(o.fy_n) && std::isfinite(o.mz_nm));
  }
  // Relaxation lengths: positive everywhere, the zero load included.
  for (double load : {0.0, 0.5 * fz, fz, 3.0 * fz}) {
    EXPECT_GE(t.longitudinal_relaxation_m(load), 0.01);
    EXPECT_GE(t.lateral_relaxation_m(load), 0.01);
    EXPECT_LT(t.longitudinal_relaxation_m(load), 3.0);
    EXPECT_LT(t.lateral_relaxation_m(load), 3.0);
  }
}

TEST_P(RealTyre, CorneringStiffnessIsTheSlopeAtZero) {
  const auto t = tyre();
  const double fz = GetParam().load;
  const double h = 1e-4;
  const double slope = -(t.forces(at(fz, 0.0, h)).fy_n - t.forces(at(fz, 0.0, -h)).fy_n) / (2 * h);
  EXPECT_NEAR(slope / t.cornering_stiffness(fz), 1.0, 0.1);
  const double kslope = (t.forces(at(fz, h, 0.0)).fx_n - t.forces(at(fz, -h, 0.0)).fx_n) / (2 * h);
  EXPECT_NEAR(kslope / t.longitudinal_slip_stiffness(fz), 1.0, 0.1);
}

// The wheel asks for its load-dependent properties in one call each tick (load_response,
// relaxation_lengths): they must be exactly the single queries, bit for bit, at every load —
// zero, a light and a nominal one, beyond FZMAX, and NaN (which must not turn into a number).
TEST_P(RealTyre, OneCallLoadQueriesEqualTheSingleOnes) {
  const auto t = tyre();
  const auto same = [](double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; };
  for (double fz : {0.0, 1.0, 800.0, GetParam().load, 3.0 * GetParam().load, 1e6, std::nan("")}) {
    const cabsim::vehicle::TyreLoadResponse r = t.load_response(fz);
    EXPECT_PRED2(same, r.peak_mu_x, t.peak_mu_x(fz)) << "fz " << fz;
    EXPECT_PRED2(same, r.peak_mu_y, t.peak_mu_y(fz)) << "fz " << fz;
    EXPECT_PRED2(same, r.cornering_stiffness, t.cornering_stiffness(fz)) << "fz " << fz;
    EXPECT_PRED2(same, r.longitudinal_slip_stiffness, t.longitudinal_slip_stiffness(fz)) << "fz " << fz;
    const cabsim::vehicle::TyreRelaxation x = t.relaxation_lengths(fz);
    EXPECT_PRED2(same, x.longitudinal_m, t.longitudinal_relaxation_m(fz)) << "fz " << fz;
    EXPECT_PRED2(same, x.lateral_m, t.lateral_relaxation_m(fz)) << "fz " << fz;
  }
}

INSTANTIATE_TEST_SUITE_P(AllFiveFiles, RealTyre, ::testing::ValuesIn(kFixtures),
                         [](const ::testing::TestParamInfo<Fixture>& info) {
                           std::string n = info.param.file;
                           n = n.substr(0, n.find('.'));
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

TEST(MagicFormula, TruckFileUsesTheFrictionEllipse) {
  // The file's combined coefficients RBY1, RCY1 are 0 (FE_METHOD = 'YES'); a Pacejka weighting
  // would leave Fy untouched by kappa. The ellipse reduces it.
  const auto t = MagicFormulaTyre::from_file(kTyres + "335_65R22_5_G275MSA_40psi.tir");
  const double fz = 16929.0;
  const auto d = t.evaluate(at(fz, 0.15, 0.05));
  EXPECT_LT(d.gyk, 0.8);
  EXPECT_LT(d.gxa, 1.0);
  // Fully saturated in both directions the force lies on the ellipse of the peaks.
  const auto o = t.forces(at(fz, 1.0, 1.0));
  const double dx = t.peak_mu_x(fz) * fz, dy = t.peak_mu_y(fz) * fz;
  EXPECT_LT(std::hypot(o.fx_n / dx, o.fy_n / dy), 1.0 + 1e-9);
}

TEST(MagicFormula, CamberMakesSideForceAndOddInGamma) {
  const auto t = MagicFormulaTyre::from_file(kTyres + "MagicFormula61_Parameters.tir");
  const double plus = t.forces(at(6752, 0.0, 0.0, 16.0, 1.0, 0.05)).fy_n;
  const double minus = t.forces(at(6752, 0.0, 0.0, 16.0, 1.0, -0.05)).fy_n;
  const double none = t.forces(at(6752, 0.0, 0.0, 16.0, 1.0, 0.0)).fy_n;
  EXPECT_GT(std::fabs(plus - minus), 200.0);  // a real camber thrust
  EXPECT_NEAR(0.5 * (plus + minus), none, 0.1 * std::fabs(plus - minus));
}

// ---- the ugly cases: each refused with file:line and the key -------------------------------

TEST(MagicFormulaErrors, TruncatedFile) {
  const std::string full = slurp(kTyres + "HMMWV_Pac02Tire.tir");
  // Cut in the middle of the lateral coefficients, inside the line of PKY1.
  const std::size_t cut = full.find("PKY1") + 30;
  const std::string text = full.substr(0, full.find('=', full.find("PKY1")) + 1);
  auto e = error_of([&] { MagicFormulaTyre(TirFile::parse(text, "cut.tir")); });
  EXPECT_EQ(e.file(), "cut.tir");
  EXPECT_GT(e.line(), 100);
  EXPECT_NE(e.what_only().find("PKY1"), std::string::npos) << e.what();
  EXPECT_NE(e.what_only().find("no value"), std::string::npos) << e.what();
  // Cut at a line end: the missing sections are named, at the end of the file.
  const std::string half = full.substr(0, full.rfind('\n', cut) + 1);
  e = error_of([&] { MagicFormulaTyre(TirFile::parse(half, "half.tir")); });
  EXPECT_EQ(e.file(), "half.tir");
  EXPECT_GT(e.line(), 100);
  EXPECT_NE(e.what_only().find("missing"), std::string::npos) << e.what();
}

TEST(MagicFormulaErrors, UnknownFittyp) {
  const std::string text = with_value("MagicFormula62_Parameters.tir", "FITTYP", "7");
  const auto e = error_of([&] { MagicFormulaTyre(TirFile::parse(text, "v.tir")); });
  EXPECT_EQ(e.line(), 14);
  EXPECT_NE(e.what_only().find("FITTYP"), std::string::npos) << e.what();
  EXPECT_NE(e.what_only().find("61 (MF 6.1)"), std::string::npos) << e.what();
  // Neither FITTYP nor a known format.
  const std::string text2 = with_value("HMMWV_Pac02Tire.tir", "PROPERTY_FILE_FORMAT", "'PAC89'");
  const auto e2 = error_of([&] { MagicFormulaTyre(TirFile::parse(text2, "p.tir")); });
  EXPECT_NE(e2.what_only().find("PAC89"), std::string::npos) << e2.what();
}

TEST(MagicFormulaErrors, NonNumericCoefficient) {
  const std::string text = with_value("MagicFormula62_Parameters.tir", "PDX1", "1.1632x");
  const auto e = error_of([&] { MagicFormulaTyre(TirFile::parse(text, "n.tir")); });
  EXPECT_EQ(e.line(), 162);
  EXPECT_NE(e.what_only().find("PDX1"), std::string::npos) << e.what();
  EXPECT_NE(e.what_only().find("not a number"), std::string::npos) << e.what();
  const std::string nan_text = with_value("MagicFormula62_Parameters.tir", "PKY1", "nan");
  const auto e2 = error_of([&] { MagicFormulaTyre(TirFile::parse(nan_text, "n.tir")); });
  EXPECT_EQ(e2.line(), 215);
  EXPECT_NE(e2.what_only().find("not finite"), std::string::npos) << e2.what();
}

TEST(MagicFormulaErrors, ZeroRadiusAndOtherNonPhysicalValues) {
  auto e = error_of([&] {
    MagicFormulaTyre(TirFile::parse(with_value("MagicFormula62_Parameters.tir", "UNLOADED_RADIUS", "0"), "r.tir"));
  });
  EXPECT_EQ(e.file(), "r.tir");
  EXPECT_EQ(e.line(), 28);
  EXPECT_NE(e.what_only().find("UNLOADED_RADIUS"), std::string::npos) << e.what();
  EXPECT_NE(e.what_only().find("(0, 5]"), std::string::npos) << e.what();

  e = error_of([&] {
    MagicFormulaTyre(TirFile::parse(with_value("HMMWV_Pac02Tire.tir", "VERTICAL_STIFFNESS", "-1e6"), "k.tir"));
  });
  EXPECT_NE(e.what_only().find("VERTICAL_STIFFNESS"), std::string::npos) << e.what();
  e = error_of([&] {
    MagicFormulaTyre(TirFile::parse(with_value("HMMWV_Pac02Tire.tir", "FNOMIN", "0"), "f.tir"));
  });
  EXPECT_NE(e.what_only().find("FNOMIN"), std::string::npos) << e.what();
  e = error_of([&] {
    MagicFormulaTyre(TirFile::parse(with_value("HMMWV_Pac02Tire.tir", "PDY1", "0"), "d.tir"));
  });
  EXPECT_NE(e.what_only().find("PDY1"), std::string::npos) << e.what();
  e = error_of([&] {
    MagicFormulaTyre(TirFile::parse(with_value("HMMWV_Pac02Tire.tir", "LMUX", "-1"), "l.tir"));
  });
  EXPECT_NE(e.what_only().find("LMUX"), std::string::npos) << e.what();
}

// Regression (issue 22): PVY1 = 1e30 and PVY3 = 1e308 loaded, and the physics diverged at t = 0.
TEST(MagicFormulaErrors, AbsurdCoefficientsAreRefusedWithTheirPlausibleRange) {
  const struct {
    const char* key;
    const char* value;
    const char* range;
  } cases[] = {{"PVY1", "1e30", "[-10, 10]"}, {"PVY3", "1e308", "[-10, 10]"}, {"PKY1", "-3e7", "[-10000, 10000]"},
               {"QBZ9", "1e12", "[-10000, 10000]"}};
  for (const auto& c : cases) {
    const std::string text = with_value("HMMWV_Pac02Tire.tir", c.key, c.value);
    const auto e = error_of([&] { MagicFormulaTyre(TirFile::parse(text, "absurd.tir")); });
    EXPECT_EQ(e.file(), "absurd.tir");
    EXPECT_EQ(e.line(), 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(
                                                                                         text.find(std::string("\n") + c.key) + 1),
                                                        '\n')))
        << e.what();
    EXPECT_NE(e.what_only().find(c.key), std::string::npos) << e.what();
    EXPECT_NE(e.what_only().find("out of range; allowed range " + std::string(c.range)), std::string::npos) << e.what();
  }
}

TEST(MagicFormulaErrors, UnknownKeyInACoefficientSectionAndNonSiUnits) {
  std::string text = slurp(kTyres + "MagicFormula61_Parameters.tir");
  const std::size_t at_pdy2 = text.find("PDY2 ");
  text.replace(at_pdy2, 5, "PDY22");
  auto e = error_of([&] { MagicFormulaTyre(TirFile::parse(text, "u.tir")); });
  EXPECT_NE(e.what_only().find("PDY22"), std::string::npos) << e.what();
  EXPECT_NE(e.what_only().find("did you mean"), std::string::npos) << e.what();
  EXPECT_EQ(e.line(), 1 + static_cast<int>(std::count(text.begin(), text.begin() + at_pdy2, '\n')));

  e = error_of([&] {
    MagicFormulaTyre(TirFile::parse(with_value("MagicFormula61_Parameters.tir", "LENGTH", "'mm'"), "mm.tir"));
  });
  EXPECT_NE(e.what_only().find("LENGTH"), std::string::npos) << e.what();
  EXPECT_EQ(e.line(), 7);
}
