#include "sim/terrain/static_surface.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <utility>

#include "sim/core/error.hpp"
#include "sim/terrain/import_crg.hpp"
#include "sim/terrain/import_rdf.hpp"
#include "sim/terrain/import_vrml.hpp"

namespace cabsim::terrain {

namespace {

using Vec = std::array<double, 3>;

Vec sub(const Vec& a, const Vec& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec cross(const Vec& a, const Vec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

void unit_normal(const Vec& p0, const Vec& p1, const Vec& p2, double n[3]) {
  const Vec c = cross(sub(p1, p0), sub(p2, p0));
  const double len = std::sqrt(dot(c, c));
  for (int k = 0; k < 3; ++k) n[k] = len > 0.0 ? c[k] / len : (k == 2 ? 1.0 : 0.0);
}

// Grid cells hold this many triangles on average: a few tests per query, small memory.
constexpr double kTrianglesPerCell = 2.0;
constexpr int kMaxCellsPerSide = 4096;
// Triangles stacked over one another each land in every cell they cover: 100 000 overlapping
// road triangles asked for 5e9 entries, past the 32-bit offsets. 256 M entries (1 GiB) is far
// past a real road (a few entries per triangle) and is refused with the reason.
constexpr std::uint64_t kMaxIndexEntries = 256u << 20;

}  // namespace

void SurfaceMesh::add_triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c, const std::string& surface,
                               float friction) {
  auto it = std::find(surface_names.begin(), surface_names.end(), surface);
  if (it == surface_names.end()) {
    surface_names.push_back(surface);
    it = surface_names.end() - 1;
  }
  triangles.push_back({a, b, c});
  triangle_surface.push_back(static_cast<std::uint16_t>(it - surface_names.begin()));
  triangle_friction.push_back(friction);
}

StaticSurface::StaticSurface(SurfaceMesh mesh) : mesh_(std::move(mesh)) {
  const std::string& file = mesh_.source;
  if (mesh_.triangles.empty()) throw InputError(file, 0, 0, "surface has no triangles");
  if (mesh_.triangle_surface.size() != mesh_.triangles.size() || mesh_.triangle_friction.size() != mesh_.triangles.size())
    throw InputError(file, 0, 0, "surface needs one surface and one friction value per triangle");
  min_ = {std::numeric_limits<double>::max(), std::numeric_limits<double>::max(), std::numeric_limits<double>::max()};
  max_ = {-min_[0], -min_[1], -min_[2]};
  for (std::size_t t = 0; t < mesh_.triangles.size(); ++t) {
    for (std::uint32_t v : mesh_.triangles[t]) {
      if (v >= mesh_.vertices.size())
        throw InputError(file, 0, 0, "triangle " + std::to_string(t) + " names vertex " + std::to_string(v) + " of " +
                                         std::to_string(mesh_.vertices.size()));
      const Vec& p = mesh_.vertices[v];
      for (int k = 0; k < 3; ++k) {
        if (!std::isfinite(p[k])) throw InputError(file, 0, 0, "vertex " + std::to_string(v) + " is not finite");
        min_[k] = std::min(min_[k], p[k]);
        max_[k] = std::max(max_[k], p[k]);
      }
    }
    if (mesh_.triangle_surface[t] >= mesh_.surface_names.size())
      throw InputError(file, 0, 0, "triangle " + std::to_string(t) + " has no surface name");
    if (!(mesh_.triangle_friction[t] >= 0.0f && mesh_.triangle_friction[t] <= 10.0f))
      throw InputError(file, 0, 0, "triangle " + std::to_string(t) + " friction " +
                                       std::to_string(mesh_.triangle_friction[t]) + " is out of range 0 .. 10");
  }
  build_index();
}

void StaticSurface::build_index() {
  const double wx = std::max(max_[0] - min_[0], 1e-6), wy = std::max(max_[1] - min_[1], 1e-6);
  const double n = static_cast<double>(mesh_.triangles.size());
  cell_m_ = std::sqrt(wx * wy * kTrianglesPerCell / n);
  cell_m_ = std::max({cell_m_, wx / kMaxCellsPerSide, wy / kMaxCellsPerSide, 1e-3});
  columns_ = std::max(1, static_cast<int>(std::ceil(wx / cell_m_)));
  rows_ = std::max(1, static_cast<int>(std::ceil(wy / cell_m_)));
  const auto cell_range = [&](const std::array<std::uint32_t, 3>& tri, int r[4]) {
    double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
    for (std::uint32_t v : tri)
      for (int k = 0; k < 2; ++k) {
        lo[k] = std::min(lo[k], mesh_.vertices[v][k]);
        hi[k] = std::max(hi[k], mesh_.vertices[v][k]);
      }
    r[0] = std::clamp(static_cast<int>((lo[0] - min_[0]) / cell_m_), 0, columns_ - 1);
    r[1] = std::clamp(static_cast<int>((hi[0] - min_[0]) / cell_m_), 0, columns_ - 1);
    r[2] = std::clamp(static_cast<int>((lo[1] - min_[1]) / cell_m_), 0, rows_ - 1);
    r[3] = std::clamp(static_cast<int>((hi[1] - min_[1]) / cell_m_), 0, rows_ - 1);
  };
  // Counting sort of triangles into cells: two passes, one flat array.
  int r[4];
  std::uint64_t entries = 0;
  for (const auto& tri : mesh_.triangles) {
    cell_range(tri, r);
    entries += static_cast<std::uint64_t>(r[1] - r[0] + 1) * static_cast<std::uint64_t>(r[3] - r[2] + 1);
  }
  if (entries > kMaxIndexEntries)
    throw InputError(mesh_.source, 0, 0, "the surface's triangles overlap too much to index: " + std::to_string(entries) +
                                             " triangle-cell entries, more than the limit of " +
                                             std::to_string(kMaxIndexEntries));
  cell_start_.assign(static_cast<std::size_t>(columns_) * rows_ + 1, 0);
  for (const auto& tri : mesh_.triangles) {
    cell_range(tri, r);
    for (int y = r[2]; y <= r[3]; ++y)
      for (int x = r[0]; x <= r[1]; ++x) ++cell_start_[static_cast<std::size_t>(y) * columns_ + x + 1];
  }
  for (std::size_t i = 1; i < cell_start_.size(); ++i) cell_start_[i] += cell_start_[i - 1];
  cell_triangles_.resize(cell_start_.back());
  std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::uint32_t t = 0; t < mesh_.triangles.size(); ++t) {
    cell_range(mesh_.triangles[t], r);
    for (int y = r[2]; y <= r[3]; ++y)
      for (int x = r[0]; x <= r[1]; ++x) cell_triangles_[fill[static_cast<std::size_t>(y) * columns_ + x]++] = t;
  }
}

bool StaticSurface::height_at(double x, double y, SurfaceHit& hit) const {
  if (!(x >= min_[0] && x <= max_[0] && y >= min_[1] && y <= max_[1])) return false;
  const int cx = std::min(static_cast<int>((x - min_[0]) / cell_m_), columns_ - 1);
  const int cy = std::min(static_cast<int>((y - min_[1]) / cell_m_), rows_ - 1);
  const std::size_t cell = static_cast<std::size_t>(cy) * columns_ + cx;
  bool found = false;
  constexpr double kEdgeTolerance = 1e-9;  // points on a shared edge belong to both triangles
  for (std::uint32_t i = cell_start_[cell]; i < cell_start_[cell + 1]; ++i) {
    const std::uint32_t t = cell_triangles_[i];
    const Vec& p0 = mesh_.vertices[mesh_.triangles[t][0]];
    const Vec& p1 = mesh_.vertices[mesh_.triangles[t][1]];
    const Vec& p2 = mesh_.vertices[mesh_.triangles[t][2]];
    const double d = (p1[1] - p2[1]) * (p0[0] - p2[0]) + (p2[0] - p1[0]) * (p0[1] - p2[1]);
    if (std::abs(d) < 1e-14) continue;  // vertical in x-y: a wall, not a surface to stand on
    const double l0 = ((p1[1] - p2[1]) * (x - p2[0]) + (p2[0] - p1[0]) * (y - p2[1])) / d;
    const double l1 = ((p2[1] - p0[1]) * (x - p2[0]) + (p0[0] - p2[0]) * (y - p2[1])) / d;
    const double l2 = 1.0 - l0 - l1;
    if (l0 < -kEdgeTolerance || l1 < -kEdgeTolerance || l2 < -kEdgeTolerance) continue;
    const double z = l0 * p0[2] + l1 * p1[2] + l2 * p2[2];
    if (found && z <= hit.z) continue;
    found = true;
    hit.z = z;
    hit.triangle = t;
  }
  if (!found) return false;
  const auto& tri = mesh_.triangles[hit.triangle];
  unit_normal(mesh_.vertices[tri[0]], mesh_.vertices[tri[1]], mesh_.vertices[tri[2]], hit.normal);
  if (hit.normal[2] < 0.0)
    for (double& c : hit.normal) c = -c;
  return true;
}

// Visits the grid cells the x-y projection of a segment passes, in order (Amanatides & Woo),
// with the segment parameter at which it leaves each; `visit(cell, t_exit)` returns false to stop.
template <class Visit>
void StaticSurface::cells_along(double x0, double y0, double x1, double y1, Visit&& visit) const {
  double t_in = 0.0, t_out = 1.0;
  const double d[2] = {x1 - x0, y1 - y0}, o[2] = {x0, y0};
  for (int k = 0; k < 2; ++k) {  // clip to the grid's rectangle
    const double lo = min_[k], hi = max_[k];
    if (std::abs(d[k]) < 1e-15) {
      if (o[k] < lo || o[k] > hi) return;
      continue;
    }
    double ta = (lo - o[k]) / d[k], tb = (hi - o[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t_in = std::max(t_in, ta);
    t_out = std::min(t_out, tb);
    if (t_in > t_out) return;
  }
  const int size[2] = {columns_, rows_};
  int cell[2], step[2];
  double t_next[2], t_delta[2];
  for (int k = 0; k < 2; ++k) {
    const double g = (o[k] + d[k] * t_in - min_[k]) / cell_m_;
    cell[k] = std::clamp(static_cast<int>(g), 0, size[k] - 1);
    if (std::abs(d[k]) < 1e-15) {
      step[k] = 0;
      t_next[k] = t_delta[k] = std::numeric_limits<double>::infinity();
    } else {
      step[k] = d[k] > 0 ? 1 : -1;
      const double edge = min_[k] + (cell[k] + (step[k] > 0 ? 1 : 0)) * cell_m_;
      t_next[k] = (edge - o[k]) / d[k];
      t_delta[k] = cell_m_ / std::abs(d[k]);
    }
  }
  while (true) {
    const double t_exit = std::min({t_next[0], t_next[1], t_out});
    if (!visit(static_cast<std::size_t>(cell[1]) * columns_ + cell[0], t_exit) || t_exit >= t_out) return;
    const int k = t_next[0] < t_next[1] ? 0 : 1;
    cell[k] += step[k];
    if (cell[k] < 0 || cell[k] >= size[k]) return;
    t_next[k] += t_delta[k];
  }
}

bool StaticSurface::raycast(const double from[3], const double to[3], SurfaceRayHit& hit) const {
  const Vec o{from[0], from[1], from[2]}, dir{to[0] - from[0], to[1] - from[1], to[2] - from[2]};
  double best = std::numeric_limits<double>::infinity();
  std::uint32_t best_triangle = 0;
  cells_along(from[0], from[1], to[0], to[1], [&](std::size_t cell, double t_exit) {
    for (std::uint32_t i = cell_start_[cell]; i < cell_start_[cell + 1]; ++i) {
      // Moller-Trumbore, both faces, t in [0, 1].
      const std::uint32_t t = cell_triangles_[i];
      const Vec& p0 = mesh_.vertices[mesh_.triangles[t][0]];
      const Vec e1 = sub(mesh_.vertices[mesh_.triangles[t][1]], p0), e2 = sub(mesh_.vertices[mesh_.triangles[t][2]], p0);
      const Vec pv = cross(dir, e2);
      const double det = dot(e1, pv);
      if (std::abs(det) < 1e-18) continue;
      const Vec tv = sub(o, p0);
      const double u = dot(tv, pv) / det;
      if (u < -1e-9 || u > 1.0 + 1e-9) continue;
      const Vec qv = cross(tv, e1);
      const double v = dot(dir, qv) / det;
      if (v < -1e-9 || u + v > 1.0 + 1e-9) continue;
      const double s = dot(e2, qv) / det;
      if (s >= 0.0 && s <= 1.0 && s < best) {
        best = s;
        best_triangle = t;
      }
    }
    return best > t_exit;  // a hit before this cell's exit cannot be beaten by a later cell
  });
  if (!std::isfinite(best)) return false;
  hit.fraction = best;
  hit.triangle = best_triangle;
  for (int k = 0; k < 3; ++k) hit.point[k] = from[k] + dir[k] * best;
  const auto& tri = mesh_.triangles[best_triangle];
  unit_normal(mesh_.vertices[tri[0]], mesh_.vertices[tri[1]], mesh_.vertices[tri[2]], hit.normal);
  if (hit.normal[0] * dir[0] + hit.normal[1] * dir[1] + hit.normal[2] * dir[2] > 0.0)
    for (double& c : hit.normal) c = -c;
  return true;
}

SurfaceMesh load_surface_mesh(const std::filesystem::path& path, const StaticSurfaceOptions& options) {
  std::string name = path.filename().string();
  for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const auto ends_with = [&](const char* suffix) {
    const std::string s(suffix);
    return name.size() >= s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0;
  };
  if (ends_with(".wrl") || ends_with(".wrl.gz") || ends_with(".wrz")) {
    if (options.vrml_up_axis != "y" && options.vrml_up_axis != "z")
      throw InputError(path.string(), 0, 0, "VRML up axis '" + options.vrml_up_axis + "'; allowed: y, z");
    return load_vrml(path, VrmlOptions{options.vrml_up_axis[0], options.surface});
  }
  if (ends_with(".rdf")) return load_rdf(path, RdfOptions{options.rdf_2d_width_m, options.surface});
  if (ends_with(".crg")) return crg_mesh(load_crg(path), options.surface);
  throw InputError(path.string(), 0, 0, "unknown surface file type; allowed: .wrl, .wrl.gz, .wrz (VRML 2.0), .rdf (Adams road), .crg (OpenCRG)");
}

std::shared_ptr<const StaticSurface> load_static_surface(const std::filesystem::path& path, const StaticSurfaceOptions& options) {
  return std::make_shared<const StaticSurface>(load_surface_mesh(path, options));
}

}  // namespace cabsim::terrain
