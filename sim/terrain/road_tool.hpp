#pragma once
// `cabsim road`: the road-survey converter (as the i3Drive paper's tool): a measured road axis
// with cross-slope and width becomes a road mesh, written as an Adams RDF 3D road and as a
// terrain patch (16-bit height PNG + material mask PNG + terrain TOML that load_terrain_def reads).
//
// Axis CSV: `#` comment lines and blank lines ignored; the first other line is the header, one
// of these column sets in any order (names exact, comma separated):
//   x_m, y_m, z_m, cross_slope_pct, width_m [, mu]   surveyed points in world metres
//   s_m, z_m, cross_slope_pct, width_m [, mu]        a straight road along +x, s = x
// cross_slope_pct is the surface's rise towards the left edge in percent of the lateral
// distance (positive: the left edge higher, the outer side of a right-hand bend);
// width_m is the full paved width, centred on the axis; mu the friction factor (default 1).
#include <filesystem>
#include <string>
#include <vector>

#include "sim/terrain/static_surface.hpp"

namespace cabsim::terrain {

struct RoadAxisPoint {
  double x_m = 0, y_m = 0, z_m = 0, cross_slope_pct = 0, width_m = 0, mu = 1.0;
  int line = 0;
};

std::vector<RoadAxisPoint> load_road_axis_csv(const std::filesystem::path& file);

struct RoadMeshOptions {
  int lateral_points = 3;  // across the width, edges included (odd: one on the axis)
  std::string surface = "asphalt_dry";
};

// Cross-sections at each axis point, square to the axis (the bisector of the adjacent
// segments), joined into two triangles per cell.
SurfaceMesh road_mesh(const std::vector<RoadAxisPoint>& axis, const RoadMeshOptions& options = {}, const std::string& source = "");

struct RoadPatchOptions {
  double cell_m = 0.25;
  double margin_m = 2.0;  // ground around the road, at the height of the nearest road edge
};

struct RoadPatchFiles {
  std::filesystem::path toml, height_png, mask_png;
  int columns = 0, rows = 0;
  double height_offset_m = 0.0, height_scale_m = 0.0, origin_x_m = 0.0, origin_y_m = 0.0;
};

// Rasterises the mesh onto a grid and writes PREFIX.toml, PREFIX_height.png, PREFIX_mask.png.
RoadPatchFiles write_road_patch(const StaticSurface& road, const std::filesystem::path& prefix,
                                const RoadPatchOptions& options, const std::string& road_surface);

}  // namespace cabsim::terrain
