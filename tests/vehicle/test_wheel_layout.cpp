// One source for where the wheels are and how big their tyres: the vehicle's physics starts its
// suspension from the layout, and the layout carries the tyre file's own size (not the simple
// tyre's defaults), which the soil, the drawing and the sound take from it.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "sim/core/config.hpp"
#include "sim/core/game_manager.hpp"
#include "sim/core/paths.hpp"
#include "sim/terrain/terrain.hpp"
#include "sim/vehicle/physics_world.hpp"
#include "sim/vehicle/vehicle.hpp"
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
