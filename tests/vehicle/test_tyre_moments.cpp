// The Magic Formula's overturning and rolling-resistance moments, the inflation pressure as an
// input, the friction ellipse through zero slip, and `cabsim tyre eval`, on the real .tir files of
// tests/data/tyres. Expected values come from the published equations written out here (MF 6.2
// equation manual's Mx, Besselink et al. 2010 (A48) My, Pacejka 2012 (4.E25) Kya), with the
// coefficients the file holds; never from the code under test.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "sim/core/error.hpp"
#include "sim/vehicle/magic_formula.hpp"
#include "sim/vehicle/tyre_eval.hpp"
#include "tests/support/test_support.hpp"
#include "tests/vehicle/tyre_inputs.hpp"

using cabsim::InputError;
using cabsim::test::error_of;
using cabsim::vehicle::MagicFormulaTyre;
using cabsim::vehicle::MfCoefficients;
using cabsim::vehicle::TyreInput;

namespace {

const std::string kTyres = std::string(CABSIM_SAMPLE_DATA) + "/tyres/";

// The point at a camber and an inflation pressure (0: the file's).
TyreInput at(double fz, double kappa, double alpha, double vx = 16.0, double gamma = 0.0, double pressure = 0.0) {
  TyreInput in = cabsim::test::at(fz, kappa, alpha, vx, 1.0, gamma);
  in.pressure_pa = pressure;
  return in;
}

std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("cabsim_tyre_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

}  // namespace

// Mx of the MF 6.1 file (all of QSX1..QSX11 and PPMX1 non-zero) at a cornering, cambered point.
TEST(TyreMoments, OverturningMomentFollowsTheMf62Equation) {
  const auto t = MagicFormulaTyre::from_file(kTyres + "MagicFormula61_Parameters.tir");
  const MfCoefficients& c = t.coefficients();
  for (double gamma : {0.0, 0.03, -0.05}) {
    for (double pressure : {0.0, 2.2e5}) {
      const TyreInput in = at(5000.0, 0.02, 0.06, 16.0, gamma, pressure);
      const auto o = t.forces(in);
      const double p = pressure > 0.0 ? pressure : c.INFLPRES;
      const double dpi = (p - c.NOMPRES) / c.NOMPRES;
      const double fzn = in.fz_n / c.FNOMIN, fyn = o.fy_n / c.FNOMIN;
      const double expected =
          c.UNLOADED_RADIUS * in.fz_n * c.LMX *
              (c.QSX1 * c.LVMX - c.QSX2 * gamma * (1.0 + c.PPMX1 * dpi) + c.QSX3 * fyn +
               c.QSX4 * std::cos(c.QSX5 * std::atan(std::pow(c.QSX6 * fzn, 2))) * std::sin(c.QSX7 * gamma + c.QSX8 * std::atan(c.QSX9 * fyn)) +
               c.QSX10 * std::atan(c.QSX11 * fzn) * gamma) +
          c.UNLOADED_RADIUS * c.LMX * (o.fy_n * (c.QSX13 + c.QSX14 * std::fabs(gamma)) - in.fz_n * c.QSX12 * gamma * std::fabs(gamma));
      EXPECT_NEAR(o.mx_nm, expected, 1e-9 * std::fabs(expected) + 1e-9) << "gamma " << gamma << " p " << p;
      EXPECT_NE(o.mx_nm, 0.0);
    }
  }
}

// My: against the rolling, growing with speed, with the load to QSY7 and the pressure to QSY8;
// none at standstill; the MF 5.2 file's by its own PAC2002 form (Fz, no pressure).
TEST(TyreMoments, RollingResistanceMomentFollowsA48) {
  const auto t = MagicFormulaTyre::from_file(kTyres + "MagicFormula61_Parameters.tir");
  const MfCoefficients& c = t.coefficients();
  ASSERT_EQ(c.QSY2, 0.0) << "the check below leaves Fx out";
  const auto expected = [&](double fz, double vx, double p) {
    const double vn = vx / c.LONGVL;
    return -c.UNLOADED_RADIUS * c.FNOMIN * c.LMY * (c.QSY1 + c.QSY3 * std::fabs(vn) + c.QSY4 * std::pow(vn, 4)) *
           std::pow(fz / c.FNOMIN, c.QSY7) * std::pow(p / c.NOMPRES, c.QSY8);
  };
  for (double vx : {5.0, 16.0, 30.0})
    for (double p : {2.0e5, 2.6e5, 3.5e5})
      EXPECT_NEAR(t.forces(at(4000.0, 0.0, 0.0, vx, 0.0, p)).my_nm, expected(4000.0, vx, p), 1e-9) << vx << " " << p;
  EXPECT_LT(t.forces(at(4000.0, 0.0, 0.0, 10.0)).my_nm, 0.0) << "against forward rolling";
  EXPECT_GT(t.forces(at(4000.0, 0.0, 0.0, -10.0)).my_nm, 0.0) << "against rolling backwards";
  EXPECT_EQ(t.forces(at(4000.0, 0.0, 0.0, 0.0)).my_nm, 0.0) << "no rolling, no rolling resistance";

  const auto hmmwv = MagicFormulaTyre::from_file(kTyres + "HMMWV_Pac02Tire.tir");
  const MfCoefficients& h = hmmwv.coefficients();
  const double fz = 9000.0;
  EXPECT_NEAR(hmmwv.forces(at(fz, 0.0, 0.0, 20.0)).my_nm, -h.UNLOADED_RADIUS * fz * h.LMY * h.QSY1, 1e-9)
      << "PAC2002: R0 Fz QSY1 (its QSY2..QSY4 are 0)";
}

// The MF 6.1 pressure terms take the pressure given per evaluation (central tyre inflation):
// cornering stiffness by (4.E25) with dpi from the input, the file's INFLPRES when none is given.
TEST(TyreMoments, PressureIsAnInputOfTheMf61Equations) {
  const auto t = MagicFormulaTyre::from_file(kTyres + "MagicFormula61_Parameters.tir");
  const MfCoefficients& c = t.coefficients();
  const double fz = 5000.0, fz0 = c.FNOMIN * c.LFZO;
  for (double p : {2.0e5, 2.6e5, 3.8e5}) {
    const double dpi = (p - c.NOMPRES) / c.NOMPRES;
    const double kya = c.PKY1 * fz0 * (1.0 + c.PPY1 * dpi) * std::sin(c.PKY4 * std::atan((fz / fz0) / (c.PKY2 * (1.0 + c.PPY2 * dpi)))) * c.LKY;
    EXPECT_NEAR(t.evaluate(at(fz, 0.0, 0.0, 16.0, 0.0, p)).kya, kya, 1e-6 * std::fabs(kya)) << p;
  }
  EXPECT_EQ(t.forces(at(fz, 0.05, 0.05)).fy_n, t.forces(at(fz, 0.05, 0.05, 16.0, 0.0, c.INFLPRES)).fy_n);
  EXPECT_NE(t.forces(at(fz, 0.05, 0.05)).fy_n, t.forces(at(fz, 0.05, 0.05, 16.0, 0.0, 1.8e5)).fy_n);
}

// The truck file's friction ellipse (FE_METHOD = 'YES'): through zero slip the forces and Mz
// change by what the slip's own change gives (they jumped: Fy -661 N at kappa = 0, 0 at 1e-9).
TEST(TyreMoments, FrictionEllipseIsContinuousThroughZeroSlip) {
  const auto t = MagicFormulaTyre::from_file(kTyres + "335_65R22_5_G275MSA_40psi.tir");
  ASSERT_TRUE(t.friction_ellipse());
  const double fz = 16929.0;
  const auto origin = t.forces(at(fz, 0.0, 0.0));
  EXPECT_GT(std::fabs(origin.fy_n), 100.0) << "the file's side force at zero slip, which the jump lost";
  for (double d : {1e-9, -1e-9, 1e-7}) {
    for (const TyreInput& in : {at(fz, d, 0.0), at(fz, 0.0, d), at(fz, d, d)}) {
      const auto o = t.forces(in);
      EXPECT_NEAR(o.fx_n, origin.fx_n, 1.0) << in.slip_ratio << " " << in.slip_angle_rad;
      EXPECT_NEAR(o.fy_n, origin.fy_n, 1.0) << in.slip_ratio << " " << in.slip_angle_rad;
      EXPECT_NEAR(o.mz_nm, origin.mz_nm, 0.1) << in.slip_ratio << " " << in.slip_angle_rad;
    }
  }
  // Away from zero the ellipse still saturates on the peaks.
  const auto o = t.forces(at(fz, 1.0, 1.0));
  EXPECT_LT(std::hypot(o.fx_n / (t.peak_mu_x(fz) * fz), o.fy_n / (t.peak_mu_y(fz) * fz)), 1.0 + 1e-9);
}

TEST(TyreEval, EachRowIsTheModelsForcesAndMoments) {
  const std::string tir = kTyres + "MagicFormula61_Parameters.tir";
  const auto cases = write_temp("cases.csv", "fz,kappa,alpha,gamma,phit,vx,pressure\n4000,0,0,0,0,16,0\n5000,0.05,-0.04,0.02,0,12,220000\n");
  const std::string out = cabsim::vehicle::evaluate_tyre_cases(tir, cases);
  std::istringstream lines(out);
  std::string header, row1, row2;
  std::getline(lines, header);
  std::getline(lines, row1);
  std::getline(lines, row2);
  EXPECT_EQ(header, "kappa,alpha,gamma,phit,vx,pressure,fx,fy,fz,mx,my,mz");
  const auto t = MagicFormulaTyre::from_file(tir);
  const auto f = t.forces(at(5000.0, 0.05, -0.04, 12.0, 0.02, 220000.0));
  std::vector<double> v;
  std::istringstream cells(row2);
  for (std::string cell; std::getline(cells, cell, ',');) v.push_back(std::stod(cell));
  ASSERT_EQ(v.size(), 12u) << row2;
  EXPECT_NEAR(v[6], f.fx_n, 1e-6 * std::fabs(f.fx_n));
  EXPECT_NEAR(v[7], f.fy_n, 1e-6 * std::fabs(f.fy_n));
  EXPECT_EQ(v[8], 5000.0);
  EXPECT_NEAR(v[9], f.mx_nm, 1e-6 * std::fabs(f.mx_nm));
  EXPECT_NEAR(v[10], f.my_nm, 1e-6 * std::fabs(f.my_nm));
  EXPECT_NEAR(v[11], f.mz_nm, 1e-6 * std::fabs(f.mz_nm));
  std::filesystem::remove(cases);
}

TEST(TyreEval, BadCasesAreOneErrorAtTheirPlace) {
  const std::string tir = kTyres + "HMMWV_Pac02Tire.tir";
  const auto check = [&](const std::string& name, const std::string& text, const std::string& want) {
    const auto p = write_temp(name, text);
    const std::string e = error_of([&] { cabsim::vehicle::evaluate_tyre_cases(tir, p); }).what();
    EXPECT_NE(e.find(want), std::string::npos) << e;
    std::filesystem::remove(p);
  };
  check("deg.csv", "fz,kappa,alpha,gamma,phit,vx\n4000,0,5,0,0,16\n", ":2:8: alpha");
  check("turn.csv", "fz,kappa,alpha,gamma,phit,vx\n4000,0,0,0,0.5,16\n", "turn slip is not modelled yet");
  check("col.csv", "fz,kappa,alpha,gamma,phit,vx,speed\n4000,0,0,0,0,16,3\n", "unknown column \"speed\"");
  check("missing.csv", "fz,kappa,alpha,gamma,vx\n4000,0,0,0,16\n", "no phit column");
  check("nan.csv", "fz,kappa,alpha,gamma,phit,vx\nnan,0,0,0,0,16\n", ":2:1: fz");
}
