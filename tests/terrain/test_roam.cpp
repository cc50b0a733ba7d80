// ROAM on the real Puget Sound DEM (1025 x 1025): crack-freeness over many eye positions, the
// error bound, the triangle budget, merge-everything, incremental = fresh, and the change lists.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <set>

#include "sim/core/error.hpp"
#include "sim/terrain/heightmap.hpp"
#include "sim/terrain/roam.hpp"

using namespace cabsim;
using namespace cabsim::terrain;

namespace {

const Heightmap& dem() {
  static const Heightmap map = [] {
    HeightmapDef def;
    def.cell_m = 10.0;
    def.height_scale_m = 500.0;
    return load_heightmap_png(std::string(CABSIM_SAMPLE_DATA) + "/heightmaps/ps_height_1k.png", def);
  }();
  return map;
}

struct GridPoint {
  long c, r;
};
GridPoint grid(const Heightmap& h, std::uint32_t v) { return {static_cast<long>(v % h.columns()), static_cast<long>(v / h.columns())}; }

// Every interior edge shared by exactly two triangles with opposite directions, every other edge on
// the border, no vertex of the mesh inside any edge (no T-junction), all triangles counter-clockwise
// and together exactly covering the square.
void expect_conforming(const Heightmap& h, const std::vector<RoamTriangle>& tris) {
  const long n = h.columns();
  std::vector<char> used(static_cast<std::size_t>(n * n), 0);
  for (const auto& t : tris)
    for (auto v : t.v) used[v] = 1;
  std::set<std::pair<std::uint32_t, std::uint32_t>> directed;
  long twice_area = 0;
  int failures = 0;
  for (const auto& t : tris) {
    const GridPoint p[3] = {grid(h, t.v[0]), grid(h, t.v[1]), grid(h, t.v[2])};
    const long area2 = (p[1].c - p[0].c) * (p[2].r - p[0].r) - (p[2].c - p[0].c) * (p[1].r - p[0].r);
    if (area2 <= 0 && failures++ < 5) ADD_FAILURE() << "triangle " << t.id << " is not counter-clockwise";
    twice_area += area2;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t u = t.v[k], w = t.v[(k + 1) % 3];
      if (!directed.insert({u, w}).second && failures++ < 5) ADD_FAILURE() << "edge used twice in one direction";
      const GridPoint a = grid(h, u), b = grid(h, w);
      const long g = std::gcd(std::labs(b.c - a.c), std::labs(b.r - a.r));
      for (long s = 1; s < g; ++s) {
        const long c = a.c + (b.c - a.c) / g * s, r = a.r + (b.r - a.r) / g * s;
        if (used[static_cast<std::size_t>(r * n + c)] && failures++ < 5)
          ADD_FAILURE() << "T-junction: vertex (" << c << "," << r << ") inside an edge of triangle " << t.id;
      }
    }
  }
  EXPECT_EQ(twice_area, 2 * (n - 1) * (n - 1)) << "the mesh must cover the square exactly";
  for (const auto& [u, w] : directed) {
    if (directed.count({w, u})) continue;
    const GridPoint a = grid(h, u), b = grid(h, w);
    const bool border = (a.c == b.c && (a.c == 0 || a.c == n - 1)) || (a.r == b.r && (a.r == 0 || a.r == n - 1));
    if (!border && failures++ < 5) ADD_FAILURE() << "crack: interior edge with one triangle only";
  }
  EXPECT_EQ(failures, 0);
}

std::vector<std::array<std::uint32_t, 3>> canonical(const std::vector<RoamTriangle>& tris) {
  std::vector<std::array<std::uint32_t, 3>> out;
  for (const auto& t : tris) {
    auto v = t.v;
    std::rotate(v.begin(), std::min_element(v.begin(), v.end()), v.end());
    out.push_back(v);
  }
  std::sort(out.begin(), out.end());
  return out;
}

RoamView view_at(const Heightmap& h, double x, double y, double heading) {
  RoamView v;
  v.eye = {x, y, h.height(x, y) + 2.0};
  v.frusta = cab_window_frusta(v.eye, heading);
  return v;
}

// A renderer's copy of the mesh kept only from the change lists.
struct RendererCopy {
  std::map<std::uint32_t, std::array<std::uint32_t, 3>> tris;
  void apply(const RoamChanges& c) {
    for (auto id : c.removed) ASSERT_EQ(tris.erase(id), 1u) << "removed an id the renderer never had";
    for (const auto& t : c.added) ASSERT_TRUE(tris.emplace(t.id, t.v).second) << "added an id twice";
  }
  std::vector<RoamTriangle> list() const {
    std::vector<RoamTriangle> out;
    for (const auto& [id, v] : tris) out.push_back({id, v});
    return out;
  }
};

}  // namespace

TEST(Roam, RefusesAMapThatIsNotTwoToTheNPlusOne) {
  HeightmapDef def;
  Heightmap h(6, 6, std::vector<float>(36, 0.0f), def);
  EXPECT_THROW(Roam{h}, InputError);
}

