// One source for where the wheels are and how big their tyres: the vehicle's physics starts its
// suspension from the layout, and the layout carries the tyre file's own size (not the simple
// tyre's defaults), which the soil, the drawing and the sound take from it.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "sim/core/config.hpp"
#include "sim/core/error.hpp"
#include "sim/core/game_manager.hpp"
#include "sim/core/input_file.hpp"
#include "sim/core/paths.hpp"
#include "sim/terrain/terrain.hpp"
#include "sim/vehicle/physics_world.hpp"
#include "sim/vehicle/vehicle.hpp"
#include "sim/vehicle/vehicle_analysis.hpp"
#include "tests/support/flat_ground.hpp"

using namespace cabsim;
using namespace cabsim::vehicle;

namespace {
struct Built {
  std::unique_ptr<terrain::Terrain> ground = test::flat_ground("grass", 21, 10.0);
  GameManager gm;
  Vehicle* car = nullptr;
  explicit Built(const char* file) {
    terrain::declare_surface_signals(gm.signals(), ground->surfaces());
    auto& physics = gm.add_game_actor<PhysicsWorld>(*ground);
    car = &gm.add_game_actor<Vehicle>(load_vehicle_def(read_toml_file(resolve_content_path(file))), physics,
                                      gm.signals(), StartPose{});
  }
};
}  // namespace

TEST(WheelLayout, CarriesTheTyreFilesOwnSize) {
  struct Case {
    const char* vehicle;
    double radius_m, width_m;  // the .tir's [DIMENSION] UNLOADED_RADIUS and WIDTH
  };
  for (const Case& c : {Case{"content/vehicles/light_utility_4x4.toml", 0.4699, 0.3175},   // HMMWV_Pac02Tire.tir
                        Case{"content/vehicles/truck_6x6.toml", 0.4987, 0.3350}}) {      // 335/65 R22.5
    Built b(c.vehicle);
    const std::vector<WheelPlace>& layout = b.car->layout();
    ASSERT_EQ(layout.size(), static_cast<std::size_t>(b.car->def().wheel_count())) << c.vehicle;
    for (const WheelPlace& w : layout) {
      EXPECT_DOUBLE_EQ(w.radius_m, c.radius_m) << c.vehicle;
      EXPECT_DOUBLE_EQ(w.width_m, c.width_m) << c.vehicle << ": the soil's contact width is the tyre's";
    }
  }
}

TEST(WheelLayout, ThePhysicsStartsWhereTheLayoutPutsTheWheels) {
  Built b("content/vehicles/truck_6x6.toml");
  const VehicleDef& def = b.car->def();
  const std::vector<WheelPlace>& layout = b.car->layout();
  for (std::size_t i = 0; i < layout.size(); ++i) {
    const AxleDef& axle = def.axles[i / 2];
    EXPECT_DOUBLE_EQ(layout[i].hardpoint_m[0], axle.x_m);
    EXPECT_DOUBLE_EQ(layout[i].hardpoint_m[1], (i % 2 ? -0.5 : 0.5) * axle.track_m) << "wheel " << i;
    EXPECT_EQ(b.car->wheels()[i].compression_m, layout[i].ride_compression_m) << "wheel " << i;
    EXPECT_DOUBLE_EQ(layout[i].centre_m[2],
                     axle.hardpoint_z_m - axle.suspension.rest_length_m + layout[i].ride_compression_m);
  }
}

namespace {
// The 6x6 truck with its front axle on a tyre of its own (the HMMWV's 37x12.5 R16.5 beside the
// rears' 335/65 R22.5), as a mixed military truck; named beside the shipped file so that its
// relative tyre paths resolve.
VehicleDef mixed_truck(const std::string& front_tyre_table) {
  const std::string file = resolve_content_path("content/vehicles/truck_6x6.toml").string();
  std::string text = read_input_file(file, 1 << 20, "vehicle file");
  const std::size_t second_axle = text.find("[[axle]]", text.find("[[axle]]") + 1);
  text.insert(second_axle, front_tyre_table + "\n");
  return load_vehicle_def(parse_toml_text(text, file.substr(0, file.size() - 5) + "_mixed.toml"));
}
const char* kHmmwvFront = "[axle.tyre]\ntir_file = \"../tyres/HMMWV_Pac02Tire.tir\"\nwheel_inertia_kgm2 = 5.0\n";
}  // namespace

