#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "import_test_util.hpp"
#include "sim/terrain/import_crg.hpp"
#include "sim/terrain/static_surface.hpp"

using namespace cabsim::terrain;
using import_test::expect_refused;
using import_test::write_text;

namespace {
const std::string kRoads = std::string(CABSIM_SAMPLE_DATA) + "/roads/";
const std::string kHandmade = kRoads + "handmade_curved_banked_sloped.crg";
const std::string kHorstwalde = kRoads + "Horstwalde.crg";
const std::string kDetrended = kRoads + "detrended_rms_course_2in.crg";
}  // namespace

TEST(ImportCrg, HandmadeCurvedBankedSlopedTextRoad) {
  const CrgRoad road = load_crg(kHandmade);
  EXPECT_EQ(road.data_format, "LRFI");
  EXPECT_EQ(road.nu, 23) << "u 0 .. 22 by 1";
  ASSERT_EQ(road.nv(), 7);
  const double v[7] = {-1.5, -1.25, -1.0, 0.0, 1.0, 1.25, 1.5};
  for (int j = 0; j < 7; ++j) EXPECT_DOUBLE_EQ(road.v_m[static_cast<std::size_t>(j)], v[j]);
  EXPECT_EQ(road.missing_filled, 3) << "three *missing* values in the file";
  // Record 2 (u = 2): phi, banking, slope 0.011; section at v = 1 is 0.0111111. The reference
  // line rose by slope 0 over (0, 1) and 0.011 over (1, 2).
  EXPECT_NEAR(road.height_uv(2.0, 1.0), 0.0111111 + 0.011 + 0.011 * 1.0, 1e-6);
  EXPECT_NEAR(road.height_uv(0.0, 0.0), 0.0, 1e-12);
  double x = 0, y = 0;
  road.world_xy(2.0, 0.0, x, y);
  EXPECT_NEAR(x, 1.0 + std::cos(0.011), 1e-6);
  EXPECT_NEAR(y, std::sin(0.011), 1e-6);
  EXPECT_NEAR(road.phi_rad.back(), 0.0, 1e-12) << "REFERENCE_LINE_END_PHI = 0.0";
  // A missing value (record 11, v = -1.5) is filled from its neighbour across v.
  EXPECT_NEAR(road.grid_m[11 * 7 + 0], road.grid_m[11 * 7 + 1], 1e-7);

  // As a static surface: the mesh reproduces the road at its samples and between them.
  const auto s = load_static_surface(kHandmade);
  EXPECT_EQ(s->mesh().triangles.size(), 2u * 22u * 6u);
  for (double u : {0.0, 3.0, 7.5, 11.25, 21.9})
    for (double vv : {-1.4, -0.5, 0.0, 0.7, 1.3}) {
      road.world_xy(u, vv, x, y);
      SurfaceHit h;
      ASSERT_TRUE(s->height_at(x, y, h)) << u << " " << vv;
      EXPECT_NEAR(h.z, road.height_uv(u, vv), 0.006) << u << " " << vv;  // triangles vs bilinear
    }
}

