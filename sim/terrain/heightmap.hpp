#pragma once
// A regular grid of heights: the terrain's base shape. Row-major, x east along columns, y north
// along rows (row 0 at the south edge, y = origin_y), z up. Heights in metres.
#include <algorithm>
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
  // heightfield collides with), clamped at the edges. Inline: each wheel's ray bisection asks
  // it some 35 times a tick.
  double height(double x, double y) const {
    const CellPoint c = locate(x, y);
    const double h00 = at(c.i, c.j), h10 = at(c.i + 1, c.j), h01 = at(c.i, c.j + 1), h11 = at(c.i + 1, c.j + 1);
    if (c.fu >= c.fv) return h00 + (h10 - h00) * c.fu + (h11 - h10) * c.fv;  // lower-right triangle
    return h00 + (h11 - h01) * c.fu + (h01 - h00) * c.fv;                   // upper-left triangle
  }
  // Upward unit normal of that triangle.
  void normal(double x, double y, double n[3]) const;

  void update_range();  // recompute min/max after edits

private:
  // Cell and local coordinates of a point, clamped into the grid. Each cell is split along the
  // diagonal from (i, j) to (i+1, j+1).
  struct CellPoint {
    int i, j;
    double fu, fv;
  };
  CellPoint locate(double x, double y) const {
    double u = grid_coordinate(x - def_.origin_x_m);
    double v = grid_coordinate(y - def_.origin_y_m);
    u = std::clamp(u, 0.0, static_cast<double>(columns_ - 1));
    v = std::clamp(v, 0.0, static_cast<double>(rows_ - 1));
    const int i = std::min(static_cast<int>(u), columns_ - 2);
    const int j = std::min(static_cast<int>(v), rows_ - 2);
    return {i, j, u - i, v - j};
  }
  // Distance over the cell size. A power-of-two cell (0.5, 1, 2 m ...) multiplies by its
  // reciprocal instead: exact for it (the same bits as the division) and cheaper in the rays'
  // serial bisection; any other cell divides.
  double grid_coordinate(double d_m) const { return cell_power_of_two_ ? d_m * inverse_cell_ : d_m / def_.cell_m; }
  void cache_cell();

  int columns_ = 0;
  int rows_ = 0;
  std::vector<float> heights_;
  HeightmapDef def_;
  double min_ = 0.0;
  double max_ = 0.0;
  bool cell_power_of_two_ = true;  // the default 1 m cell
  double inverse_cell_ = 1.0;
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
