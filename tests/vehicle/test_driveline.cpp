// The driveline of issue 3: clutch and manual gearbox, engine start and stall, transfer case low
// range, open / locked / limited-slip differentials, and the fault signals. Each test runs the
// full vehicle model (tyres, suspension, Bullet chassis) on a test ground built in memory, except
// the differential's own torque split, which is checked on the tree directly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <unistd.h>
#include <filesystem>
#include <memory>
#include <string>

#include "sim/core/config.hpp"
#include "sim/core/error.hpp"
#include "sim/core/game_manager.hpp"
#include "sim/core/paths.hpp"
#include "sim/terrain/heightmap.hpp"
#include "sim/terrain/terrain.hpp"
#include "sim/vehicle/driveline.hpp"
#include "sim/vehicle/physics_world.hpp"
#include "sim/vehicle/vehicle.hpp"

using namespace cabsim;
using namespace cabsim::vehicle;
namespace fs = std::filesystem;

namespace {

VehicleDef shipped(const std::string& name) {
  return load_vehicle_def(read_toml_file(resolve_content_path("content/vehicles/" + name + ".toml")));
}

// A 400 m x 40 m test ground rising `grade` along +x. With split_mu the half y > 0 (the left of a
// vehicle heading +x) is ice and the rest dry asphalt; otherwise all dry asphalt. The ground is
// written as PNG height map and material mask, the way a real terrain is loaded.
std::unique_ptr<terrain::Terrain> make_ground(double grade, bool split_mu) {
  const int columns = 401, rows = 41;
  const fs::path dir = fs::temp_directory_path() / ("cabsim_driveline_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const double rise = grade * (columns - 1);
  std::vector<std::uint16_t> grey(static_cast<std::size_t>(columns) * rows);
  terrain::RgbImage mask{columns, rows, std::vector<std::uint8_t>(static_cast<std::size_t>(columns) * rows * 3, 0)};
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < columns; ++c) {
      const std::size_t k = static_cast<std::size_t>(r) * columns + c;
      grey[k] = static_cast<std::uint16_t>(std::lround(rise > 0 ? 65535.0 * c / (columns - 1) : 0.0));
      const double y = 20.0 - r;  // image row 0 is north (y = +20)
      if (split_mu && y > 0.0) mask.rgb[3 * k] = 255;
    }
  terrain::write_grey16_png(dir / "height.png", columns, rows, grey);
  terrain::write_rgb_png(dir / "mask.png", mask);
  terrain::TerrainDef def;
  def.heightmap_png = dir / "height.png";
  def.mask_png = dir / "mask.png";
  def.grid.cell_m = 1.0;
  def.grid.height_scale_m = rise > 0 ? rise : 1.0;
  def.grid.origin_x_m = -200.0;
  def.grid.origin_y_m = -20.0;
  def.materials = {{{255, 0, 0}, "ice"}, {{0, 0, 0}, "asphalt_dry"}};
  def.default_surface = "asphalt_dry";
  auto ground = std::make_unique<terrain::Terrain>(
      def, terrain::SurfaceTable::load_file(resolve_content_path("content/surfaces.toml")));
  fs::remove_all(dir);
  return ground;
}

// One vehicle on its ground, stepped by external steps (10 ms) with a fixed input.
class Drive {
public:
  Drive(const VehicleDef& def, double grade = 0.0, bool split_mu = false, double x_m = -150.0)
      : ground_(make_ground(grade, split_mu)), gm_(std::make_unique<GameManager>()) {
    terrain::declare_surface_signals(gm_->signals(), ground_->surfaces());
    physics_ = &gm_->add_game_actor<PhysicsWorld>(*ground_);
    StartPose start;
    start.x_m = x_m;
    start.pitch_rad = -std::atan(grade);
    vehicle_ = &gm_->add_game_actor<Vehicle>(def, *physics_, gm_->signals(), start);
  }
  void run(const DriverInput& in, double seconds) {
    const int steps = static_cast<int>(std::lround(seconds / gm_->clock().external_step_s()));
    for (int k = 0; k < steps; ++k) {
      vehicle_->set_input(in);
      gm_->step_external();
      ASSERT_FALSE(vehicle_->failed()) << vehicle_->failure();
    }
  }
  double signal(const std::string& name) const { return gm_->signals().value(gm_->signals().resolve(name)); }
  void set(const std::string& name, double v) {
    ASSERT_EQ(gm_->signals().try_set(gm_->signals().resolve(name), v), "");
  }
  Vehicle& vehicle() { return *vehicle_; }
  double x() const { return signal("vehicle/x"); }

private:
  std::unique_ptr<terrain::Terrain> ground_;
  std::unique_ptr<GameManager> gm_;
  PhysicsWorld* physics_ = nullptr;
  Vehicle* vehicle_ = nullptr;
};

DriverInput on(int gear = 1) {
  DriverInput in;
  in.gear = gear;
  in.buttons = static_cast<std::uint16_t>(CabButton::ignition);
  return in;
}

// The HMMWV with every differential open and lockable (the shipped one has a Torsen centre).
VehicleDef utility_with_open_lockable_diffs() {
  VehicleDef def = shipped("light_utility_4x4");
  for (AxleDef& a : def.axles) a.differential = {.kind = DifferentialDef::Kind::open, .lockable = true};
  def.driveline.centre = {.kind = DifferentialDef::Kind::open, .lockable = true, .front_torque_fraction = 0.5};
  return def;
}

}  // namespace

