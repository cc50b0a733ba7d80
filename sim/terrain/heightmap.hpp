#pragma once
// A regular grid of heights: the terrain's base shape. Row-major, x east along columns, y north
// along rows (row 0 at the south edge, y = origin_y), z up. Heights in metres.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace cabsim::terrain {

struct HeightmapDef {
  double cell_m = 1.0;         // grid spacing, both directions
  double height_scale_m = 1.0; // height of full white (65535 or 255) above black
  double height_offset_m = 0.0;
  double origin_x_m = 0.0;     // world position of column 0, row 0 (south-west corner)
  double origin_y_m = 0.0;
};

class Heightmap {
public:
  Heightmap() = default;
  Heightmap(int columns, int rows, std::vector<float> heights_m, const HeightmapDef& def);

  int columns() const { return columns_; }
  int rows() const { return rows_; }
  double cell_m() const { return def_.cell_m; }
  const HeightmapDef& def() const { return def_; }
  double size_x_m() const { return (columns_ - 1) * def_.cell_m; }
  double size_y_m() const { return (rows_ - 1) * def_.cell_m; }
  double min_height_m() const { return min_; }
  double max_height_m() const { return max_; }

  float at(int column, int row) const { return heights_[static_cast<std::size_t>(row) * columns_ + column]; }
  float& at(int column, int row) { return heights_[static_cast<std::size_t>(row) * columns_ + column]; }
  const std::vector<float>& heights() const { return heights_; }
  std::vector<float>& heights() { return heights_; }

  // World position of a grid point.
  double x_of(int column) const { return def_.origin_x_m + column * def_.cell_m; }
  double y_of(int row) const { return def_.origin_y_m + row * def_.cell_m; }
  bool contains(double x, double y) const;

  // Height at a world point by the grid's two triangles per cell (the same surface Bullet's
  // heightfield collides with), clamped at the edges.
  double height(double x, double y) const;
  // Upward unit normal of that triangle.
  void normal(double x, double y, double n[3]) const;

  void update_range();  // recompute min/max after edits

private:
  int columns_ = 0;
  int rows_ = 0;
  std::vector<float> heights_;
  HeightmapDef def_;
  double min_ = 0.0;
  double max_ = 0.0;
};

// An 8- or 16-bit greyscale PNG (colour images are refused: a height map is one channel).
// Row 0 of the image is the north edge, as images are drawn; it becomes the last grid row.
Heightmap load_heightmap_png(const std::filesystem::path& file, const HeightmapDef& def);

// Any PNG as 8-bit RGB, top row first: material masks.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // width*height*3
};
RgbImage load_rgb_png(const std::filesystem::path& file);

// Writers, for the content generator and for tests.
void write_grey16_png(const std::filesystem::path& file, int width, int height, const std::vector<std::uint16_t>& grey);
void write_rgb_png(const std::filesystem::path& file, const RgbImage& image);

}  // namespace cabsim::terrain
