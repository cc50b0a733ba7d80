#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstdio>

#include "import_test_util.hpp"
#include "sim/terrain/import_vrml.hpp"
#include "sim/terrain/static_surface.hpp"

using namespace cabsim::terrain;
using import_test::expect_refused;
using import_test::write_text;

namespace {

const std::string kMars = std::string(CABSIM_SAMPLE_DATA) + "/vrml/terrain_full_80k.wrl.gz";

// Counted from the file itself: 96 IndexedFaceSets holding 59616 Coordinate points and 84231
// three-index faces; the points the faces use span these bounds (the file's z is up).
constexpr std::size_t kMarsPoints = 59616, kMarsTriangles = 84231;
constexpr double kMin[3] = {-14.4652, -14.7246, -3.19709}, kMax[3] = {14.877, 14.6266, -0.004624};

}  // namespace

TEST(ImportVrml, LoadsTheRealMarsPathfinderTerrainGzipped) {
  StaticSurfaceOptions o;
  o.vrml_up_axis = "z";  // this exporter writes z-up
  std::shared_ptr<const StaticSurface> s;
  const double seconds = import_test::seconds_of([&] { s = load_static_surface(kMars, o); });
  std::printf("[ figure ] load terrain_full_80k.wrl.gz: %.3f s, %zu vertices, %zu triangles\n", seconds,
              s->mesh().vertices.size(), s->mesh().triangles.size());
  EXPECT_EQ(s->mesh().vertices.size(), kMarsPoints);
  EXPECT_EQ(s->mesh().triangles.size(), kMarsTriangles);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(s->min_corner()[k], kMin[k], 1e-9) << k;
    EXPECT_NEAR(s->max_corner()[k], kMax[k], 1e-9) << k;
  }
  // The first face of the file is points 23, 24, 0 of the first set; its centroid lies on it
  // unless another patch lies above, and a ray from above lands at the queried height.
  const std::array<double, 3> p0{-0.768804, 1.56084, -1.39204}, p23{-0.751938, 1.52439, -1.38521}, p24{-0.733441, 1.54143, -1.39473};
  const double cx = (p0[0] + p23[0] + p24[0]) / 3, cy = (p0[1] + p23[1] + p24[1]) / 3, cz = (p0[2] + p23[2] + p24[2]) / 3;
  SurfaceHit h;
  ASSERT_TRUE(s->height_at(cx, cy, h));
  EXPECT_GE(h.z, cz - 1e-9);
  EXPECT_LT(h.z, cz + 0.05);
  EXPECT_GT(h.normal[2], 0.5) << "ground, not a wall";
  const double from[3] = {cx, cy, 10.0}, to[3] = {cx, cy, -10.0};
  SurfaceRayHit r;
  ASSERT_TRUE(s->raycast(from, to, r));
  EXPECT_NEAR(r.point[2], h.z, 1e-9);
  EXPECT_FALSE(s->height_at(20.0, 0.0, h)) << "outside the terrain";
}

TEST(ImportVrml, SpecificationYUpBecomesZUp) {
  // VRML (x, y, z) -> world (x, -z, y): the same file read as the specification says.
  const auto s = load_static_surface(kMars);
  EXPECT_NEAR(s->min_corner()[0], kMin[0], 1e-9);
  EXPECT_NEAR(s->min_corner()[1], -kMax[2], 1e-9);
  EXPECT_NEAR(s->max_corner()[1], -kMin[2], 1e-9);
  EXPECT_NEAR(s->min_corner()[2], kMin[1], 1e-9);
  EXPECT_NEAR(s->max_corner()[2], kMax[1], 1e-9);
}

const char* kGrid = R"(#VRML V2.0 utf8
# a 3 x 2 elevation grid, moved and stretched by its Transform
DEF T Transform {
  translation 10 0 5
  scale 2 1 1
  children [
    Shape { geometry ElevationGrid {
      xDimension 3 zDimension 2 xSpacing 1 zSpacing 2
      height [ 0 1 2, 3 4 5 ]
    } }
  ]
}
ROUTE T.translation TO T.translation
)";