// Split mu on a 15 % climb: the left wheels on ice (mu about 0.1), the right on dry asphalt.
// With open differentials every axle passes only what its ice wheel can hold, twice that in all,
// about 0.1 of the weight against 0.15 of the grade: the ice wheels spin and the vehicle does not
// climb. Locked, the asphalt wheels take the torque and it drives off up the hill.
TEST(SplitMu, OpenDifferentialsSpinTheIceWheelsLockedOnesDriveOff) {
  const VehicleDef def = utility_with_open_lockable_diffs();
  double climbed[2] = {0, 0}, ice_spin[2] = {0, 0}, partner_gap[2] = {0, 0};
  for (int locked = 0; locked < 2; ++locked) {
    Drive d(def, 0.15, true);
    DriverInput hold = on();
    hold.brake = 1.0;
    d.run(hold, 1.0);
    const double x0 = d.x();
    DriverInput go = on();
    go.throttle = 0.3;
    go.set(CabButton::differential_lock, locked == 1);
    // The driver holds the lane: locked on split mu, the asphalt side pushes harder and yaws
    // the vehicle toward the ice.
    for (int k = 0; k < 800; ++k) {
      go.steer = std::clamp(-2.0 * d.signal("vehicle/yaw") - 0.5 * d.signal("vehicle/y"), -1.0, 1.0);
      d.run(go, 0.01);
    }
    climbed[locked] = d.x() - x0;
    const double radius = d.vehicle().tyres().of_wheel(0).unloaded_radius_m();
    ice_spin[locked] = d.signal("wheel/0/omega") * radius - std::max(0.0, d.signal("vehicle/speed"));
    partner_gap[locked] = std::fabs(d.signal("wheel/0/omega") - d.signal("wheel/1/omega"));
    EXPECT_EQ(d.signal("driveline/differential_lock"), locked);
  }
  EXPECT_LT(climbed[0], 1.0) << "open differentials: the ice wheels should spin and the vehicle stay";
  EXPECT_GT(ice_spin[0], 3.0) << "open: the ice wheel spins (m/s of slip)";
  EXPECT_GT(climbed[1], 10.0) << "locked differentials: the vehicle should drive up the grade";
  EXPECT_LT(partner_gap[1], 0.05) << "locked: the ice wheel turns with its asphalt partner";
  EXPECT_LT(ice_spin[1], 1.0) << "locked: and neither spins";
}

