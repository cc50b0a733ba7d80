#include "sim/terrain/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <utility>

namespace cabsim::terrain {

TerrainDef load_terrain_def(const TomlDocument& doc) {
  const ConfigTable root = ConfigTable::root(doc);
  TerrainDef def;
  def.heightmap_png = root.path("heightmap");
  if (auto mask = root.path_if("mask")) def.mask_png = *mask;
  def.grid.cell_m = root.real("cell_m", Range::between(0.01, 1000.0));
  def.grid.height_scale_m = root.real("height_scale_m", Range::between(0.0, 10000.0));
  def.grid.height_offset_m = root.real("height_offset_m", Range::between(-10000.0, 10000.0), 0.0);
  const auto origin = root.reals("origin_m", Range{}, 2, 2);
  def.grid.origin_x_m = origin[0];
  def.grid.origin_y_m = origin[1];
  def.default_surface = root.string("default_surface", def.default_surface);
  def.colour_tolerance = static_cast<int>(root.integer("colour_tolerance", 0, 255, def.colour_tolerance));
  for (const ConfigTable& m : root.tables("material")) {
    const auto c = m.reals("colour", Range::between(0, 255), 3, 3);
    def.materials.push_back({{static_cast<int>(c[0]), static_cast<int>(c[1]), static_cast<int>(c[2])}, m.string("surface")});
    m.finish();
  }
  if (auto geo = root.table_if("georeference")) {
    // A land vehicle's ground: from the Dead Sea shore (-430 m) to above any pass, on the ellipsoid.
    def.georeference.lat_deg = geo->real("lat_deg", Range::between(-90.0, 90.0));
    def.georeference.lon_deg = geo->real("lon_deg", Range::between(-180.0, 180.0));
    def.georeference.alt_m = geo->real("alt_m", Range::between(-500.0, 9000.0), 0.0);
    geo->finish();
  }
  root.finish();
  return def;
}

Terrain::Terrain(const TerrainDef& def, SurfaceTable surfaces)
    : def_(def),
      heights_(load_heightmap_png(def.heightmap_png, def.grid)),
      surfaces_(std::move(surfaces)),
      soils_(soil_by_surface(surfaces_)) {
  const int fallback = surfaces_.index_of(def.default_surface);
  std::vector<MaterialColour> palette;
  for (const auto& [rgb, name] : def.materials) {
    MaterialColour mc;
    for (int k = 0; k < 3; ++k) mc.rgb[k] = static_cast<std::uint8_t>(rgb[k]);
    mc.surface = surfaces_.index_of(name);
    palette.push_back(mc);
  }
  surface_grid_.assign(static_cast<std::size_t>(heights_.columns()) * heights_.rows(), static_cast<std::uint8_t>(fallback));
  make_deformation_layer();
  if (def.mask_png.empty()) return;
  const RgbImage mask = load_rgb_png(def.mask_png);
  if (mask.width != heights_.columns() || mask.height != heights_.rows())
    throw InputError(def.mask_png.string(), 0, 0,
                     "material mask is " + std::to_string(mask.width) + "x" + std::to_string(mask.height) +
                         " pixels but the height map is " + std::to_string(heights_.columns()) + "x" +
                         std::to_string(heights_.rows()));
  for (int row = 0; row < heights_.rows(); ++row) {
    const int image_row = heights_.rows() - 1 - row;  // image top is north, as for the height map
    for (int col = 0; col < heights_.columns(); ++col) {
      const std::uint8_t* px = &mask.rgb[(static_cast<std::size_t>(image_row) * mask.width + col) * 3];
      int best = fallback, best_distance = def.colour_tolerance + 1;
      for (const auto& mc : palette) {
        const int d = std::max({std::abs(px[0] - mc.rgb[0]), std::abs(px[1] - mc.rgb[1]), std::abs(px[2] - mc.rgb[2])});
        if (d < best_distance) {
          best_distance = d;
          best = mc.surface;
        }
      }
      surface_grid_[static_cast<std::size_t>(row) * heights_.columns() + col] = static_cast<std::uint8_t>(best);
    }
  }
}

Terrain::Terrain(Heightmap heights, SurfaceTable surfaces, int surface)
    : heights_(std::move(heights)), surfaces_(std::move(surfaces)), soils_(soil_by_surface(surfaces_)) {
  if (surface < 0 || surface >= surfaces_.size())
    throw InputError("surface index " + std::to_string(surface) + " is not in the surface table");
  def_.grid = heights_.def();
  def_.default_surface = surfaces_.at(surface).name;
  surface_grid_.assign(static_cast<std::size_t>(heights_.columns()) * heights_.rows(), static_cast<std::uint8_t>(surface));
  make_deformation_layer();
}

void Terrain::make_deformation_layer() {
  bool any = false;
  for (const auto& s : surfaces_.all()) any = any || s.deformable;
  if (!any) return;
  // Asked per cell when a wheel presses: the material of the height map there, and not under an
  // imported road (a static surface above the ground is what the wheel stands on).
  deformation_ = std::make_unique<DeformationLayer>(DeformationSettings{}, [this](double x, double y) {
    if (!surfaces_.at(height_map_surface(x, y)).deformable) return false;
    SurfaceHit hit;
    return statics_.empty() || top_static(x, y, hit) == nullptr;
  });
}

void Terrain::ground_normal(double x, double y, double n[3]) const {
  heights_.normal(x, y, n);
  if (!deformation_ || deformation_->tiles() == 0) return;
  // The rut's slope over one fine cell, added to the height map's: n ~ (-dz/dx, -dz/dy, 1).
  const double h = deformation_->settings().cell_m;
  const double gx = (deformation_->delta(x + h, y) - deformation_->delta(x - h, y)) / (2 * h);
  const double gy = (deformation_->delta(x, y + h) - deformation_->delta(x, y - h)) / (2 * h);
  if (gx == 0.0 && gy == 0.0) return;
  double m[3] = {n[0] / n[2] - gx, n[1] / n[2] - gy, 1.0};
  const double len = std::sqrt(m[0] * m[0] + m[1] * m[1] + 1.0);
  for (int k = 0; k < 3; ++k) n[k] = m[k] / len;
}

void Terrain::add_static_surface(std::shared_ptr<const StaticSurface> surface) {
  if (!surface) throw InputError("no static surface to add");
  PlacedStaticSurface placed{surface, {}};
  for (const std::string& name : surface->mesh().surface_names) {
    if (!surfaces_.find(name))
      throw InputError(surface->mesh().source, 0, 0, "surface '" + name + "' is not in the surface table");
    placed.surface_index.push_back(surfaces_.index_of(name));
  }
  statics_.push_back(std::move(placed));
}

const PlacedStaticSurface* Terrain::top_static(double x, double y, SurfaceHit& hit) const {
  const PlacedStaticSurface* top = nullptr;
  double z = ground_height(x, y);
  for (const PlacedStaticSurface& s : statics_) {
    SurfaceHit h;
    if (s.surface->height_at(x, y, h) && h.z > z) {
      z = h.z;
      hit = h;
      top = &s;
    }
  }
  return top;
}

double Terrain::height_with_statics(double x, double y) const {
  SurfaceHit hit;
  return top_static(x, y, hit) ? hit.z : ground_height(x, y);
}

void Terrain::normal(double x, double y, double n[3]) const {
  SurfaceHit hit;
  if (statics_.empty() || !top_static(x, y, hit)) return ground_normal(x, y, n);
  for (int k = 0; k < 3; ++k) n[k] = hit.normal[k];
}

int Terrain::surface(double x, double y) const {
  SurfaceHit hit;
  if (!statics_.empty())
    if (const PlacedStaticSurface* s = top_static(x, y, hit))
      return s->surface_index[s->surface->mesh().triangle_surface[hit.triangle]];
  return height_map_surface(x, y);
}

double Terrain::friction_factor(double x, double y) const {
  SurfaceHit hit;
  if (!statics_.empty())
    if (const PlacedStaticSurface* s = top_static(x, y, hit)) return s->surface->mesh().triangle_friction[hit.triangle];
  return 1.0;
}

int Terrain::height_map_surface(double x, double y) const {
  const auto& g = heights_.def();
  const int col = std::clamp(static_cast<int>(std::lround((x - g.origin_x_m) / g.cell_m)), 0, heights_.columns() - 1);
  const int row = std::clamp(static_cast<int>(std::lround((y - g.origin_y_m) / g.cell_m)), 0, heights_.rows() - 1);
  return surface_grid_[static_cast<std::size_t>(row) * heights_.columns() + col];
}

bool Terrain::raycast(const double from[3], const double to[3], RayHit& hit) const {
  // A non-finite ray (a diverged body's) hits nothing: NaN would index the height map anywhere.
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(from[k]) || !std::isfinite(to[k])) return false;
  const bool ground = raycast_height_map(from, to, hit);
  if (ground) hit.friction_factor = 1.0;
  // Imported surfaces: the nearest crossing wins, so a road above the ground is hit first.
  bool any = ground;
  for (const PlacedStaticSurface& s : statics_) {
    SurfaceRayHit h;
    if (!s.surface->raycast(from, to, h) || (any && h.fraction >= hit.fraction)) continue;
    any = true;
    hit.fraction = h.fraction;
    for (int k = 0; k < 3; ++k) {
      hit.point[k] = h.point[k];
      hit.normal[k] = h.normal[k];
    }
    hit.surface = s.surface_index[s.surface->mesh().triangle_surface[h.triangle]];
    hit.friction_factor = s.surface->mesh().triangle_friction[h.triangle];
  }
  return any;
}

