// The physics that must hold for every shipped vehicle (issue 3), checked by running each through
// the standard maneuvers of `cabsim maneuver` on the full model. Maneuvers are shortened where the
// property shows early (accelerate 12 s, slope-hold as in CONTRACT: 30 s).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numeric>
#include <set>

#include "sim/core/config.hpp"
#include "sim/core/error.hpp"
#include "sim/core/paths.hpp"
#include "sim/vehicle/maneuver.hpp"
#include "sim/vehicle/vehicle.hpp"
#include "sim/vehicle/vehicle_analysis.hpp"

using namespace cabsim;
using namespace cabsim::vehicle;

namespace {
constexpr double kG = 9.81;

std::vector<std::string> vehicle_files() {
  std::vector<std::string> out;
  for (const auto& f : shipped_vehicle_files()) out.push_back(f.string());
  return out;
}

ManeuverOptions options(const std::string& name, const std::string& file) {
  ManeuverOptions o;
  o.name = name;
  o.vehicle_file = file;
  return o;
}

std::string label(const testing::TestParamInfo<std::string>& info) {
  return std::filesystem::path(info.param).stem().string();
}

// CABSIM_TEST_TRACE_DIR=dir keeps each maneuver's trace as CSV there, for looking into a failure.
ManeuverResult run(const ManeuverOptions& o) {
  ManeuverResult r = run_maneuver(o);
  if (const char* dir = std::getenv("CABSIM_TEST_TRACE_DIR")) {
    std::string test = testing::UnitTest::GetInstance()->current_test_info()->name();
    std::replace(test.begin(), test.end(), '/', '_');
    r.trace.write_csv(std::filesystem::path(dir) / (std::filesystem::path(o.vehicle_file).stem().string() + "-" + test + "-" + o.name + (o.abs ? (*o.abs ? "-abs" : "-noabs") : "") + ".csv"));
  }
  return r;
}

class EveryVehicle : public testing::TestWithParam<std::string> {};
}  // namespace

TEST(ManeuverSetup, FourShippedVehiclesOfFourToEightWheels) {
  const auto files = shipped_vehicle_files();
  ASSERT_GE(files.size(), 4u);
  std::set<int> wheels;
  for (const auto& f : files) wheels.insert(load_vehicle_def(read_toml_file(f)).wheel_count());
  EXPECT_TRUE(wheels.count(4) && wheels.count(6) && wheels.count(8));
}

TEST(ManeuverSetup, BadNamesAreRefused) {
  ManeuverOptions o = options("brakes", "content/vehicles/light_utility_4x4.toml");
  EXPECT_THROW(run_maneuver(o), InputError);
  o.name = "brake";
  o.surface = "asphalt";
  EXPECT_THROW(run_maneuver(o), InputError);
  o.surface = "asphalt_dry";
  o.vehicle_file = "content/vehicles/no_such_vehicle.toml";
  EXPECT_THROW(run_maneuver(o), InputError);
}

TEST(SingleTrackModel, TwoAxlesIsTheTextbookFormula) {
  // K = m / L (b / Cf - a / Cr), A = L, for a tyre without aligning moment (the simple tyre).
  VehicleDef def = load_vehicle_def(read_toml_file(resolve_content_path("content/vehicles/passenger_car.toml")));
  def.tyre.tir_file.clear();
  const AxleTyres tyres(def);
  const TyreModel* tyre = &tyres.of_axle(0);
  const auto loads = static_axle_loads(def, tyres);
  const double a = def.axles[0].x_m, b = -def.axles[1].x_m;
  EXPECT_NEAR(loads[0] + loads[1], def.chassis.mass_kg * kG, 1e-6 * def.chassis.mass_kg * kG);
  EXPECT_NEAR(loads[0] * a, loads[1] * b, 1e-6 * loads[0] * a);  // no pitch moment
  const double cf = 2 * tyre->cornering_stiffness(0.5 * loads[0]), cr = 2 * tyre->cornering_stiffness(0.5 * loads[1]);
  // The simple tyre's pneumatic trail moves each axle's side force back by t.
  TyreInput probe;
  probe.vx_mps = 20.0;
  probe.slip_angle_rad = 0.01;
  probe.fz_n = 0.5 * loads[0];
  const double tf = -tyre->forces(probe).mz_nm / tyre->forces(probe).fy_n;
  probe.fz_n = 0.5 * loads[1];
  const double tr = -tyre->forces(probe).mz_nm / tyre->forces(probe).fy_n;
  EXPECT_GT(tf, 0.0);
  const double a_eff = a - tf, b_eff = b + tr;
  const SingleTrackModel m = single_track_model(def, tyres);
  EXPECT_NEAR(m.curvature_gain_rad_m, a_eff + b_eff, 1e-6);
  EXPECT_NEAR(m.understeer_rad_per_mps2, def.chassis.mass_kg / (a_eff + b_eff) * (b_eff / cf - a_eff / cr), 1e-9);
}