// A HMMWV with Torsen axle differentials (torque bias ratio 3, as the real one has; the shipped
// file has open lockable axles and the Torsen between the axles): with one side on ice and its
// wheels spinning, each axle's asphalt wheel gets three times the torque of its ice wheel.
TEST(LimitedSlip, TorqueBiasRatioHoldsInTheSteadyState) {
  VehicleDef def = shipped("light_utility_4x4");
  ASSERT_EQ(def.driveline.centre.kind, DifferentialDef::Kind::limited_slip);
  const double bias_ratio = 3.0;
  for (AxleDef& a : def.axles)
    a.differential = {.kind = DifferentialDef::Kind::limited_slip,
                      .locking_coefficient = (bias_ratio - 1.0) / (bias_ratio + 1.0)};
  Drive d(def, 0.0, true);
  DriverInput go = on();
  go.throttle = 0.5;
  d.run(go, 3.0);
  double ratio_sum[2] = {0, 0};
  int n = 0;
  for (int k = 0; k < 100; ++k) {
    d.run(go, 0.01);
    for (int axle = 0; axle < 2; ++axle) {
      const double ice = d.signal("wheel/" + std::to_string(2 * axle) + "/drive_torque_nm");
      const double asphalt = d.signal("wheel/" + std::to_string(2 * axle + 1) + "/drive_torque_nm");
      ASSERT_GT(ice, 1.0);
      ratio_sum[axle] += asphalt / ice;
    }
    ++n;
  }
  EXPECT_NEAR(ratio_sum[0] / n, bias_ratio, 0.15);
  EXPECT_NEAR(ratio_sum[1] / n, bias_ratio, 0.15);
  // And the ice wheels do spin (the bias ratio is the limit, reached only while slipping).
  const double radius = d.vehicle().tyres().of_wheel(0).unloaded_radius_m();
  EXPECT_GT(d.signal("wheel/0/omega") * radius, d.signal("vehicle/speed") + 0.5);
}

// The split on the tree alone: 2000 N m into a Torsen axle (TBR 3) with the left wheel spinning
// faster; open, it would be 1000 / 1000.
TEST(LimitedSlip, TreeSplitsByTheBiasRatioWhenSlippingAndEquallyWhenOpen) {
  VehicleDef def = shipped("passenger_car");  // one driven axle: the tree is one differential
  def.axles[0].differential = {.kind = DifferentialDef::Kind::limited_slip, .locking_coefficient = 0.5};
  Driveline tree(def);
  ASSERT_EQ(tree.driven_wheels(), (std::vector<int>{0, 1}));
  std::vector<DrivenWheel> w = {{.omega = 20.0, .inertia_kgm2 = 1.2, .road_torque_nm = -100.0},
                                {.omega = 10.0, .inertia_kgm2 = 1.2, .road_torque_nm = -1800.0}};
  std::vector<double> torque;
  const DrivelineLoad load = tree.load(w);
  EXPECT_NEAR(load.omega, 15.0, 1e-12);
  tree.distribute(2000.0, false, 0.001, torque);
  EXPECT_NEAR(torque[1] / torque[0], 3.0, 1e-9);
  EXPECT_NEAR(torque[0] + torque[1], 2000.0, 1e-9);
  def.axles[0].differential = {};
  Driveline open(def);
  open.load(w);
  open.distribute(2000.0, true, 0.001, torque);  // not lockable: the switch does nothing
  EXPECT_NEAR(torque[0], 1000.0, 1e-9);
  EXPECT_NEAR(torque[1], 1000.0, 1e-9);
}

