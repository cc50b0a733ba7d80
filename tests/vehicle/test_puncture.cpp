// The puncture fault (fault/puncture_wheel): a flat tyre rolls lower and harder and grips less
// sideways, so with the steering held straight the vehicle pulls towards the flat side.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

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
using cabsim::test::flat_ground;

struct StraightRun {
  double heading_change_rad = 0.0;
  double lateral_offset_m = 0.0;
  double roll_rad = 0.0;  // positive: right side down
  double speed_mps = 0.0;
};

// 8 s straight at 15 m/s on the 4x4, steering wheel held at centre, throttle holding the speed;
// the tyre of `punctured` goes flat after 1 s.
StraightRun drive_straight(int punctured) {
  const VehicleDef def = load_vehicle_def(read_toml_file(resolve_content_path("content/vehicles/light_utility_4x4.toml")));
  auto ground = flat_ground();
  GameManager manager{ClockDef{}};
  terrain::declare_surface_signals(manager.signals(), ground->surfaces());
  auto& physics = manager.add_game_actor<PhysicsWorld>(*ground);
  auto& vehicle = manager.add_game_actor<Vehicle>(def, physics, manager.signals(), StartPose{.x_m = -600.0, .speed_mps = 15.0});
  SignalTable& s = manager.signals();
  const SignalId fault = s.resolve("fault/puncture_wheel"), yaw = s.resolve("vehicle/yaw"), y = s.resolve("vehicle/y"),
                 roll = s.resolve("vehicle/roll");
  DriverInput in;
  double yaw0 = 0.0, y0 = 0.0;
  for (int step = 0; step < 800; ++step) {
    if (step == 100) {
      EXPECT_EQ(s.try_set(fault, punctured), "");
      yaw0 = s.value(yaw);
      y0 = s.value(y);
    }
    in.steer = 0.0;
    in.throttle = std::clamp(0.3 + 0.5 * (15.0 - vehicle.speed_mps()), 0.0, 1.0);
    vehicle.set_input(in);
    manager.step_external();
  }
  EXPECT_TRUE(vehicle.failure().empty()) << vehicle.failure();
  return {s.value(yaw) - yaw0, s.value(y) - y0, s.value(roll), vehicle.speed_mps()};
}

}  // namespace

TEST(Puncture, TheVehiclePullsTowardsTheFlatTyre) {
  const StraightRun intact = drive_straight(-1);
  const StraightRun left = drive_straight(0);   // front left
  const StraightRun right = drive_straight(3);  // rear right
  // Intact it runs nearly straight (the tyres' ply steer and conicity drift it a little); the
  // flat pulls it round by a clear angle towards its own side.
  EXPECT_LT(std::fabs(intact.heading_change_rad), 0.02);
  EXPECT_GT(left.heading_change_rad - intact.heading_change_rad, 0.03)
      << left.heading_change_rad << " vs " << intact.heading_change_rad;
  EXPECT_GT(left.lateral_offset_m - intact.lateral_offset_m, 0.5) << left.lateral_offset_m << " vs " << intact.lateral_offset_m;
  EXPECT_LT(right.heading_change_rad - intact.heading_change_rad, -0.03)
      << right.heading_change_rad << " vs " << intact.heading_change_rad;
  EXPECT_LT(right.lateral_offset_m - intact.lateral_offset_m, -0.5) << right.lateral_offset_m;
  // The flat side sits lower (roll about x: positive lifts the left side).
  EXPECT_LT(left.roll_rad, intact.roll_rad - 0.005) << left.roll_rad << " vs " << intact.roll_rad;
  EXPECT_GT(right.roll_rad, intact.roll_rad + 0.005) << right.roll_rad;
  EXPECT_GT(left.speed_mps, 13.0);  // the speed held: the pull is not a stop
}

TEST(Puncture, TheWheelIndexIsRangeChecked) {
  const VehicleDef def = load_vehicle_def(read_toml_file(resolve_content_path("content/vehicles/light_utility_4x4.toml")));
  auto ground = flat_ground();
  GameManager manager{ClockDef{}};
  terrain::declare_surface_signals(manager.signals(), ground->surfaces());
  auto& physics = manager.add_game_actor<PhysicsWorld>(*ground);
  manager.add_game_actor<Vehicle>(def, physics, manager.signals(), StartPose{});
  SignalTable& s = manager.signals();
  const SignalId fault = s.resolve("fault/puncture_wheel");
  EXPECT_EQ(s.value(fault), -1.0);
  EXPECT_NE(s.try_set(fault, 4.0), "");  // 4 wheels: 0..3
  EXPECT_NE(s.try_set(fault, -2.0), "");
  EXPECT_EQ(s.try_set(fault, 3.0), "");
}
