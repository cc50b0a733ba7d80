#pragma once
// A flat test ground of one surface from content/surfaces.toml, centred on the origin: for tests
// that put a vehicle on level ground (the default is 2 km square of dry asphalt).
#include <memory>
#include <string>
#include <vector>

#include "sim/core/paths.hpp"
#include "sim/terrain/terrain.hpp"

namespace cabsim::test {

inline std::unique_ptr<terrain::Terrain> flat_ground(const std::string& surface = "asphalt_dry", int samples = 81,
                                                     double cell_m = 25.0) {
  terrain::HeightmapDef grid;
  grid.cell_m = cell_m;
  grid.origin_x_m = -0.5 * (samples - 1) * cell_m;
  grid.origin_y_m = grid.origin_x_m;
  terrain::Heightmap map(samples, samples, std::vector<float>(static_cast<std::size_t>(samples) * samples, 0.0f), grid);
  auto surfaces = terrain::SurfaceTable::load_file(resolve_content_path("content/surfaces.toml"));
  const int index = surfaces.index_of(surface);
  return std::make_unique<terrain::Terrain>(std::move(map), std::move(surfaces), index);
}

}  // namespace cabsim::test