// A manual car in first at standstill: letting the clutch up quickly without throttle stalls the
// engine; with throttle and a slow release the car moves off and the engine keeps running.
TEST(Clutch, ReleasedInFirstAtStandstillWithoutThrottleStalls) {
  const VehicleDef def = shipped("passenger_car");
  ASSERT_TRUE(def.transmission.manual());
  Drive d(def);
  DriverInput in = on(1);
  in.clutch = 1.0;
  d.run(in, 1.0);
  ASSERT_EQ(d.signal("engine/running"), 1.0);
  EXPECT_NEAR(d.signal("engine/rpm"), def.engine.idle_rpm, 50.0);
  in.clutch = 0.0;
  d.run(in, 2.0);
  EXPECT_EQ(d.signal("engine/running"), 0.0);
  EXPECT_EQ(d.signal("engine/stalled"), 1.0);
  EXPECT_LT(d.signal("engine/rpm"), def.engine.stall_rpm);
  EXPECT_LT(d.x() - (-150.0), 1.0) << "a stall, not a drive-off";
}

TEST(Clutch, WithThrottleAndASlowReleaseTheCarMovesOff) {
  const VehicleDef def = shipped("passenger_car");
  Drive d(def);
  DriverInput in = on(1);
  in.clutch = 1.0;
  d.run(in, 1.0);
  in.throttle = 0.3;
  double min_rpm = 1e9;
  for (int k = 0; k <= 30; ++k) {  // pedal from 1 to 0 over 3 s
    in.clutch = 1.0 - k / 30.0;
    d.run(in, 0.1);
    min_rpm = std::min(min_rpm, d.signal("engine/rpm"));
  }
  d.run(in, 2.0);
  EXPECT_EQ(d.signal("engine/running"), 1.0);
  EXPECT_GT(min_rpm, def.engine.stall_rpm);
  EXPECT_GT(d.signal("vehicle/speed"), 2.0);
  EXPECT_EQ(d.signal("driveline/clutch_locked"), 1.0);
  // Locked in first: the engine turns at the wheels' speed times the overall ratio.
  const double ratio = def.transmission.forward_ratios[0] * def.transmission.final_drive_ratio;
  const double wheel_omega = 0.5 * (d.signal("wheel/0/omega") + d.signal("wheel/1/omega"));
  EXPECT_NEAR(d.signal("engine/rpm"), wheel_omega * ratio * 60.0 / (2.0 * M_PI), 20.0);
}

// From off: the ignition alone does not start it; the starter spins it past the firing speed and
// it runs on at idle when the starter is let go.
TEST(EngineStart, StarterStartsTheEngineFromOff) {
  const VehicleDef def = shipped("truck_6x6");
  Drive d(def);
  DriverInput off = on(0);
  off.buttons = 0;
  d.run(off, 6.0);
  ASSERT_EQ(d.signal("engine/running"), 0.0);
  EXPECT_LT(d.signal("engine/rpm"), 50.0);
  EXPECT_EQ(d.signal("engine/stalled"), 0.0) << "switched off, not stalled";
  DriverInput key = on(0);
  d.run(key, 1.0);
  EXPECT_EQ(d.signal("engine/running"), 0.0) << "the ignition alone does not crank it";
  DriverInput crank = key;
  crank.set(CabButton::starter, true);
  double cranked = 0.0;
  for (int k = 0; k < 300 && d.signal("engine/running") == 0.0; ++k) {
    d.run(crank, 0.01);
    cranked += 0.01;
  }
  EXPECT_EQ(d.signal("engine/running"), 1.0);
  EXPECT_LT(cranked, 2.0);
  d.run(key, 3.0);
  EXPECT_EQ(d.signal("engine/running"), 1.0);
  EXPECT_NEAR(d.signal("engine/rpm"), def.engine.idle_rpm, 60.0);
}

TEST(Faults, EngineFailureKillsTheEngineAndBlocksTheStarter) {
  const VehicleDef def = shipped("light_utility_4x4");
  Drive d(def);
  DriverInput in = on(0);
  d.run(in, 1.0);
  ASSERT_EQ(d.signal("engine/running"), 1.0);
  d.set("fault/engine_failure", 1.0);
  d.run(in, 0.05);
  EXPECT_EQ(d.signal("engine/running"), 0.0);
  d.run(in, 5.0);
  in.set(CabButton::starter, true);
  d.run(in, 3.0);
  EXPECT_EQ(d.signal("engine/running"), 0.0) << "no restart while the fault is set";
  d.set("fault/engine_failure", 0.0);
  d.run(in, 2.0);
  EXPECT_EQ(d.signal("engine/running"), 1.0) << "cleared: the starter starts it again";
  EXPECT_FALSE(d.vehicle().failed());
}

