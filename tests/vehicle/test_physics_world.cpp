// Imported static surfaces are solid for bodies, not only for the wheel rays: a box dropped on
// the real Adams road of tests/data rests on the road's surface, not on the ground below it.
#include <gtest/gtest.h>

#include <btBulletDynamicsCommon.h>

#include "sim/core/paths.hpp"
#include "sim/terrain/static_surface.hpp"
#include "sim/vehicle/physics_world.hpp"

using namespace cabsim;

namespace {

// A flat ground `below_m` under the road's lowest point, covering the road with margin.
std::unique_ptr<terrain::Terrain> ground_under(const terrain::StaticSurface& road, double below_m) {
  terrain::HeightmapDef grid;
  grid.cell_m = 5.0;
  grid.origin_x_m = road.min_corner()[0] - 50.0;
  grid.origin_y_m = road.min_corner()[1] - 50.0;
  const int columns = static_cast<int>((road.max_corner()[0] - road.min_corner()[0] + 100.0) / grid.cell_m) + 2;
  const int rows = static_cast<int>((road.max_corner()[1] - road.min_corner()[1] + 100.0) / grid.cell_m) + 2;
  std::vector<float> heights(static_cast<std::size_t>(columns) * rows, static_cast<float>(road.min_corner()[2] - below_m));
  auto surfaces = terrain::SurfaceTable::load_file(resolve_content_path("content/surfaces.toml"));
  const int grass = surfaces.index_of("grass");
  return std::make_unique<terrain::Terrain>(terrain::Heightmap(columns, rows, std::move(heights), grid),
                                            std::move(surfaces), grass);
}

// Drops a 1 m cube from 2 m above (x, y) for 3 s; returns where its centre settles.
double settle_box(vehicle::PhysicsWorld& physics, double x, double y, double start_z) {
  btBoxShape shape(btVector3(0.5f, 0.5f, 0.5f));
  btTransform start;
  start.setIdentity();
  start.setOrigin(btVector3(static_cast<btScalar>(x), static_cast<btScalar>(y), static_cast<btScalar>(start_z)));
  btDefaultMotionState motion(start);
  btVector3 inertia;
  shape.calculateLocalInertia(100.0f, inertia);
  btRigidBody box(btRigidBody::btRigidBodyConstructionInfo(100.0f, &motion, &shape, inertia));
  physics.world().addRigidBody(&box);
  TickContext ctx;
  ctx.dt_s = 0.001;
  for (int k = 0; k < 3000; ++k) physics.advance(ctx);
  const double z = static_cast<double>(box.getWorldTransform().getOrigin().z());
  physics.world().removeRigidBody(&box);
  return z;
}

}  // namespace

TEST(PhysicsWorld, BodiesRestOnImportedRoadNotOnTheGroundBelow) {
  const auto road = terrain::load_static_surface(std::filesystem::path(CABSIM_SAMPLE_DATA) / "roads/Plateau_Road.rdf");
  auto terrain = ground_under(*road, 3.0);
  const double x = 0.5 * (road->min_corner()[0] + road->max_corner()[0]);
  const double y = 0.5 * (road->min_corner()[1] + road->max_corner()[1]);
  terrain::SurfaceHit hit;
  ASSERT_TRUE(road->height_at(x, y, hit)) << "the middle of the road's box should be on the road";
  const double road_z = hit.z;

  {  // Without the road in the terrain, the box falls through to the ground.
    vehicle::PhysicsWorld physics(*terrain);
    EXPECT_NEAR(settle_box(physics, x, y, road_z + 2.0), terrain->heightmap().height(x, y) + 0.5, 0.05);
  }
  terrain->add_static_surface(road);
  vehicle::PhysicsWorld physics(*terrain);
  EXPECT_NEAR(terrain->height(x, y), road_z, 1e-9);
  EXPECT_NEAR(settle_box(physics, x, y, road_z + 2.0), road_z + 0.5, 0.05);
}
