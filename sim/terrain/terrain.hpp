#pragma once
// The terrain as everyone else sees it: one narrow query (height, normal, surface at a point, and
// a ray cast), over a height map, a material mask and the surface table. The vehicle's wheel rays
// ask this, not Bullet, so they feel detail finer than Bullet's collision heightfield.
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "sim/core/config.hpp"
#include "sim/terrain/deformation.hpp"
#include "sim/terrain/heightmap.hpp"
#include "sim/terrain/soil.hpp"
#include "sim/terrain/static_surface.hpp"
#include "sim/terrain/surfaces.hpp"

namespace cabsim::terrain {

struct MaterialColour {
  std::uint8_t rgb[3] = {0, 0, 0};
  int surface = 0;
};

// Where the map is on the Earth (`[georeference]`, CONTRACT "DIS"): WGS-84 latitude, longitude
// and ellipsoidal height of the map origin, whose local tangent plane is the world's x east,
// y north, z up. Without one the origin is 0 deg, 0 deg, 0 m.
struct GeoReference {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double alt_m = 0.0;
};

struct TerrainDef {
  std::filesystem::path heightmap_png;
  std::filesystem::path mask_png;      // empty: the whole terrain is `default_surface`
  HeightmapDef grid;
  std::vector<std::pair<std::array<int, 3>, std::string>> materials;  // colour -> surface name
  std::string default_surface = "grass";
  int colour_tolerance = 24;  // max per-channel distance for a mask colour to match
  GeoReference georeference;
};

// Reads a terrain TOML file (see content/terrains/training_ground.toml).
TerrainDef load_terrain_def(const TomlDocument& doc);

struct RayHit {
  double point[3];
  double normal[3];
  double fraction;  // 0 at `from`, 1 at `to`
  int surface;
  // Per-triangle friction of an imported surface (Adams MU), multiplying the surface's
  // mu_scale; 1 on the height map.
  double friction_factor = 1.0;
};

// An imported static surface added to the terrain, its surface names resolved in the table.
struct PlacedStaticSurface {
  std::shared_ptr<const StaticSurface> surface;
  std::vector<int> surface_index;  // per entry of surface->mesh().surface_names
};

class Terrain {
public:
  Terrain(const TerrainDef& def, SurfaceTable surfaces);
  // A terrain built in memory (the flat or tilted test grounds of `cabsim maneuver`): the given
  // heights, one surface everywhere.
  Terrain(Heightmap heights, SurfaceTable surfaces, int surface);

  Terrain(const Terrain&) = delete;  // the deformation layer's deformable() test points back here
  Terrain& operator=(const Terrain&) = delete;

  // The height map with its ruts; with imported static surfaces, the highest of that and the
  // surfaces over (x, y).
  double height(double x, double y) const { return statics_.empty() ? ground_height(x, y) : height_with_statics(x, y); }
  void normal(double x, double y, double n[3]) const;
  int surface(double x, double y) const;
  double friction_factor(double x, double y) const;
  // First crossing of the segment from -> to with the ground; false if it stays above.
  bool raycast(const double from[3], const double to[3], RayHit& hit) const;

  const Heightmap& heightmap() const { return heights_; }
  Heightmap& heightmap_for_edit() { return heights_; }
  const SurfaceTable& surfaces() const { return surfaces_; }
  // The soil of a deformable surface in the soil model's units, null where the ground is firm.
  const SoilParams* soil(int surface) const {
    const auto& s = soils_[static_cast<std::size_t>(surface)];
    return s ? &*s : nullptr;
  }
  const std::vector<std::uint8_t>& surface_grid() const { return surface_grid_; }
  const TerrainDef& def() const { return def_; }

  // Adds an imported surface (load_static_surface): collidable for height, normal, surface and
  // raycast from now on. Its surface names must be in the surface table (InputError if not).
  void add_static_surface(std::shared_ptr<const StaticSurface> surface);
  const std::vector<PlacedStaticSurface>& static_surfaces() const { return statics_; }

  // The fine rut layer (DEXTER): present when some surface of the table is deformable. Wheels
  // press it; height, normal and raycast see it. Ruts only form on the height map's deformable
  // material, never under an imported surface.
  DeformationLayer* deformation() { return deformation_.get(); }
  const DeformationLayer* deformation() const { return deformation_.get(); }

private:
  TerrainDef def_;
  Heightmap heights_;
  SurfaceTable surfaces_;
  std::vector<std::optional<SoilParams>> soils_;  // by surface index (soil_by_surface)
  std::vector<std::uint8_t> surface_grid_;  // one surface index per height-map sample
  std::vector<PlacedStaticSurface> statics_;
  std::unique_ptr<DeformationLayer> deformation_;

  void make_deformation_layer();
  double ground_height(double x, double y) const {
    const double h = heights_.height(x, y);
    return deformation_ && deformation_->tiles() > 0 ? h + deformation_->delta(x, y) : h;
  }
  void ground_normal(double x, double y, double n[3]) const;

  double height_with_statics(double x, double y) const;
  // The static surface above the height map at (x, y), if any: which one and where.
  const PlacedStaticSurface* top_static(double x, double y, SurfaceHit& hit) const;
  int height_map_surface(double x, double y) const;
  bool raycast_height_map(const double from[3], const double to[3], RayHit& hit) const;
};

}  // namespace cabsim::terrain