TEST_P(EveryVehicle, AbsBrakingStaysWithinTheFrictionLimit) {
  const ManeuverResult r = run(options("brake", GetParam()));
  const auto& s = r.summary;
  ASSERT_TRUE(s["stopped"].get<bool>()) << s.dump();
  const double v0 = s["initial_speed_mps"], mu = s["peak_mu"], d = s["stopping_distance_m"];
  EXPECT_GT(v0, 26.0);
  const double bound = v0 * v0 / (2.0 * mu * kG);
  EXPECT_GE(d, bound) << s.dump();
  EXPECT_LE(d, 1.3 * bound) << s.dump();
  EXPECT_FALSE(s["wheels_locked"].get<bool>()) << s.dump();
  EXPECT_TRUE(s["physics_ok"].get<bool>());
}

TEST_P(EveryVehicle, WithoutAbsWheelsLockAndSteeringNoLongerTurns) {
  ManeuverOptions o = options("brake", GetParam());
  // The driver steers once the brakes are fully on (0.5 s: every shipped vehicle's wheels have
  // locked by then without ABS). Steering at the brake step itself measured the turn made in
  // the few tenths of a second before the wheels locked, and a locked vehicle keeps the yaw it
  // had: that is the driver's steering before the lock, not steering of locked wheels.
  o.brake_steer = 0.3;
  o.brake_steer_after_s = 0.5;
  o.abs = false;
  const ManeuverResult locked = run(o);
  o.abs = true;
  const ManeuverResult abs = run(o);
  const auto& l = locked.summary;
  ASSERT_TRUE(l["stopped"].get<bool>()) << l.dump();
  const double bound = l["friction_limit_distance_m"];
  EXPECT_GE(l["stopping_distance_m"].get<double>(), bound) << l.dump();
  EXPECT_TRUE(l["wheels_locked"].get<bool>()) << l.dump();
  // The same steering input turns the vehicle with ABS and (almost) not with locked wheels.
  const double turn_locked = std::fabs(l["heading_change_rad"].get<double>());
  const double turn_abs = std::fabs(abs.summary["heading_change_rad"].get<double>());
  EXPECT_LT(turn_locked, 0.05) << l.dump();
  EXPECT_GT(turn_abs, 4.0 * turn_locked + 0.1) << abs.summary.dump();
}

TEST_P(EveryVehicle, KineticEnergyNeverRisesFasterThanEnginePower) {
  ManeuverOptions o = options("accelerate", GetParam());
  o.duration_s = 12.0;
  const ManeuverResult r = run(o);
  const VehicleDef& def = r.def;
  ASSERT_TRUE(r.summary["physics_ok"].get<bool>());
  EXPECT_GT(r.summary["top_speed_mps"].get<double>(), 8.0) << r.summary.dump();
  // The engine's best: max over rpm of full-load torque times speed (fine sampling of the map).
  double p_max = 0.0;
  for (double rpm = 0; rpm <= def.engine.max_rpm * 1.1; rpm += 1.0)
    p_max = std::max(p_max, def.engine.full_load_torque_nm(rpm) * rpm * 2.0 * M_PI / 60.0);
  const auto vx = r.trace.series("vehicle/vx"), vy = r.trace.series("vehicle/vy"), vz = r.trace.series("vehicle/vz");
  const auto rpm = r.trace.series("engine/rpm"), t = r.trace.series("t");
  std::vector<std::vector<double>> omega;
  for (int i = 0; i < def.wheel_count(); ++i) omega.push_back(r.trace.series("wheel/" + std::to_string(i) + "/omega"));
  std::vector<double> energy(t.size());
  for (std::size_t k = 0; k < t.size(); ++k) {
    double e = 0.5 * def.chassis.mass_kg * (vx[k] * vx[k] + vy[k] * vy[k] + vz[k] * vz[k]);
    const double we = rpm[k] * 2.0 * M_PI / 60.0;
    e += 0.5 * def.engine.inertia_kgm2 * we * we;
    for (int i = 0; i < def.wheel_count(); ++i) {
      const double inertia = def.axle_tyre(static_cast<std::size_t>(i / 2)).wheel_inertia_kgm2 +
                             (def.axles[static_cast<std::size_t>(i / 2)].driven ? def.transmission.driveline_inertia_kgm2 : 0.0);
      e += 0.5 * inertia * omega[static_cast<std::size_t>(i)][k] * omega[static_cast<std::size_t>(i)][k];
    }
    energy[k] = e;
  }
  // Over every 0.1 s window after the settling second (the engine starts idling: its own
  // flywheel energy is counted, so the window rate is what the fuel delivers).
  double worst = 0.0;
  for (std::size_t k = 0; k + 10 < t.size(); ++k) {
    if (t[k] < 1.0) continue;
    worst = std::max(worst, (energy[k + 10] - energy[k]) / (t[k + 10] - t[k]));
  }
  EXPECT_LE(worst, p_max) << "peak rate " << worst << " W, engine " << p_max << " W";
  EXPECT_GT(worst, 0.2 * p_max);  // and it does accelerate hard
}