// Held on the brakes at full throttle in drive, the converter stalls (turbine at rest) and gives
// the same turbine torque in either range: the wheel torque is then exactly the low range ratio
// times the high range one.
TEST(TransferCase, LowRangeMultipliesTheWheelTorqueByItsRatio) {
  const VehicleDef def = shipped("light_utility_4x4");
  double torque[2] = {0, 0};
  for (int low = 0; low < 2; ++low) {
    Drive d(def);
    DriverInput in = on(1);
    in.brake = 1.0;
    in.set(CabButton::handbrake, true);
    in.set(CabButton::low_range, low == 1);
    in.throttle = 1.0;
    d.run(in, 3.0);
    torque[low] = d.signal("driveline/wheel_torque_nm");
    EXPECT_EQ(d.signal("driveline/low_range"), low);
    EXPECT_LT(std::fabs(d.signal("vehicle/speed")), 0.05);
  }
  ASSERT_GT(torque[0], 1000.0);
  EXPECT_NEAR(torque[1] / torque[0], def.transmission.transfer_low_ratio / def.transmission.transfer_high_ratio, 0.02);
}

// The manual truck at full throttle in first, clutch let up over 2 s: the engine runs up to its
// governed speed, and in low range the wheels turn slower by the low range ratio at that speed.
TEST(TransferCase, LowRangeLowersTheManualTrucksSpeedInFirstByItsRatio) {
  const VehicleDef def = shipped("truck_6x6");
  ASSERT_TRUE(def.transmission.manual());
  double speed[2] = {0, 0};
  for (int low = 0; low < 2; ++low) {
    Drive d(def);
    DriverInput in = on(1);
    in.clutch = 1.0;
    in.set(CabButton::low_range, low == 1);
    d.run(in, 1.0);
    in.throttle = 1.0;
    for (int k = 0; k <= 40; ++k) {
      in.clutch = std::max(0.0, 0.85 - k / 40.0);
      d.run(in, 0.05);
    }
    d.run(in, 8.0);
    EXPECT_EQ(d.signal("engine/running"), 1.0);
    EXPECT_NEAR(d.signal("engine/rpm"), def.engine.max_rpm, 100.0) << "at the governor";
    speed[low] = d.signal("vehicle/speed");
  }
  EXPECT_NEAR(speed[0] / speed[1], def.transmission.transfer_low_ratio / def.transmission.transfer_high_ratio, 0.08);
}

TEST(Faults, ThrottleStuckDrivesTheVehicleWithTheFootOff) {
  const VehicleDef def = shipped("light_utility_4x4");
  double speed[2] = {0, 0}, rpm[2] = {0, 0};
  for (int stuck = 0; stuck < 2; ++stuck) {
    Drive d(def);
    if (stuck) d.set("fault/throttle_stuck", 0.5);
    d.run(on(1), 5.0);
    speed[stuck] = d.signal("vehicle/speed");
    rpm[stuck] = d.signal("engine/rpm");
  }
  EXPECT_GT(speed[1], speed[0] + 3.0) << "idle creep " << speed[0] << " m/s, stuck throttle " << speed[1];
  EXPECT_GT(rpm[1], rpm[0] + 300.0);
}

