#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "import_test_util.hpp"
#include "sim/terrain/import_rdf.hpp"
#include "sim/terrain/static_surface.hpp"
#include "sim/terrain/terrain.hpp"

using namespace cabsim::terrain;
using import_test::expect_refused;
using import_test::write_text;

namespace {
const std::string kPlateau = std::string(CABSIM_SAMPLE_DATA) + "/roads/Plateau_Road.rdf";

double height(const StaticSurface& s, double x, double y) {
  SurfaceHit h;
  EXPECT_TRUE(s.height_at(x, y, h)) << x << ", " << y;
  return h.z;
}

const char* kMeshMm = R"(! a two-element 3D road in millimetres, turned 90 degrees
[UNITS]
LENGTH = 'mm'
FORCE = 'newton'
ANGLE = 'radian'
MASS = 'kg'
TIME = 'sec'
[MODEL]
METHOD = '3D'
[PARAMETERS]
OFFSET = 100      $ lifts the road 0.1 m
ROTATION_ANGLE_XY_PLANE = 1.5707963267948966
MU = 0.5
[NODES]
NUMBER_OF_NODES = 4
{ node x_value y_value z_value }
1 0 0 0
2 10000 0 1000
3 10000 4000 1000
4 0 4000 0
[ELEMENTS]
NUMBER_OF_ELEMENTS = 2
{ node_1 node_2 node_3 mu }
1 2 3 0.8
1 3 4 1.2
)";
}  // namespace

TEST(ImportRdf, LoadsTheReal2DPlateauProfile) {
  RdfOptions o;
  o.width_2d_m = 8.0;
  SurfaceMesh m;
  const double seconds = import_test::seconds_of([&] { m = load_rdf(kPlateau, o); });
  std::printf("[ figure ] load Plateau_Road.rdf: %.6f s, %zu triangles\n", seconds, m.triangles.size());
  EXPECT_EQ(m.vertices.size(), 2u * 46u) << "46 (XZ_DATA) rows, a left and a right point each";
  EXPECT_EQ(m.triangles.size(), 2u * 45u);
  const StaticSurface s(m);
  EXPECT_DOUBLE_EQ(s.min_corner()[0], -10000.0);
  EXPECT_DOUBLE_EQ(s.max_corner()[0], 10000.0);
  EXPECT_DOUBLE_EQ(s.min_corner()[1], -4.0);
  EXPECT_NEAR(height(s, 110.0, 0.0), 4.9, 1e-12) << "the plateau";
  EXPECT_NEAR(height(s, 57.5, 3.0), 0.766, 1e-12);
  EXPECT_NEAR(height(s, 59.25, -2.0), 0.5 * (0.766 + 1.058), 1e-12) << "linear between rows";
  EXPECT_NEAR(height(s, -500.0, 0.0), 0.0, 1e-12);
  SurfaceHit h;
  EXPECT_FALSE(s.height_at(110.0, 4.5, h)) << "outside the 8 m strip";
  for (float mu : m.triangle_friction) EXPECT_FLOAT_EQ(mu, 1.0f) << "MU = 1.0";
}

TEST(ImportRdf, Loads3DMeshInMillimetresWithMuPerElement) {
  const auto file = write_text("mesh_mm.rdf", kMeshMm);
  const SurfaceMesh m = load_rdf(file);
  ASSERT_EQ(m.triangles.size(), 2u);
  EXPECT_FLOAT_EQ(m.triangle_friction[0], 0.4f) << "element mu 0.8 times MU 0.5";
  EXPECT_FLOAT_EQ(m.triangle_friction[1], 0.6f);
  const StaticSurface s(m);
  // Turned 90 degrees: the road's x (10 m, rising 1 m) now runs along world y, its y along -x.
  EXPECT_NEAR(s.max_corner()[1], 10.0, 1e-9);
  EXPECT_NEAR(s.min_corner()[0], -4.0, 1e-9);
  EXPECT_NEAR(height(s, -2.0, 5.0), 0.5 + 0.1, 1e-9);
  EXPECT_NEAR(height(s, -1.0, 10.0), 1.1, 1e-9);
}