// Disabled until the model passes it: the measured understeer gradient is up to twice the linear
// single-track model's (issue 3's note has the figures and the causes ruled out).
// On a 100 m circle: the single-track model has no track width, and on 50 m the two-track
// kinematics it leaves out (the inner and outer wheels' different slip angles and Ackermann
// angles, weighted by the lateral load transfer) moved the 6x6 and 8x8 by 20-30 %.
TEST_P(EveryVehicle, SteadyCorneringWithinFrictionAndLinearUndersteer) {
  ManeuverOptions o = options("circle", GetParam());
  o.radius_m = 100.0;
  const ManeuverResult r = run(o);
  const auto& s = r.summary;
  ASSERT_TRUE(s["physics_ok"].get<bool>()) << s.dump();
  const double mu = s["peak_mu_lateral"], ay = s["max_lateral_accel_mps2"];
  EXPECT_LE(ay, mu * kG) << s.dump();
  EXPECT_GT(ay, 0.5 * mu * kG) << s.dump();
  ASSERT_FALSE(s["understeer_gradient_deg_per_g"].is_null()) << s.dump();
  const double k = s["understeer_gradient_deg_per_g"], k_model = s["linear_model_understeer_gradient_deg_per_g"];
  EXPECT_NEAR(k, k_model, 0.2 * std::fabs(k_model)) << s.dump();
}

TEST_P(EveryVehicle, HandbrakeHoldsOnTwentyPercent) {
  const ManeuverResult r = run(options("slope-hold", GetParam()));
  EXPECT_LT(r.summary["creep_m"].get<double>(), 0.01) << r.summary.dump();
  EXPECT_TRUE(r.summary["physics_ok"].get<bool>());
}

TEST_P(EveryVehicle, AtRestOnFlatGroundNothingDriftsOrJitters) {
  ManeuverOptions o = options("slope-hold", GetParam());
  o.grade_percent = 0.0;
  o.engine_on = true;
  o.duration_s = 10.0;
  const ManeuverResult r = run(o);
  EXPECT_LT(r.summary["creep_m"].get<double>(), 0.001) << r.summary.dump();
  const auto t = r.trace.series("t");
  const auto& def = r.def;
  // In the last 5 s: specific force steady to 0.01 m/s^2, wheel loads to 0.5 % of the static load.
  const double static_wheel = def.chassis.mass_kg * kG / def.wheel_count();
  auto spread = [&](const std::string& name) {
    const auto v = r.trace.series(name);
    double lo = 1e300, hi = -1e300;
    for (std::size_t k = 0; k < t.size(); ++k)
      if (t[k] > t.back() - 5.0) {
        lo = std::min(lo, v[k]);
        hi = std::max(hi, v[k]);
      }
    return hi - lo;
  };
  for (const char* f : {"vehicle/fx", "vehicle/fy", "vehicle/fz", "driver/fx", "driver/fy", "driver/fz"})
    EXPECT_LT(spread(f), 0.01) << f;
  for (int i = 0; i < def.wheel_count(); ++i) {
    const std::string w = "wheel/" + std::to_string(i) + "/";
    EXPECT_LT(spread(w + "fz"), 0.005 * static_wheel) << w;
    EXPECT_LT(spread(w + "fx"), 0.005 * static_wheel) << w;
    EXPECT_LT(spread(w + "omega"), 1e-3) << w;
  }
}

