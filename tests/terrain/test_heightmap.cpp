#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "sim/core/error.hpp"
#include "sim/terrain/heightmap.hpp"

using namespace cabsim;
using namespace cabsim::terrain;

TEST(Heightmap, LoadsTheReal16BitDem) {
  HeightmapDef def;
  def.cell_m = 10.0;
  def.height_scale_m = 500.0;
  const Heightmap h = load_heightmap_png(std::string(CABSIM_SAMPLE_DATA) + "/heightmaps/ps_height_1k.png", def);
  EXPECT_EQ(h.columns(), 1025);
  EXPECT_EQ(h.rows(), 1025);
  EXPECT_GE(h.min_height_m(), 0.0);
  EXPECT_LE(h.max_height_m(), 500.0);
  EXPECT_GT(h.max_height_m() - h.min_height_m(), 100.0) << "a real DEM has relief";
  EXPECT_DOUBLE_EQ(h.size_x_m(), 10240.0);
}

TEST(Heightmap, HeightAndNormalFollowThePlaneOfEachTriangle) {
  // A plane z = 0.2 x + 0.1 y sampled on a 3x3 grid must be reproduced exactly between samples.
  std::vector<float> z;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) z.push_back(static_cast<float>(0.2 * c * 2.0 + 0.1 * r * 2.0));
  HeightmapDef def;
  def.cell_m = 2.0;
  Heightmap h(3, 3, z, def);
  EXPECT_NEAR(h.height(1.3, 0.7), 0.2 * 1.3 + 0.1 * 0.7, 1e-6);
  EXPECT_NEAR(h.height(0.3, 3.7), 0.2 * 0.3 + 0.1 * 3.7, 1e-6);
  double n[3];
  h.normal(1.0, 1.0, n);
  const double len = std::sqrt(0.2 * 0.2 + 0.1 * 0.1 + 1.0);
  EXPECT_NEAR(n[0], -0.2 / len, 1e-6);
  EXPECT_NEAR(n[1], -0.1 / len, 1e-6);
  EXPECT_NEAR(n[2], 1.0 / len, 1e-6);
}

TEST(Heightmap, RoundTripsThroughA16BitPng) {
  const auto file = std::filesystem::temp_directory_path() / "cabsim_test_h16.png";
  std::vector<std::uint16_t> grey = {0, 65535, 1000, 30000};
  write_grey16_png(file, 2, 2, grey);
  HeightmapDef def;
  def.height_scale_m = 65.535;
  Heightmap h = load_heightmap_png(file, def);
  // image top row (0, 65535) is north: grid row 1.
  EXPECT_NEAR(h.at(0, 1), 0.0, 1e-4);
  EXPECT_NEAR(h.at(1, 1), 65.535, 1e-4);
  EXPECT_NEAR(h.at(0, 0), 1.0, 1e-4);
  EXPECT_NEAR(h.at(1, 0), 30.0, 1e-4);
}

TEST(Heightmap, RefusesColourAndGarbage) {
  const auto dir = std::filesystem::temp_directory_path();
  RgbImage img{2, 2, std::vector<std::uint8_t>(12, 100)};
  write_rgb_png(dir / "cabsim_test_rgb.png", img);
  EXPECT_THROW(load_heightmap_png(dir / "cabsim_test_rgb.png", {}), InputError);
  {
    FILE* f = std::fopen((dir / "cabsim_test_bad.png").c_str(), "wb");
    std::fputs("\x89PNG\r\n\x1a\ngarbage", f);
    std::fclose(f);
  }
  EXPECT_THROW(load_heightmap_png(dir / "cabsim_test_bad.png", {}), InputError);
  EXPECT_THROW(load_heightmap_png(dir / "missing.png", {}), InputError);
}