TEST(Roam, StartsFromTheTwoRootTriangles) {
  Roam roam(dem());
  EXPECT_EQ(roam.triangle_count(), 2u);
  EXPECT_EQ(roam.levels(), 20);
  EXPECT_GT(roam.node_error_m(0, 1), 100.0f) << "a real DEM is far from one plane";
}

TEST(Roam, CrackFreeWithinBudgetOverManyEyePositionsAndChangesTrackTheMesh) {
  const Heightmap& h = dem();
  RoamSettings s;
  s.max_triangles = 40000;
  Roam roam(h, s);
  RendererCopy copy;
  std::mt19937 rng(7);  // seeded: the eye positions are the same every run
  std::uniform_real_distribution<double> pos(0.0, h.size_x_m()), ang(-M_PI, M_PI);
  for (int i = 0; i < 40; ++i) {
    // Mostly a short hop from the last eye (frame-to-frame), now and then a jump across the map.
    const RoamView v = view_at(h, pos(rng), pos(rng), ang(rng));
    const RoamStats st = roam.update(v);
    EXPECT_LE(st.triangles, s.max_triangles);
    EXPECT_GT(st.triangles, s.max_triangles * 9 / 10) << "a view of real relief uses the budget";
    copy.apply(roam.changes());
    const auto tris = roam.triangles();
    ASSERT_EQ(tris.size(), st.triangles);
    expect_conforming(h, tris);
    ASSERT_EQ(canonical(copy.list()), canonical(tris)) << "change lists must reproduce the mesh";
    if (HasFailure()) break;
  }
}

TEST(Roam, ErrorBoundHonouredAgainstTheRealSamples) {
  // Threshold only (no budget pressure): every visible leaf's true error, measured on the height
  // samples it covers, seen from the eye, stays below the threshold.
  const Heightmap& h = dem();
  RoamSettings s;
  s.max_triangles = 5'000'000;
  s.max_error_rad = 0.01;
  Roam roam(h, s);
  const RoamView v = view_at(h, 5000.0, 4000.0, 0.7);
  const RoamStats st = roam.update(v);
  EXPECT_TRUE(st.converged);
  EXPECT_LT(st.max_error_rad, s.max_error_rad);
  const auto tris = roam.triangles();
  expect_conforming(h, tris);
  double worst_ratio = 0.0;
  std::size_t checked = 0;
  for (const auto& t : tris) {
    const GridPoint p[3] = {grid(h, t.v[0]), grid(h, t.v[1]), grid(h, t.v[2])};
    const double z[3] = {h.at(p[0].c, p[0].r), h.at(p[1].c, p[1].r), h.at(p[2].c, p[2].r)};
    const long c0 = std::min({p[0].c, p[1].c, p[2].c}), c1 = std::max({p[0].c, p[1].c, p[2].c});
    const long r0 = std::min({p[0].r, p[1].r, p[2].r}), r1 = std::max({p[0].r, p[1].r, p[2].r});
    const double det = double(p[1].c - p[0].c) * (p[2].r - p[0].r) - double(p[2].c - p[0].c) * (p[1].r - p[0].r);
    double dev = 0.0, zmin = 1e30, zmax = -1e30;
    bool seen = false;  // some sample of the triangle inside some frustum
    for (long r = r0; r <= r1; ++r)
      for (long c = c0; c <= c1; ++c) {
        const double b1 = ((c - p[0].c) * double(p[2].r - p[0].r) - (p[2].c - p[0].c) * double(r - p[0].r)) / det;
        const double b2 = ((p[1].c - p[0].c) * double(r - p[0].r) - (c - p[0].c) * double(p[1].r - p[0].r)) / det;
        if (b1 < -1e-12 || b2 < -1e-12 || b1 + b2 > 1 + 1e-12) continue;
        const double plane = z[0] + b1 * (z[1] - z[0]) + b2 * (z[2] - z[0]);
        const double zs = h.at(c, r);
        dev = std::max(dev, std::fabs(zs - plane));
        zmin = std::min(zmin, zs);
        zmax = std::max(zmax, zs);
        const double pt[3] = {h.x_of(c), h.y_of(r), zs};
        for (const Frustum& f : v.frusta) {
          bool inside = true;
          for (const Plane& pl : f.planes)
            if (pl.n[0] * pt[0] + pl.n[1] * pt[1] + pl.n[2] * pt[2] + pl.d < 0) inside = false;
          seen = seen || inside;
        }
      }
    const double bx0 = h.x_of(c0), bx1 = h.x_of(c1), by0 = h.y_of(r0), by1 = h.y_of(r1);
    if (!seen || dev == 0.0) continue;
    const double dx = std::max({bx0 - v.eye[0], 0.0, v.eye[0] - bx1});
    const double dy = std::max({by0 - v.eye[1], 0.0, v.eye[1] - by1});
    const double dz = std::max({zmin - v.eye[2], 0.0, v.eye[2] - zmax});
    const double d = std::max(std::sqrt(dx * dx + dy * dy + dz * dz), s.min_distance_m);
    worst_ratio = std::max(worst_ratio, dev / d);
    ++checked;
  }
  EXPECT_GT(checked, 1000u);
  EXPECT_LT(worst_ratio, s.max_error_rad);
  EXPECT_GT(worst_ratio, s.max_error_rad / 20) << "the mesh is not needlessly fine";
  EXPECT_GE(st.max_error_rad, worst_ratio) << "the reported bound is a bound";
}