TEST_P(EveryVehicle, StandsAtItsStaticRideHeightWithAllSpringsLoaded) {
  ManeuverOptions o = options("slope-hold", GetParam());
  o.grade_percent = 0.0;
  o.duration_s = 3.0;
  const ManeuverResult r = run(o);
  const auto& def = r.def;
  const auto z = r.trace.series("vehicle/z"), pitch = r.trace.series("vehicle/pitch"), roll = r.trace.series("vehicle/roll");
  EXPECT_NEAR(z.back(), def.chassis.cg_height_m, 0.01);  // the ground is at z = 0
  EXPECT_LT(std::fabs(pitch.back()), 0.2 * M_PI / 180.0);
  EXPECT_LT(std::fabs(roll.back()), 0.05 * M_PI / 180.0);
  const auto loads = static_axle_loads(def, AxleTyres(def));
  for (int i = 0; i < def.wheel_count(); ++i) {
    const auto fz = r.trace.series("wheel/" + std::to_string(i) + "/fz");
    for (double f : fz) ASSERT_GT(f, 0.0) << "wheel " << i;
    EXPECT_NEAR(fz.back(), 0.5 * loads[static_cast<std::size_t>(i / 2)], 0.02 * loads[static_cast<std::size_t>(i / 2)])
        << "wheel " << i;
  }
}

TEST(HeavyEightWheeler, IsShippedAndWeighsSixTonnesOrMore) {
  bool found = false;
  for (const auto& f : shipped_vehicle_files()) {
    const VehicleDef d = load_vehicle_def(read_toml_file(f));
    if (d.wheel_count() == 8 && d.chassis.mass_kg >= 6000.0) found = true;
  }
  EXPECT_TRUE(found);
}

TEST_P(EveryVehicle, StepSteerAndCoastdownGiveSaneFigures) {
  const ManeuverResult s = run(options("step-steer", GetParam()));
  ASSERT_TRUE(s.summary["physics_ok"].get<bool>());
  EXPECT_GT(s.summary["yaw_rate_gain"].get<double>(), 0.0) << s.summary.dump();
  ASSERT_FALSE(s.summary["yaw_rate_response_time_s"].is_null()) << s.summary.dump();
  EXPECT_LT(s.summary["yaw_rate_response_time_s"].get<double>(), 1.0) << s.summary.dump();
  EXPECT_NEAR(s.summary["steady_lateral_accel_mps2"].get<double>(), 4.0, 1.0) << s.summary.dump();
  ManeuverOptions o = options("coastdown", GetParam());
  o.speed_kmh = 40.0;
  const ManeuverResult c = run(o);
  ASSERT_FALSE(c.summary["coastdown_time_s"].is_null()) << c.summary.dump();
  // Drag and rolling resistance alone: no faster than the rolling resistance of asphalt plus the
  // drag at the start would stop it, and no slower than rolling resistance alone.
  const double t = c.summary["coastdown_time_s"], v0 = c.summary["initial_speed_mps"];
  const double dv = v0 - 5.0 / 3.6;
  // The wheels and driveline spin down too: they add I / R^2 each to the mass being slowed.
  double rotating = 0.0;
  const AxleTyres tyres(c.def);
  for (std::size_t k = 0; k < c.def.axles.size(); ++k) {
    const AxleDef& a = c.def.axles[k];
    const double radius = tyres.of_axle(k).unloaded_radius_m();
    rotating += 2.0 * (c.def.axle_tyre(k).wheel_inertia_kgm2 + (a.driven ? c.def.transmission.driveline_inertia_kgm2 : 0.0)) /
                (radius * radius);
  }
  const double mass_ratio = (c.def.chassis.mass_kg + rotating) / c.def.chassis.mass_kg;
  EXPECT_LT(t, mass_ratio * dv / (0.010 * kG)) << c.summary.dump();
  EXPECT_GT(t, dv / (0.010 * kG + 0.5 * 1.225 * c.def.chassis.drag_area_m2 * v0 * v0 / c.def.chassis.mass_kg) * 0.8)
      << c.summary.dump();
}

INSTANTIATE_TEST_SUITE_P(Shipped, EveryVehicle, testing::ValuesIn(vehicle_files()), label);
