#include "sim/console/console_map.hpp"

#include <algorithm>
#include <cmath>

namespace cabsim::console {

nlohmann::json terrain_map_json(const terrain::Terrain& terrain, int max_side) {
  const terrain::Heightmap& h = terrain.heightmap();
  const int cols = h.columns(), rows = h.rows();
  max_side = std::max(2, max_side);
  const int stride = std::max(1, static_cast<int>(std::ceil(static_cast<double>(std::max(cols, rows)) / max_side)));
  const int out_cols = (cols + stride - 1) / stride;
  const int out_rows = (rows + stride - 1) / stride;
  const auto& grid = terrain.surface_grid();
  std::vector<int> heights_cm;
  std::vector<int> surfaces;
  heights_cm.reserve(static_cast<std::size_t>(out_cols) * out_rows);
  surfaces.reserve(heights_cm.capacity());
  for (int r = 0; r < out_rows; ++r) {
    for (int c = 0; c < out_cols; ++c) {
      const int col = std::min(c * stride, cols - 1), row = std::min(r * stride, rows - 1);
      heights_cm.push_back(static_cast<int>(std::lround(h.at(col, row) * 100.0)));
      const std::size_t i = static_cast<std::size_t>(row) * cols + col;
      surfaces.push_back(i < grid.size() ? grid[i] : 0);
    }
  }
  nlohmann::json names = nlohmann::json::array(), colours = nlohmann::json::array();
  for (const auto& s : terrain.surfaces().all()) {
    names.push_back(s.name);
    colours.push_back(s.map_colour);
  }
  return {{"columns", out_cols},
          {"rows", out_rows},
          {"origin_x", h.def().origin_x_m},
          {"origin_y", h.def().origin_y_m},
          {"cell_m", h.cell_m() * stride},
          {"min_height", h.min_height_m()},
          {"max_height", h.max_height_m()},
          {"heights", std::move(heights_cm)},
          {"surfaces", std::move(surfaces)},
          {"surface_names", std::move(names)},
          {"surface_colours", std::move(colours)}};
}

}  // namespace cabsim::console
