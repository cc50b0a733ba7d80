// The terrain file's [georeference] (CONTRACT "DIS"): read with its ranges, 0/0/0 without one.
#include <gtest/gtest.h>

#include "sim/core/config.hpp"
#include "sim/terrain/terrain.hpp"

namespace cabsim::terrain {
namespace {

const char* kTerrain = "heightmap = \"h.png\"\ncell_m = 1.0\nheight_scale_m = 40.0\norigin_m = [-256.0, -256.0]\n";

TerrainDef load(const std::string& extra) { return load_terrain_def(parse_toml_text(std::string(kTerrain) + extra, "t.toml")); }

TEST(TerrainGeoReference, DefaultsToTheEquatorAtGreenwich) {
  const TerrainDef def = load("");
  EXPECT_EQ(def.georeference.lat_deg, 0.0);
  EXPECT_EQ(def.georeference.lon_deg, 0.0);
  EXPECT_EQ(def.georeference.alt_m, 0.0);
}

TEST(TerrainGeoReference, ReadsTheOrigin) {
  const TerrainDef def = load("[georeference]\nlat_deg = 48.1\nlon_deg = 11.6\nalt_m = 520.0\n");
  EXPECT_EQ(def.georeference.lat_deg, 48.1);
  EXPECT_EQ(def.georeference.lon_deg, 11.6);
  EXPECT_EQ(def.georeference.alt_m, 520.0);
  EXPECT_EQ(load("[georeference]\nlat_deg = -33.9\nlon_deg = 151.2\n").georeference.alt_m, 0.0);
}

std::string error_of(const std::string& extra) {
  try {
    load(extra);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(TerrainGeoReference, RefusesWhatIsOffTheEarth) {
  EXPECT_NE(error_of("[georeference]\nlat_deg = 91.0\nlon_deg = 0.0\n").find("lat_deg"), std::string::npos);
  EXPECT_NE(error_of("[georeference]\nlat_deg = 0.0\nlon_deg = 180.5\n").find("lon_deg"), std::string::npos);
  EXPECT_NE(error_of("[georeference]\nlat_deg = 0.0\nlon_deg = 0.0\nalt_m = 20000.0\n").find("alt_m"), std::string::npos);
  EXPECT_NE(error_of("[georeference]\nlat_deg = nan\nlon_deg = 0.0\n").find("lat_deg"), std::string::npos);
  EXPECT_NE(error_of("[georeference]\nlon_deg = 0.0\n").find("lat_deg"), std::string::npos);  // both or none
  EXPECT_NE(error_of("[georeference]\nlat_deg = 0.0\nlon_deg = 0.0\nlatitude = 3.0\n").find("latitude"), std::string::npos);
  EXPECT_EQ(error_of("[georeference]\nlat_deg = 0.0\nlon_deg = 0.0\n"), "");
}

}  // namespace
}  // namespace cabsim::terrain