TEST(Roam, MergingEverythingReturnsTheBaseMesh) {
  const Heightmap& h = dem();
  Roam roam(h);
  RendererCopy copy;
  roam.update(view_at(h, 3000.0, 3000.0, 0.0));
  copy.apply(roam.changes());
  ASSERT_GT(roam.triangle_count(), 1000u);
  RoamSettings s = roam.settings();
  s.max_triangles = 2;
  roam.set_settings(s);
  const RoamStats st = roam.update(view_at(h, 3000.0, 3000.0, 0.0));
  EXPECT_EQ(st.triangles, 2u);
  EXPECT_EQ(st.splits, 0u);
  copy.apply(roam.changes());
  const std::uint32_t n = h.columns();
  const std::uint32_t sw = 0, se = n - 1, nw = (n - 1) * n, ne = nw + n - 1;
  const std::vector<RoamTriangle> base = {{0, {se, ne, sw}}, {1, {nw, sw, ne}}};
  EXPECT_EQ(canonical(roam.triangles()), canonical(base));
  EXPECT_EQ(canonical(copy.list()), canonical(base));
}

TEST(Roam, IncrementalUpdatesEndWhereAFreshMeshOfTheSameViewStarts) {
  // Threshold mode has one converged mesh per view (the least refinement meeting the threshold),
  // so a mesh dragged along a path must end up identical to one built from scratch there.
  const Heightmap& h = dem();
  RoamSettings s;
  s.max_triangles = 5'000'000;
  s.max_error_rad = 0.004;
  Roam moving(h, s);
  RoamView v;
  for (int i = 0; i <= 60; ++i) {
    v = view_at(h, 2000.0 + 40.0 * i, 6000.0 - 15.0 * i, 0.3 + 0.02 * i);
    moving.update(v);
  }
  Roam fresh(h, s);
  fresh.update(v);
  expect_conforming(h, moving.triangles());
  EXPECT_EQ(canonical(moving.triangles()), canonical(fresh.triangles()));
}

TEST(Roam, NothingOutsideTheFrustaIsRefined) {
  const Heightmap& h = dem();
  Roam roam(h);
  RoamView v = view_at(h, 2000.0, 5000.0, 0.0);  // looking east
  v.frusta = {make_frustum(v.eye, 0.0, 0.0, 60.0 * M_PI / 180, 40.0 * M_PI / 180, 0.1, 5000.0)};
  roam.update(v);
  // Visibility is decided per 160 m block of the map, so behind means west of the eye's block.
  std::size_t behind = 0, ahead = 0;
  for (const auto& t : roam.triangles()) {
    double xmin = 1e30, xmax = -1e30;
    for (auto idx : t.v) {
      xmin = std::min(xmin, roam.vertex(idx)[0]);
      xmax = std::max(xmax, roam.vertex(idx)[0]);
    }
    if (xmax <= 1920.0) ++behind;
    if (xmin >= 2080.0) ++ahead;
  }
  EXPECT_GT(ahead, 20000u);
  EXPECT_LT(behind, 300u) << "the half behind the eye is only split where forced";
}

TEST(Roam, HeightEditsReRefineToTheSameMeshAsAFreshTree) {
  Heightmap h = dem();  // a copy we may edit
  RoamSettings s;
  s.max_triangles = 5'000'000;
  s.max_error_rad = 0.004;
  Roam roam(h, s);
  const RoamView v = view_at(h, 4000.0, 4000.0, 1.0);
  roam.update(v);
  // A 2 m deep, 60 m wide pit in front of the eye.
  for (int r = 400; r <= 406; ++r)
    for (int c = 410; c <= 416; ++c) h.at(c, r) -= 2.0f;
  roam.heights_changed(h.x_of(410), h.y_of(400), h.x_of(416), h.y_of(406));
  roam.update(v);
  expect_conforming(h, roam.triangles());
  Roam fresh(h, s);
  fresh.update(v);
  EXPECT_EQ(canonical(roam.triangles()), canonical(fresh.triangles()));
  for (int root = 0; root < 2; ++root)
    for (std::uint32_t node = 1; node < 4096; ++node)
      ASSERT_EQ(roam.node_error_m(root, node), fresh.node_error_m(root, node));
}

TEST(Roam, RefusesBadSettings) {
  Roam roam(dem());
  RoamSettings s;
  s.max_triangles = 1;
  EXPECT_THROW(roam.set_settings(s), InputError);
  s = {};
  s.max_error_rad = std::nan("");
  EXPECT_THROW(roam.set_settings(s), InputError);
}
