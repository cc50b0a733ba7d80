// The console's terrain map from the shipped training ground.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "sim/console/console_map.hpp"
#include "sim/core/config.hpp"

using namespace cabsim;

TEST(ConsoleMap, TrainingGroundIsDownsampledWithItsSurfaces) {
  const std::string root = CABSIM_SOURCE_TREE;
  const terrain::TerrainDef def = terrain::load_terrain_def(read_toml_file(root + "/content/terrains/training_ground.toml"));
  const terrain::Terrain t(def, terrain::SurfaceTable::load_file(root + "/content/surfaces.toml"));
  const nlohmann::json m = console::terrain_map_json(t, 256);
  const int cols = m["columns"], rows = m["rows"];
  EXPECT_LE(cols, 256);
  EXPECT_LE(rows, 256);
  EXPECT_GE(cols, 128);
  EXPECT_EQ(m["heights"].size(), static_cast<std::size_t>(cols * rows));
  EXPECT_EQ(m["surfaces"].size(), static_cast<std::size_t>(cols * rows));
  EXPECT_DOUBLE_EQ(m["origin_x"].get<double>(), -256.0);
  const double cell = m["cell_m"];
  // The map's cell at a world point shows the surface the terrain has there: the road straight
  // at y = +80 m is asphalt, the mud field at the centre is mud.
  auto surface_at = [&](double x, double y) {
    const int c = static_cast<int>(std::lround((x - m["origin_x"].get<double>()) / cell));
    const int r = static_cast<int>(std::lround((y - m["origin_y"].get<double>()) / cell));
    return m["surface_names"][m["surfaces"][r * cols + c].get<int>()].get<std::string>();
  };
  EXPECT_EQ(surface_at(0.0, 80.0), t.surfaces().at(t.surface(0.0, 80.0)).name);
  EXPECT_EQ(surface_at(0.0, 80.0), "asphalt_dry");
  EXPECT_EQ(surface_at(0.0, -20.0), "mud");
  // Each surface's map colour, from the surface table: the page draws with these.
  ASSERT_EQ(m["surface_colours"].size(), m["surface_names"].size());
  for (std::size_t i = 0; i < m["surface_names"].size(); ++i) {
    const auto colour = m["surface_colours"][i].get<std::array<int, 3>>();
    EXPECT_EQ(colour, t.surfaces().at(static_cast<int>(i)).map_colour) << i;
  }
  EXPECT_EQ(m["surface_colours"][*t.surfaces().find("mud")], (nlohmann::json{107, 74, 42}));
  // Heights in centimetres, within the map's range.
  for (const auto& h : m["heights"]) {
    EXPECT_GE(h.get<int>(), std::floor(t.heightmap().min_height_m() * 100) - 1);
    EXPECT_LE(h.get<int>(), std::ceil(t.heightmap().max_height_m() * 100) + 1);
  }
}
