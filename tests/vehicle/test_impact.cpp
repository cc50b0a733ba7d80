#include <gtest/gtest.h>

#include <btBulletDynamicsCommon.h>

#include "sim/core/game_manager.hpp"
#include "sim/core/paths.hpp"
#include "sim/terrain/terrain.hpp"
#include "sim/vehicle/physics_world.hpp"
#include "sim/vehicle/vehicle.hpp"

using namespace cabsim;

// Driving the body into a post shows up in vehicle/impact_impulse_ns (sound's impacts read it);
// rolling on the road does not.
TEST(VehicleImpact, HittingAPostGivesAnImpulseAndRollingDoesNot) {
  const auto terrain_doc = read_toml_file(resolve_content_path("content/terrains/training_ground.toml"));
  terrain::Terrain ground(terrain::load_terrain_def(terrain_doc),
                          terrain::SurfaceTable::load_file(resolve_content_path("content/surfaces.toml")));
  GameManager gm;
  terrain::declare_surface_signals(gm.signals(), ground.surfaces());
  auto& physics = gm.add_game_actor<vehicle::PhysicsWorld>(ground);
  const auto def = vehicle::load_vehicle_def(read_toml_file(resolve_content_path("content/vehicles/light_utility_4x4.toml")));
  vehicle::StartPose start;
  start.x_m = -100.0;
  start.y_m = -80.0;
  start.speed_mps = 6.0;
  auto& car = gm.add_game_actor<vehicle::Vehicle>(def, physics, gm.signals(), start);
  // A fixed post 12 m ahead on the road, 0.3 m square, 2 m tall.
  btBoxShape post_shape(btVector3(0.15f, 0.15f, 1.0f));
  btTransform at;
  at.setIdentity();
  at.setOrigin(btVector3(-88.0f, -80.0f, static_cast<btScalar>(ground.height(-88.0, -80.0) + 1.0)));
  btDefaultMotionState post_motion(at);
  btRigidBody post(btRigidBody::btRigidBodyConstructionInfo(0.0f, &post_motion, &post_shape));
  physics.world().addRigidBody(&post);

  const SignalId impact = gm.signals().resolve("vehicle/impact_impulse_ns");
  double before = 0.0, peak = 0.0;
  for (int step = 0; step < 300; ++step) {
    DriverInput in;
    in.throttle = 0.2;
    car.set_input(in);
    gm.step_external();
    const double x = gm.signals().value(gm.signals().resolve("vehicle/x"));
    if (x < -93.0) before = std::max(before, gm.signals().value(impact));
    peak = std::max(peak, gm.signals().value(impact));
  }
  physics.world().removeRigidBody(&post);
  EXPECT_EQ(before, 0.0) << "no contact while rolling on the road";
  // A 2.4 t vehicle at ~6 m/s stopped by a post: several kN s within 10 ms.
  EXPECT_GT(peak, 1000.0);
}