TEST(WheelLayout, AnAxleMayRunOnItsOwnTyre) {
  const VehicleDef def = mixed_truck(kHmmwvFront);
  ASSERT_TRUE(def.axles[0].tyre.has_value());
  EXPECT_FALSE(def.axles[1].tyre.has_value());
  EXPECT_DOUBLE_EQ(def.axle_tyre(0).wheel_inertia_kgm2, 5.0);
  EXPECT_DOUBLE_EQ(def.axle_tyre(2).wheel_inertia_kgm2, def.tyre.wheel_inertia_kgm2);
  const AxleTyres tyres(def);
  EXPECT_FALSE(tyres.uniform());
  EXPECT_EQ(&tyres.of_axle(1), &tyres.of_axle(2)) << "axles on the vehicle's tyre share one model";
  const std::vector<WheelPlace> layout = wheel_layout(def, tyres);
  for (std::size_t i = 0; i < layout.size(); ++i) {
    const bool front = i < 2;
    EXPECT_DOUBLE_EQ(layout[i].radius_m, front ? 0.4699 : 0.4987) << "wheel " << i;
    EXPECT_DOUBLE_EQ(layout[i].width_m, front ? 0.3175 : 0.3350) << "wheel " << i;
  }
  // The static loads see each axle's own radius: still the whole weight, no pitch moment.
  const std::vector<double> loads = static_axle_loads(def, tyres);
  double sum = 0.0, moment = 0.0;
  for (std::size_t a = 0; a < loads.size(); ++a) {
    sum += loads[a];
    moment += loads[a] * def.axles[a].x_m;
  }
  EXPECT_NEAR(sum, def.chassis.mass_kg * 9.81, 1e-6 * sum);
  EXPECT_NEAR(moment, 0.0, 1e-6 * sum);
  EXPECT_DOUBLE_EQ(driven_wheel_radius_m(def, tyres), 0.4699) << "all three axles of the 6x6 are driven";
  VehicleDef rear_drive = def;
  rear_drive.axles[0].driven = false;
  EXPECT_DOUBLE_EQ(driven_wheel_radius_m(rear_drive, AxleTyres(rear_drive)), 0.4987);
}

TEST(WheelLayout, EachWheelRollsOnItsOwnTyresRadius) {
  // Coasting in neutral at 10 m/s for 2 s: every wheel rolls, so omega R is the speed for each
  // axle's own R. A vehicle that used one radius for all would spin the front wheels 6 % wrong.
  std::unique_ptr<terrain::Terrain> ground = test::flat_ground("asphalt_dry", 41, 20.0);
  GameManager gm;
  terrain::declare_surface_signals(gm.signals(), ground->surfaces());
  auto& physics = gm.add_game_actor<PhysicsWorld>(*ground);
  Vehicle& car = gm.add_game_actor<Vehicle>(mixed_truck(kHmmwvFront), physics, gm.signals(),
                                            StartPose{.x_m = -150.0, .speed_mps = 10.0});
  DriverInput coast;
  coast.gear = 0;
  for (int k = 0; k < 200; ++k) {
    car.set_input(coast);
    gm.step_external();
  }
  const double v = car.speed_mps();
  ASSERT_GT(v, 8.0);
  for (std::size_t i = 0; i < car.wheels().size(); ++i) {
    const double radius = car.tyres().of_wheel(static_cast<int>(i)).unloaded_radius_m();
    EXPECT_NEAR(car.wheels()[i].omega * radius, v, 0.01 * v) << "wheel " << i;
  }
}

TEST(WheelLayout, AnAxlesTyreIsCheckedLikeTheVehicles) {
  try {
    mixed_truck("[axle.tyre]\nradius_m = 9.0\n");
    FAIL() << "a 9 m tyre loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("radius_m"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("truck_6x6_mixed.toml"), std::string::npos) << e.what();
  }
}
