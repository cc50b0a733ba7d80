#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "import_test_util.hpp"
#include "sim/core/config.hpp"
#include "sim/terrain/import_rdf.hpp"
#include "sim/terrain/road_tool.hpp"
#include "sim/terrain/static_surface.hpp"
#include "sim/terrain/terrain.hpp"

using namespace cabsim::terrain;
using import_test::expect_refused;
using import_test::write_text;

namespace {

// A surveyed-looking axis: a left-hand bend of 60 m radius over a quarter circle, climbing
// 3 %, banked 4 % into the bend (right edge higher: negative cross-slope), 7 m wide.
constexpr double kRadius = 60.0, kGrade = 0.03, kCross = -4.0, kWidth = 7.0;
constexpr int kPoints = 31;

std::string axis_csv() {
  std::ostringstream csv;
  csv << "# test axis: quarter circle, radius 60 m\nx_m,y_m,z_m,cross_slope_pct,width_m\n";
  for (int i = 0; i < kPoints; ++i) {
    const double a = (M_PI / 2) * i / (kPoints - 1);
    char row[160];
    std::snprintf(row, sizeof row, "%.6f,%.6f,%.6f,%.1f,%.1f\n", kRadius * std::sin(a), kRadius * (1 - std::cos(a)),
                  kGrade * kRadius * a, kCross, kWidth);
    csv << row;
  }
  return csv.str();
}

}  // namespace

TEST(RoadTool, RdfRoundTripKeepsTheAxisHeights) {
  const auto csv = write_text("axis.csv", axis_csv());
  const auto axis = load_road_axis_csv(csv);
  ASSERT_EQ(axis.size(), static_cast<std::size_t>(kPoints));
  const SurfaceMesh mesh = road_mesh(axis, {}, csv.string());
  EXPECT_EQ(mesh.vertices.size(), 3u * kPoints);
  EXPECT_EQ(mesh.triangles.size(), 4u * (kPoints - 1));
  const auto rdf = import_test::temp_path("road.rdf");
  write_rdf_3d(rdf, mesh, "test");
  const StaticSurface back(load_rdf(rdf));
  EXPECT_EQ(back.mesh().triangles.size(), mesh.triangles.size());
  for (const RoadAxisPoint& p : axis) {
    SurfaceHit h;
    ASSERT_TRUE(back.height_at(p.x_m, p.y_m, h)) << p.line;
    EXPECT_NEAR(h.z, p.z_m, 2e-6) << "axis height at line " << p.line;
  }
  // Across the road the cross-slope shows: 3 m left of a survey point.
  const RoadAxisPoint& a = axis[10];
  const double ang = (M_PI / 2) * 10 / (kPoints - 1);
  const double nx = -std::sin(ang), ny = std::cos(ang);  // left of the heading (cos, sin)
  SurfaceHit h;
  ASSERT_TRUE(back.height_at(a.x_m + 3.0 * nx, a.y_m + 3.0 * ny, h));
  EXPECT_NEAR(h.z, a.z_m + 3.0 * kCross / 100.0, 1e-3) << "3 m left of the axis";
  for (float mu : back.mesh().triangle_friction) EXPECT_FLOAT_EQ(mu, 1.0f);
}

TEST(RoadTool, TerrainPatchLoadsAsATerrain) {
  const auto csv = write_text("axis_patch.csv", axis_csv());
  const auto axis = load_road_axis_csv(csv);
  const StaticSurface road(road_mesh(axis, {}, csv.string()));
  RoadPatchOptions o;
  o.cell_m = 0.25;
  const RoadPatchFiles f = write_road_patch(road, import_test::temp_path("patch"), o, "asphalt_dry");
  const cabsim::TomlDocument doc = cabsim::read_toml_file(f.toml);
  const TerrainDef def = load_terrain_def(doc);
  const SurfaceTable table = SurfaceTable::load_file(std::string(CABSIM_SOURCE_DIR) + "/content/surfaces.toml");
  const Terrain terrain(def, table);
  EXPECT_EQ(terrain.heightmap().columns(), f.columns);
  // Heights agree to the 16-bit step and the cell's linear interpolation of a planar road.
  const double step = def.grid.height_scale_m / 65535.0;
  for (const RoadAxisPoint& p : axis) {
    EXPECT_NEAR(terrain.height(p.x_m, p.y_m), p.z_m, 2 * step + 0.01) << "axis point at line " << p.line;
    // At the road's two ends the nearest sample may lie just beyond the last cross-section.
    if (&p != &axis.front() && &p != &axis.back()) {
      EXPECT_EQ(terrain.surface(p.x_m, p.y_m), *table.find("asphalt_dry"));
    }
  }
  EXPECT_EQ(terrain.surface(f.origin_x_m + 0.5, f.origin_y_m + f.rows * o.cell_m - 1.0), *table.find("grass"))
      << "inside the bend, off the road";
}

TEST(RoadTool, MalformedAxisFilesAreRefusedWithFileAndLine) {
  auto f = write_text("bad_number.csv", "x_m,y_m,z_m,cross_slope_pct,width_m\n0,0,0,2,7\n10,0,1.o,2,7\n");
  expect_refused([&] { load_road_axis_csv(f); }, f, 3, "z_m '1.o' is not a finite number");
  f = write_text("bad_column.csv", "# c\nx_m,y_m,z_m,superelevation,width_m\n");
  expect_refused([&] { load_road_axis_csv(f); }, f, 2, "unknown column \"superelevation\"");
  f = write_text("one_point.csv", "s_m,z_m,cross_slope_pct,width_m\n0,0,2,7\n");
  expect_refused([&] { load_road_axis_csv(f); }, f, 0, "at least two points");
  f = write_text("fields.csv", "s_m,z_m,cross_slope_pct,width_m\n0,0,2,7\n5,0,2\n");
  expect_refused([&] { load_road_axis_csv(f); }, f, 3, "row has 3 fields, the header 4");
  f = write_text("range.csv", "s_m,z_m,cross_slope_pct,width_m\n0,0,2,7\n5,0,80,7\n");
  expect_refused([&] { load_road_axis_csv(f); }, f, 3, "cross_slope_pct = 80 is out of range");
  f = write_text("backwards.csv", "s_m,z_m,cross_slope_pct,width_m\n0,0,2,7\n-5,0,2,7\n");
  expect_refused([&] { load_road_axis_csv(f); }, f, 3, "s_m must increase");
}