TEST(ImportRdf, ImportedRoadIsTheTerrainsHighestSurface) {
  const SurfaceTable table = SurfaceTable::load_file(std::string(CABSIM_SOURCE_DIR) + "/content/surfaces.toml");
  HeightmapDef def;
  def.cell_m = 10.0;
  def.origin_x_m = -500.0;
  def.origin_y_m = -500.0;
  Terrain terrain(Heightmap(101, 101, std::vector<float>(101 * 101, -1.0f), def), table, *table.find("grass"));
  RdfOptions o;
  o.width_2d_m = 8.0;
  terrain.add_static_surface(std::make_shared<StaticSurface>(load_rdf(kPlateau, o)));
  EXPECT_NEAR(terrain.height(110.0, 0.0), 4.9, 1e-12);
  EXPECT_NEAR(terrain.height(110.0, 100.0), -1.0, 1e-6) << "off the road: the height map";
  EXPECT_EQ(terrain.surface(110.0, 0.0), *table.find("asphalt_dry"));
  EXPECT_EQ(terrain.surface(110.0, 100.0), *table.find("grass"));
  double n[3];
  terrain.normal(57.0, 0.0, n);
  EXPECT_LT(n[0], -0.05) << "the ramp rises towards +x";
  const double from[3] = {110.0, 0.0, 10.0}, to[3] = {110.0, 0.0, -10.0};
  RayHit hit;
  ASSERT_TRUE(terrain.raycast(from, to, hit));
  EXPECT_NEAR(hit.point[2], 4.9, 1e-9);
  EXPECT_EQ(hit.surface, *table.find("asphalt_dry"));
  EXPECT_DOUBLE_EQ(hit.friction_factor, 1.0);
  const double from2[3] = {110.0, 100.0, 10.0}, to2[3] = {110.0, 100.0, -10.0};
  ASSERT_TRUE(terrain.raycast(from2, to2, hit));
  EXPECT_NEAR(hit.point[2], -1.0, 1e-6);
  EXPECT_EQ(hit.surface, *table.find("grass"));
}

TEST(ImportRdf, MalformedFilesAreRefusedWithFileAndLine) {
  std::string text = kMeshMm;
  const auto variant = [&](const std::string& name, const std::string& from, const std::string& to) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    return write_text(name, t);
  };
  auto f = variant("units.rdf", "LENGTH = 'mm'", "LENGTH = 'furlong'");
  expect_refused([&] { load_rdf(f); }, f, 3, "unknown LENGTH unit 'furlong'");
  f = variant("count.rdf", "NUMBER_OF_NODES = 4", "NUMBER_OF_NODES = 5");
  expect_refused([&] { load_rdf(f); }, f, 15, "NUMBER_OF_NODES = 5 but the table has 4 rows");
  f = variant("number.rdf", "2 10000 0 1000", "2 10000 0 1e0x0");
  expect_refused([&] { load_rdf(f); }, f, 18, "bad number \"1e0x0\"");
  f = variant("node.rdf", "1 3 4 1.2", "1 3 7 1.2");
  expect_refused([&] { load_rdf(f); }, f, 25, "names node 7");
  f = variant("method.rdf", "METHOD = '3D'", "METHOD = '4D'");
  expect_refused([&] { load_rdf(f); }, f, 9, "METHOD '4D' is not supported");
  f = write_text("truncated.rdf", text.substr(0, text.find("1 3 4 1.2")));
  expect_refused([&] { load_rdf(f); }, f, 22, "NUMBER_OF_ELEMENTS = 2 but the table has 1 rows");
  const std::string plateau = import_test::read_bytes(kPlateau);
  f = write_text("short_row.rdf", plateau.substr(0, plateau.find("   110.000   4.900")) + "   110.000   4.900\n");
  expect_refused([&] { load_rdf(f); }, f, 0, "(XZ_DATA) row needs 3 numbers");
}

// fuzz_rdf found a terminal escape in an [UNITS] key reaching the unknown-key message raw.
TEST(ImportRdf, KeysFromTheFileAreEscapedInMessages) {
  std::string text = kMeshMm;
  text.replace(text.find("TIME ="), 6, "TI\x1bME =");
  const auto f = write_text("escape.rdf", text);
  expect_refused([&] { load_rdf(f); }, f, 7, "unknown key TI\\x1bME in [UNITS]");
}