TEST(ImportVrml, ElevationGridInsideTransformPlainAndGzip) {
  const auto plain = write_text("grid.wrl", kGrid);
  const auto gz = import_test::temp_path("grid.wrl.gz");
  gzFile out = gzopen(gz.string().c_str(), "wb");
  gzputs(out, kGrid);
  gzclose(out);
  for (const auto& file : {plain, gz}) {
    const auto s = load_static_surface(file);
    ASSERT_EQ(s->mesh().vertices.size(), 6u);
    ASSERT_EQ(s->mesh().triangles.size(), 4u);
    // Local (i, h, 2j) -> scaled (2i, h, 2j) -> moved (2i+10, h, 2j+5) -> world (x, -z, h).
    SurfaceHit h;
    ASSERT_TRUE(s->height_at(12.0, -5.0, h));
    EXPECT_NEAR(h.z, 1.0, 1e-12);
    ASSERT_TRUE(s->height_at(14.0, -7.0, h));
    EXPECT_NEAR(h.z, 5.0, 1e-12);
    ASSERT_TRUE(s->height_at(11.0, -5.0, h));
    EXPECT_NEAR(h.z, 0.5, 1e-12);
    EXPECT_NEAR(s->min_corner()[0], 10.0, 1e-12);
    EXPECT_NEAR(s->max_corner()[0], 14.0, 1e-12);
    EXPECT_NEAR(s->min_corner()[1], -7.0, 1e-12);
  }
}

TEST(ImportVrml, IndexedFaceSetPolygonsAreTriangulated) {
  const auto file = write_text("faces.wrl", R"(#VRML V2.0 utf8
Group { children [
  Shape { geometry DEF F IndexedFaceSet {
    coord Coordinate { point [ 0 0 0, 4 0 0, 4 0 -4, 0 0 -4, 2 1 -6 ] }
    coordIndex [ 0 1 2 3 -1, 3 2 4 ]
  } }
  Transform { translation 0 1 0 children Shape { geometry USE F } }
] }
)");
  VrmlOptions o;
  const SurfaceMesh m = load_vrml(file, o);
  EXPECT_EQ(m.vertices.size(), 10u);
  EXPECT_EQ(m.triangles.size(), 6u) << "a quad gives 2, a triangle 1, twice (USE)";
  const StaticSurface s(m);
  SurfaceHit h;
  ASSERT_TRUE(s.height_at(1.0, 1.0, h));
  EXPECT_NEAR(h.z, 1.0, 1e-12) << "the raised copy is the highest";
}

