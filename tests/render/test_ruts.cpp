// The ruts drawn: pressing a rut into a flat deformable ground changes the rendered frame where
// the rut is, and nowhere else.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "render/channel_renderer.hpp"
#include "render/views.hpp"
#include "sim/terrain/deformation.hpp"
#include "tests/render/render_fixtures.hpp"

using namespace cabsim;
using namespace cabsim::render;
using Eigen::Vector3d;

namespace {
constexpr double kPi = 3.14159265358979323846;

terrain::Heightmap flat_roam_ground() { return fixtures::flat_ground(257); }  // drawn from the ROAM mesh

struct PixelBox {
  int c0, r0, c1, r1;
  bool contains(int c, int r) const { return c >= c0 && c <= c1 && r >= r0 && r <= r1; }
};

// The image box of a world box on the ground (z = 0) seen by the camera, plus margin_px.
PixelBox project_box(const Eigen::Isometry3d& world_from_camera, const CameraView& v, double x0, double y0, double x1,
                     double y1, int margin_px) {
  const double f = 0.5 * v.height / std::tan(v.vertical_fov_deg * kPi / 360.0);
  PixelBox b{v.width, v.height, -1, -1};
  for (double x : {x0, x1})
    for (double y : {y0, y1}) {
      const Vector3d p = world_from_camera.inverse() * Vector3d(x, y, 0.0);  // x forward, y left, z up
      const int c = static_cast<int>(std::floor(0.5 * v.width - f * p.y() / p.x()));
      const int r = static_cast<int>(std::floor(0.5 * v.height - f * p.z() / p.x()));
      b = {std::min(b.c0, c - margin_px), std::min(b.r0, r - margin_px), std::max(b.c1, c + margin_px), std::max(b.r1, r + margin_px)};
    }
  return b;
}

terrain::Heightmap flat_grid_ground() {  // 201 x 201 samples: not 2^n + 1, drawn as a grid
  terrain::HeightmapDef def;
  def.cell_m = 2.0;
  def.origin_x_m = -200.0;
  def.origin_y_m = -200.0;
  return terrain::Heightmap(201, 201, std::vector<float>(201 * 201, 0.0f), def);
}

int brightness(const std::uint8_t* p) { return p[0] + p[1] + p[2]; }

void expect_rut_drawn_in_its_region_only(const terrain::Heightmap& ground, bool roam, const std::string& tag) {
  CameraView view;
  view.width = 320;
  view.height = 240;
  view.vertical_fov_deg = 50.0;
  // Looking down at (10, 0) from 4 m up and 3 m to the south.
  const Eigen::Isometry3d camera = look_at(Vector3d(10.0, -3.0, 4.0), Vector3d(10.0, 0.0, 0.0));
  ChannelRenderer renderer(view);
  renderer.set_terrain(ground);
  EXPECT_EQ(renderer.terrain_from_roam(), roam);
  terrain::DeformationLayer layer(terrain::DeformationSettings{}, [](double, double) { return true; });
  renderer.set_deformation(&layer);
  VehicleBody hidden;
  hidden.visible = false;  // the wheels that pressed it are not what is tested
  renderer.set_vehicle_body(hidden);
  const Eigen::Isometry3d body = world_from_vehicle(Pose{10.0, 0.0, 0.5, 0, 0, 0});

  renderer.render_camera(camera, body);
  const ChannelImage before = renderer.images()[0];
  EXPECT_EQ(renderer.rut_triangles(), 0u);

  // A 1 m long, 0.3 m wide rut along x, 6 cm deep, at (10, 0); its berms 0.15 m each side.
  terrain::WheelPatch patch;
  patch.x = 10.0;
  patch.y = 0.0;
  patch.length_m = 1.0;
  patch.width_m = 0.3;
  patch.depth_m = 0.06;
  ASSERT_GT(layer.press(patch, 1.0).cells, 0u);
  ASSERT_LT(layer.delta(10.0, 0.0), -0.05);
  renderer.render_camera(camera, body);
  const ChannelImage& after = renderer.images()[0];
  EXPECT_GT(renderer.rut_triangles(), 0u);
  const std::filesystem::path out = std::filesystem::path(testing::TempDir()) / "cabsim_render_test";
  std::filesystem::create_directories(out);
  write_png(out / ("rut_before_" + tag + ".png"), before);
  write_png(out / ("rut_after_" + tag + ".png"), after);

  // Inside the rut's floor: most pixels clearly darker. Outside the rut, berms and the mesh's
  // ring (2 cells) with a few pixels of margin: the same image.
  const PixelBox floor = project_box(camera, view, 9.7, -0.08, 10.3, 0.08, -1);
  const PixelBox around = project_box(camera, view, 9.4, -0.45, 10.6, 0.45, 3);
  ASSERT_LT(floor.c0, floor.c1);
  ASSERT_LT(floor.r0, floor.r1);
  int floor_pixels = 0, floor_darker = 0, outside_changed = 0;
  for (int r = 0; r < view.height; ++r)
    for (int c = 0; c < view.width; ++c) {
      const int d = brightness(after.pixel(c, r)) - brightness(before.pixel(c, r));
      if (floor.contains(c, r)) {
        ++floor_pixels;
        floor_darker += d < -20;
      } else if (!around.contains(c, r)) {
        outside_changed += std::abs(d) > 3;
      }
    }
  EXPECT_GT(floor_darker, floor_pixels * 8 / 10) << "of " << floor_pixels;
  EXPECT_EQ(outside_changed, 0);
}
}  // namespace

TEST(Ruts, PressedRutChangesTheFrameInTheRutRegionOnly) { expect_rut_drawn_in_its_region_only(flat_roam_ground(), true, "roam"); }
TEST(Ruts, AlsoOverTheGridMesh) { expect_rut_drawn_in_its_region_only(flat_grid_ground(), false, "grid"); }