TEST(Faults, BrakeFadeLengthensTheStop) {
  const VehicleDef def = shipped("light_utility_4x4");
  double distance[2] = {0, 0};
  for (int fade = 0; fade < 2; ++fade) {
    auto ground = make_ground(0.0, false);
    GameManager gm;
    terrain::declare_surface_signals(gm.signals(), ground->surfaces());
    auto& physics = gm.add_game_actor<PhysicsWorld>(*ground);
    StartPose start;
    start.x_m = -190.0;
    start.speed_mps = 15.0;
    auto& car = gm.add_game_actor<Vehicle>(def, physics, gm.signals(), start);
    if (fade) {
      ASSERT_EQ(gm.signals().try_set(gm.signals().resolve("fault/brake_fade"), 0.5), "");
    }
    DriverInput in = on(0);
    in.brake = 0.25;  // well below the friction limit: the brake torque sets the deceleration
    for (int k = 0; k < 3000 && car.speed_mps() > 0.05; ++k) {
      car.set_input(in);
      gm.step_external();
    }
    distance[fade] = gm.signals().value(gm.signals().resolve("vehicle/x")) - start.x_m;
  }
  EXPECT_GT(distance[1], 1.6 * distance[0]);
  EXPECT_LT(distance[1], 2.4 * distance[0]);
}

// The console and exercises write the faults through the signal table: out-of-range values are
// refused and leave the fault as it was.
TEST(Faults, FaultSignalsAreWritableWithinTheirRangesOnly) {
  const VehicleDef def = shipped("passenger_car");
  auto ground = make_ground(0.0, false);
  GameManager gm;
  terrain::declare_surface_signals(gm.signals(), ground->surfaces());
  auto& physics = gm.add_game_actor<PhysicsWorld>(*ground);
  gm.add_game_actor<Vehicle>(def, physics, gm.signals(), StartPose{});
  SignalTable& s = gm.signals();
  for (const char* name : {"fault/engine_failure", "fault/throttle_stuck", "fault/brake_fade"}) {
    const SignalId id = s.resolve(name);
    EXPECT_EQ(s.info(id).access, SignalAccess::writable) << name;
    EXPECT_FALSE(s.info(id).description.empty()) << name;
    EXPECT_EQ(s.value(id), 0.0) << name;
    EXPECT_NE(s.try_set(id, 1.5), "") << name;
    EXPECT_NE(s.try_set(id, -0.1), "") << name;
    EXPECT_NE(s.try_set(id, NAN), "") << name;
    EXPECT_EQ(s.value(id), 0.0) << name;
    EXPECT_EQ(s.try_set(id, 1.0), "") << name;
  }
}

namespace {
std::string shipped_text(const std::string& name) {
  return read_toml_file(resolve_content_path("content/vehicles/" + name + ".toml")).text;
}
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at == std::string::npos) throw std::runtime_error("test setup: '" + from + "' not in the file");
  return text.replace(at, from.size(), to);
}
int line_of(const std::string& text, const std::string& what) {
  const auto at = text.find(what);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}
}  // namespace