TEST(ImportCrg, HorstwaldeBinaryRoad) {
  CrgRoad road;
  const double seconds = import_test::seconds_of([&] { road = load_crg(kHorstwalde); });
  EXPECT_EQ(road.data_format, "KRBI");
  EXPECT_EQ(road.nu, 2503) << "0 .. 250.2 m by 0.1 m";
  ASSERT_EQ(road.nv(), 45) << "-2.2 .. 2.2 m by 0.1 m";
  EXPECT_EQ(road.missing_filled, 0);
  EXPECT_NEAR(road.x_m.back(), 250.2, 1e-9) << "reference_line_end_x";
  EXPECT_NEAR(road.y_m.back(), 0.0, 1e-12) << "reference_line_end_y";
  // Record 1000 (u = 100 m), read from the big-endian floats.
  EXPECT_NEAR(road.height_uv(100.0, -2.2), 0.35499998927116394, 1e-7);
  EXPECT_NEAR(road.height_uv(100.0, 0.0), 0.39500001072883606, 1e-7);
  EXPECT_NEAR(road.height_uv(100.0, 2.2), 0.4000000059604645, 1e-7);
  std::shared_ptr<const StaticSurface> s;
  const double mesh_seconds = import_test::seconds_of([&] { s = std::make_shared<StaticSurface>(crg_mesh(road)); });
  std::printf("[ figure ] load Horstwalde.crg: %.3f s parse, %.3f s mesh + index, %zu triangles\n", seconds, mesh_seconds,
              s->mesh().triangles.size());
  EXPECT_EQ(s->mesh().triangles.size(), 2u * 2502u * 44u);
  SurfaceHit h;
  ASSERT_TRUE(s->height_at(100.0, 0.0, h));
  EXPECT_NEAR(h.z, 0.395, 1e-6);
  EXPECT_NEAR(s->max_corner()[2], 1.7999999523162842, 1e-7) << "the twist track's highest point";

  // Query cost (a figure, not an assertion): wheel-like vertical rays and height queries.
  constexpr int kQueries = 200000;
  int hits = 0;
  const double height_s = import_test::seconds_of([&] {
    for (int q = 0; q < kQueries; ++q) hits += s->height_at(0.1 + 250.0 * q / kQueries, -2.1 + 4.2 * ((q * 7919) % 1000) / 1000.0, h);
  });
  EXPECT_EQ(hits, kQueries);
  const double ray_s = import_test::seconds_of([&] {
    for (int q = 0; q < kQueries; ++q) {
      const double x = 0.1 + 250.0 * q / kQueries, y = -2.1 + 4.2 * ((q * 7919) % 1000) / 1000.0;
      const double from[3] = {x, y, 3.0}, to[3] = {x + 0.05, y, -1.0};
      SurfaceRayHit r;
      hits -= s->raycast(from, to, r);
    }
  });
  EXPECT_EQ(hits, 0);
  std::printf("[ figure ] Horstwalde mesh (%d x %d grid cells of %.3f m): height query %.0f ns, 4 m ray %.0f ns\n",
              s->grid_columns(), s->grid_rows(), s->cell_m(), 1e9 * height_s / kQueries, 1e9 * ray_s / kQueries);
}

TEST(ImportCrg, DetrendedCourseBinaryRoad) {
  CrgRoad road;
  const double seconds = import_test::seconds_of([&] { road = load_crg(kDetrended); });
  std::printf("[ figure ] load detrended_rms_course_2in.crg: %.3f s\n", seconds);
  EXPECT_EQ(road.nu, 10096) << "0 .. 504.75 m by 0.05 m";
  ASSERT_EQ(road.nv(), 3) << "-3 .. 3 m by 3 m";
  EXPECT_NEAR(road.x_m.back(), 504.75, 1e-9);
  EXPECT_NEAR(road.height_uv(150.0, 1.0), -0.06504838913679123, 1e-7) << "record 3000";
}

TEST(ImportCrg, MalformedFilesAreRefusedWithFileAndLine) {
  const std::string text = import_test::read_bytes(kHandmade);
  const auto variant = [&](const std::string& name, const std::string& from, const std::string& to) {
    std::string t = text;
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    t.replace(at, from.size(), to);
    return write_text(name, t);
  };
  auto f = variant("count.crg", "REFERENCE_LINE_END_U     = 22.0", "REFERENCE_LINE_END_U     = 23.0");
  expect_refused([&] { load_crg(f); }, f, 0, "the header needs 240 (24 u samples x 10 channels): truncated or wrong count");
  f = variant("number.crg", " 0.0220000 0.0220000 0.0220000 0.0000000", " 0.0220000 0.02x0000 0.0220000 0.0000000");
  expect_refused([&] { load_crg(f); }, f, 58, "bad number \"0.02x0000\"");
  f = variant("format.crg", "#:LRFI", "#:LXYZ");
  expect_refused([&] { load_crg(f); }, f, 38, "data format LXYZ is not supported");
  f = variant("key.crg", "REFERENCE_LINE_INCREMENT = 1.0", "REFERENCE_LINE_INCREMENTS = 1.0");
  expect_refused([&] { load_crg(f); }, f, 33, "unknown $ROAD_CRG key reference_line_increments");
  f = variant("unit.crg", "D:long section at v =  0.000,m", "D:long section at v =  0.000,mm");
  expect_refused([&] { load_crg(f); }, f, 46, "unit 'mm'; allowed: m");
  f = write_text("text_truncated.crg", text.substr(0, text.size() / 2 + 300));
  expect_refused([&] { load_crg(f); }, f, 0, "truncated or wrong count");
  const std::string bin = import_test::read_bytes(kHorstwalde);
  f = write_text("binary_truncated.crg", bin.substr(0, bin.size() - 4000));
  expect_refused([&] { load_crg(f); }, f, 0, "binary data holds 111640 values, the header needs 112635");
  f = write_text("header_truncated.crg", bin.substr(0, 1000));
  expect_refused([&] { load_crg(f); }, f, 0, "file ends before the data section");
}