TEST(ImportVrml, MalformedFilesAreRefusedWithFileAndLine) {
  const std::string head = "#VRML V2.0 utf8\nShape { geometry ElevationGrid {\n";
  auto f = write_text("truncated.wrl", head + "xDimension 2 zDimension 2\nheight [ 0 1 2\n");
  expect_refused([&] { load_vrml(f); }, f, 5, "truncated?): list opened at line 4 is not closed");
  f = write_text("count.wrl", head + "xDimension 3 zDimension 2\nheight [ 0 1 2 3 4 ]\n} }\n");
  expect_refused([&] { load_vrml(f); }, f, 4, "height has 5 values, xDimension*zDimension = 6");
  f = write_text("number.wrl", head + "xDimension 2 zDimension 2\n\nheight [ 0 1 2.5.1 3 ]\n} }\n");
  expect_refused([&] { load_vrml(f); }, f, 5, "bad number \"2.5.1\"");
  f = write_text("index.wrl", "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet {\ncoord Coordinate { point [ 0 0 0 1 0 0 0 0 1 ] }\n"
                              "coordIndex [ 0 1 3 -1 ] } }\n");
  expect_refused([&] { load_vrml(f); }, f, 4, "coordIndex 3 is out of range 0 .. 2");
  f = write_text("v1.wrl", "#VRML V1.0 ascii\nSeparator { }\n");
  expect_refused([&] { load_vrml(f); }, f, 1, "not a VRML 2.0 file");
  f = write_text("use.wrl", "#VRML V2.0 utf8\nShape { geometry USE G }\n");
  expect_refused([&] { load_vrml(f); }, f, 2, "USE G before any DEF G");
  const auto gz = import_test::temp_path("cut.wrl.gz");
  const std::string bytes = import_test::read_bytes(kMars);
  std::ofstream(gz, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  expect_refused([&] { load_vrml(gz); }, gz, 0, "");
}

namespace {
// Every triangle, no index: the reference the grid walk must agree with.
double brute_force_ray(const SurfaceMesh& m, const double from[3], const double to[3]) {
  double best = 2.0;
  const double d[3] = {to[0] - from[0], to[1] - from[1], to[2] - from[2]};
  for (const auto& t : m.triangles) {
    const auto &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
    // Solve from + s d = a + u (b - a) + v (c - a) by Cramer's rule.
    const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double r[3] = {from[0] - a[0], from[1] - a[1], from[2] - a[2]};
    const auto det3 = [](const double x[3], const double y[3], const double z[3]) {
      return x[0] * (y[1] * z[2] - y[2] * z[1]) - y[0] * (x[1] * z[2] - x[2] * z[1]) + z[0] * (x[1] * y[2] - x[2] * y[1]);
    };
    const double md[3] = {-d[0], -d[1], -d[2]};
    const double det = det3(e1, e2, md);
    if (std::abs(det) < 1e-18) continue;
    const double u = det3(r, e2, md) / det, v = det3(e1, r, md) / det, s = det3(e1, e2, r) / det;
    if (u >= 0 && v >= 0 && u + v <= 1 && s >= 0 && s <= 1) best = std::min(best, s);
  }
  return best;
}
}  // namespace

TEST(ImportVrml, GridRaycastAgreesWithEveryTriangleOnSlantedRays) {
  StaticSurfaceOptions o;
  o.vrml_up_axis = "z";
  const auto s = load_static_surface(kMars, o);
  int hits = 0;
  for (int i = 0; i < 60; ++i) {
    // Long slanted rays across many grid cells, from above the terrain to below it.
    const double a = 0.7 * i, b = 1.3 * i + 0.5;
    const double from[3] = {12.0 * std::cos(a), 12.0 * std::sin(a), 1.0}, to[3] = {9.0 * std::cos(b), 9.0 * std::sin(b), -4.0};
    SurfaceRayHit hit;
    const double expected = brute_force_ray(s->mesh(), from, to);
    const bool found = s->raycast(from, to, hit);
    ASSERT_EQ(found, expected <= 1.0) << "ray " << i;
    if (!found) continue;
    ++hits;
    EXPECT_NEAR(hit.fraction, expected, 1e-9) << "ray " << i;
  }
  EXPECT_GT(hits, 40) << "most rays cross the terrain";
}

TEST(ImportVrml, NonConvexPolygonIsEarClipped) {
  // An L-shaped hexagon in the ground plane (VRML y = 0), world x, y = VRML x, -z: the L is
  // [0,4]x[0,2] + [0,2]x[2,4]. A fan from corner 0, world (4, 2), would also cover part of the
  // notch (2,4)x(2,4); ear clipping must leave the notch open.
  const auto file = write_text("ell.wrl", R"(#VRML V2.0 utf8
Shape { geometry IndexedFaceSet { convex FALSE
  coord Coordinate { point [ 4 0 -2, 4 0 0, 0 0 0, 0 0 -4, 2 0 -4, 2 0 -2 ] }
  coordIndex [ 0 1 2 3 4 5 -1 ] } }
)");
  const StaticSurface s(load_vrml(file));
  EXPECT_EQ(s.mesh().triangles.size(), 4u);
  SurfaceHit h;
  EXPECT_TRUE(s.height_at(1.0, 1.0, h));   // world (x, -z): VRML (1, -1), in the L
  EXPECT_TRUE(s.height_at(3.0, 1.0, h));   // VRML (3, -1), in the L
  EXPECT_TRUE(s.height_at(1.0, 3.0, h));   // VRML (1, -3), in the L
  EXPECT_FALSE(s.height_at(3.0, 3.0, h));  // the notch
  EXPECT_FALSE(s.height_at(2.5, 2.2, h));  // the notch, under the fan's triangle (4,2) (0,0) (0,4)
}

TEST(ImportVrml, TransformRotationTurnsAboutUp) {
  // rotation 0 1 0 90 deg about VRML's up: local (x, h, z) -> (z, h, -x) -> world (z, x, h), a
  // quarter turn from east towards north, as a z-up right-handed world expects.
  const auto file = write_text("turned.wrl", R"(#VRML V2.0 utf8
Transform { rotation 0 1 0 1.5707963267948966 children [
  Shape { geometry ElevationGrid { xDimension 3 zDimension 2 xSpacing 1 zSpacing 2 height [ 0 1 2, 3 4 5 ] } } ] }
)");
  const StaticSurface s(load_vrml(file));
  SurfaceHit h;
  ASSERT_TRUE(s.height_at(0.0, 1.0, h));
  EXPECT_NEAR(h.z, 1.0, 1e-9);  // x index 1, z index 0
  ASSERT_TRUE(s.height_at(2.0, 2.0, h));
  EXPECT_NEAR(h.z, 5.0, 1e-9);  // x index 2, z index 1
  EXPECT_NEAR(s.max_corner()[1], 2.0, 1e-9);
}