TEST(BadDrivelineFiles, AreRefusedWithFileLineKeyAndRange) {
  struct Case {
    std::string vehicle, from, to, key, message;
  };
  const std::vector<Case> cases = {
      {"light_utility_4x4", "torque_bias_ratio = 3.0", "torque_bias_ratio = 0.5", "torque_bias_ratio", "range"},
      {"light_utility_4x4", "kind = \"limited_slip\"", "kind = \"welded\"", "kind", "limited_slip"},
      {"light_utility_4x4", "torque_bias_ratio = 3.0", "torque_bias_ratio = nan", "torque_bias_ratio", "finite"},
      {"light_utility_4x4", "front_torque_fraction = 0.5", "front_torque_fraction = 1.5", "front_torque_fraction", "range"},
      {"light_utility_4x4", "kind = \"automatic\"", "kind = \"automatic\"\nclutch_max_torque_nm = 900.0",
       "clutch_max_torque_nm", "manual"},
      {"light_utility_4x4", "lockable = true", "lockable = true\nlocking_coefficient = 0.3", "locking_coefficient",
       "limited_slip"},
      {"truck_6x6", "clutch_max_torque_nm = 2200.0", "clutch_max_torque_nm = 600.0", "clutch_max_torque_nm", "peak torque"},
      {"truck_6x6", "clutch_max_torque_nm = 2200.0", "", "clutch_max_torque_nm", "missing"},
      {"truck_6x6", "front_axles = 1", "front_axles = 3", "front_axles", "2"},
      {"truck_6x6", "transfer_low_ratio = 2.0", "transfer_low_ratio = 0.5", "transfer_low_ratio", "low range"},
      {"truck_6x6", "forward_ratios = [6.75,", "forward_ratios = [0.0,", "forward_ratios", "range"},
      {"truck_6x6", "idle_rpm = 700.0", "idle_rpm = 700.0\nfiring_rpm = 900.0", "firing_rpm", "range"},
      {"truck_6x6", "[driveline.inter_axle_differential]\nkind = \"open\"",
       "[driveline.inter_axle_differential]\nkind = \"open\"\nslip_torque = 3.0", "slip_torque", ""},
      {"passenger_car", "[axle.differential]\nkind = \"open\"\n",
       "[axle.differential]\nkind = \"open\"\n[driveline.inter_axle_differential]\nkind = \"open\"\n",
       "inter_axle_differential", "fewer than 3"},
      {"passenger_car", "handbrake = true\n", "handbrake = true\n[axle.differential]\nkind = \"locked\"\n", "differential",
       "driven"},
  };
  for (const Case& c : cases) {
    const std::string text = replaced(shipped_text(c.vehicle), c.from, c.to);
    const std::string file = resolve_content_path("content/vehicles/" + c.vehicle + ".toml").string();
    try {
      load_vehicle_def(parse_toml_text(text, file));
      ADD_FAILURE() << c.vehicle << ": '" << c.to << "' was accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.file(), file);
      EXPECT_NE(what.find(c.key), std::string::npos) << what;
      EXPECT_NE(what.find(c.message), std::string::npos) << what;
      if (!c.to.empty() && c.to.find(c.key) != std::string::npos) {
        EXPECT_EQ(e.line(), line_of(text, c.to.substr(c.to.find(c.key)))) << what;
      } else {
        EXPECT_GT(e.line(), 0) << what;
      }
    }
  }
}

TEST(Lamps, IndicatorFlashesAtOneAndAHalfHertzFromSwitchOn) {
  Drive d(shipped("light_utility_4x4"));
  DriverInput in = on(0);
  d.run(in, 0.5);
  EXPECT_EQ(d.signal("lamp/indicator_left"), 0.0);
  in.set(CabButton::indicator_left, true);
  int lit = 0, rising = 0;
  bool before = false;
  for (int k = 0; k < 200; ++k) {  // two seconds, three whole periods of 2/3 s
    d.run(in, 0.01);
    const bool now = d.signal("lamp/indicator_left") != 0.0;
    if (k == 0) {
      EXPECT_TRUE(now) << "a flasher starts lit";
    }
    lit += now ? 1 : 0;
    rising += now && !before ? 1 : 0;
    before = now;
    EXPECT_EQ(d.signal("lamp/indicator_right"), 0.0);
  }
  EXPECT_EQ(rising, 3);
  EXPECT_NEAR(lit, 100, 2) << "lit half of each period";
  in.set(CabButton::indicator_left, false);
  d.run(in, 0.01);
  EXPECT_EQ(d.signal("lamp/indicator_left"), 0.0) << "off with the switch";
}

TEST(Lamps, HazardSidesFlashTogether) {
  IndicatorFlasher f;
  f.update(true, false, 0.0);
  for (double t : {0.1, 0.2, 0.35, 0.5, 0.9}) {
    const auto l = f.update(true, true, t);  // the right joins the running relay in phase
    EXPECT_EQ(l.left, l.right) << t;
    EXPECT_EQ(l.left, std::fmod(t, 1.0 / 1.5) < 1.0 / 3.0) << t;
  }
}
