// The terrain query sees the ruts: a wheel pressing the training ground's mud field lowers the
// height, tilts the normal at the rut's edge and is what a wheel ray hits; on the road nothing moves.
#include <gtest/gtest.h>

#include <limits>

#include "sim/core/paths.hpp"
#include "sim/terrain/terrain.hpp"

using namespace cabsim;
using namespace cabsim::terrain;

namespace {
std::unique_ptr<Terrain> training_ground() {
  return std::make_unique<Terrain>(load_terrain_def(read_toml_file(resolve_content_path("content/terrains/training_ground.toml"))),
                                   SurfaceTable::load_file(resolve_content_path("content/surfaces.toml")));
}

// Presses a 30 x 30 cm patch 8 cm deep for 0.5 s at 1 kHz (long enough at the layer's rate limit).
void press_for_half_a_second(Terrain& t, double x, double y) {
  WheelPatch patch;
  patch.x = x;
  patch.y = y;
  patch.depth_m = 0.08;
  for (int k = 0; k < 500; ++k) t.deformation()->press(patch, 0.001);
}
}  // namespace

TEST(TerrainRuts, HeightNormalAndRaysFollowTheRutOnMudOnly) {
  auto t = training_ground();
  ASSERT_NE(t->deformation(), nullptr) << "the training ground has deformable mud";
  const double mud_x = 0.0, mud_y = -20.0, road_x = 0.0, road_y = -80.0;
  ASSERT_TRUE(t->surfaces().at(t->surface(mud_x, mud_y)).deformable);
  ASSERT_FALSE(t->surfaces().at(t->surface(road_x, road_y)).deformable);
  const double mud_before = t->height(mud_x, mud_y), road_before = t->height(road_x, road_y);

  press_for_half_a_second(*t, mud_x, mud_y);
  press_for_half_a_second(*t, road_x, road_y);

  // The rut's bottom is the patch's depth below the undisturbed surface; the road is untouched.
  EXPECT_NEAR(t->height(mud_x, mud_y), mud_before - 0.08, 0.005);
  EXPECT_DOUBLE_EQ(t->height(road_x, road_y), road_before);

  // A wheel ray straight down into the rut ends on its bottom.
  const double from[3] = {mud_x, mud_y, mud_before + 1.0}, to[3] = {mud_x, mud_y, mud_before - 1.0};
  RayHit hit{};
  ASSERT_TRUE(t->raycast(from, to, hit));
  EXPECT_NEAR(hit.point[2], mud_before - 0.08, 0.005);

  // At the rut's side wall (patch half width 0.15 m) the normal leans towards the rut's middle.
  double n[3];
  t->normal(mud_x + 0.15, mud_y, n);
  EXPECT_LT(n[0], -0.1) << "normal x " << n[0];
  double flat[3];
  t->normal(mud_x + 3.0, mud_y, flat);
  EXPECT_NEAR(flat[0], 0.0, 0.05);
}

// Regression (issue 22): a diverged body's NaN wheel ray indexed the height map out of bounds
// (SIGSEGV in raycast_height_map). A non-finite ray hits nothing; a finite one still hits.
TEST(TerrainRuts, ANonFiniteRayHitsNothing) {
  auto t = training_ground();
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const double ground = t->height(0.0, -80.0);
  for (const double bad : {nan, inf, -inf}) {
    for (int k = 0; k < 6; ++k) {
      double from[3] = {0.0, -80.0, ground + 1.0}, to[3] = {0.0, -80.0, ground - 1.0};
      (k < 3 ? from[k] : to[k - 3]) = bad;
      RayHit hit{};
      EXPECT_FALSE(t->raycast(from, to, hit)) << "coordinate " << k << " = " << bad;
    }
  }
  const double from[3] = {0.0, -80.0, ground + 1.0}, to[3] = {0.0, -80.0, ground - 1.0};
  RayHit hit{};
  EXPECT_TRUE(t->raycast(from, to, hit));
}