bool Terrain::raycast_height_map(const double from[3], const double to[3], RayHit& hit) const {
  // March in steps of a quarter cell to bracket the first crossing, then bisect. Wheel rays are
  // short (about a metre), so this is a handful of height queries.
  auto above = [&](double t) {
    const double x = from[0] + (to[0] - from[0]) * t, y = from[1] + (to[1] - from[1]) * t;
    return from[2] + (to[2] - from[2]) * t - ground_height(x, y);
  };
  const double length = std::sqrt((to[0] - from[0]) * (to[0] - from[0]) + (to[1] - from[1]) * (to[1] - from[1]) +
                                  (to[2] - from[2]) * (to[2] - from[2]));
  const int steps = std::max(1, static_cast<int>(std::ceil(length / (0.25 * heights_.cell_m()))));
  double t0 = 0.0, d0 = above(0.0);
  if (d0 < 0.0) return false;  // starts below ground: no valid contact
  for (int s = 1; s <= steps; ++s) {
    const double t1 = static_cast<double>(s) / steps, d1 = above(t1);
    if (d1 <= 0.0) {
      double lo = t0, hi = t1;
      for (int i = 0; i < 30; ++i) {
        const double mid = 0.5 * (lo + hi);
        (above(mid) > 0.0 ? lo : hi) = mid;
      }
      hit.fraction = hi;
      for (int k = 0; k < 3; ++k) hit.point[k] = from[k] + (to[k] - from[k]) * hi;
      hit.point[2] = ground_height(hit.point[0], hit.point[1]);
      ground_normal(hit.point[0], hit.point[1], hit.normal);
      hit.surface = height_map_surface(hit.point[0], hit.point[1]);
      return true;
    }
    t0 = t1;
    d0 = d1;
  }
  return false;
}

}  // namespace cabsim::terrain
