#pragma once
// The terrain as the console's map draws it: the height map and the surface grid, downsampled to
// at most max_side samples a side, with the world position of the grid and the surfaces' names and
// colours (the page has no surface list of its own).
#include <string>

#include <nlohmann/json.hpp>

#include "sim/terrain/terrain.hpp"

namespace cabsim::console {

// {"columns", "rows", "origin_x", "origin_y", "cell_m" (of the downsampled grid), "min_height",
//  "max_height", "heights" (row-major, row 0 south, in centimetres), "surfaces" (indices),
//  "surface_names", "surface_colours" ([r, g, b] 0..255 each, from the surface table)}. Made once at start, before the session runs (later ruts are not shown).
nlohmann::json terrain_map_json(const terrain::Terrain& terrain, int max_side = 256);

}  // namespace cabsim::console
