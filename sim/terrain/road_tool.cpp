#include "sim/terrain/road_tool.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <fstream>
#include <map>

#include "sim/core/csv_table.hpp"
#include "sim/core/error.hpp"
#include "sim/core/error_text.hpp"
#include "sim/core/input_file.hpp"
#include "sim/terrain/heightmap.hpp"

namespace cabsim::terrain {

namespace {

const char* const kColumns[] = {"x_m", "y_m", "s_m", "z_m", "cross_slope_pct", "width_m", "mu"};

// The header's columns by name, checked: known names, none twice, a position and the profile.
std::map<std::string, std::size_t> axis_columns(const CsvTable& table) {
  std::map<std::string, std::size_t> column;
  const std::vector<std::string>& header = table.header();
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (std::find(std::begin(kColumns), std::end(kColumns), header[i]) == std::end(kColumns))
      table.fail_header("unknown column " + quoted_text(header[i]) + "; allowed: x_m, y_m or s_m, z_m, cross_slope_pct, width_m, mu");
    if (!column.emplace(header[i], i).second) table.fail_header("column " + quoted_text(header[i]) + " appears twice");
  }
  const bool xy = column.count("x_m") && column.count("y_m"), along = column.count("s_m");
  if (xy == along || (column.count("x_m") != column.count("y_m")))
    table.fail_header("the header needs either x_m and y_m or s_m (not both)");
  for (const char* need : {"z_m", "cross_slope_pct", "width_m"})
    if (!column.count(need)) table.fail_header(std::string("the header has no ") + need + " column");
  return column;
}

}  // namespace

std::vector<RoadAxisPoint> load_road_axis_csv(const std::filesystem::path& path) {
  const CsvTable table = CsvTable::read(path, 64 * kMiB, "road survey");
  const std::map<std::string, std::size_t> column = axis_columns(table);
  std::vector<RoadAxisPoint> axis;
  for (const CsvTable::Row& row : table.rows()) {
    const auto get = [&](const std::string& name, double lo, double hi, double fallback) {
      const auto it = column.find(name);
      return it == column.end() ? fallback : table.number(row, it->second, name, lo, hi);
    };
    RoadAxisPoint p;
    p.line = row.line;
    p.x_m = column.count("s_m") ? get("s_m", -1e7, 1e7, 0) : get("x_m", -1e7, 1e7, 0);
    p.y_m = get("y_m", -1e7, 1e7, 0.0);
    p.z_m = get("z_m", -1e5, 1e5, 0);
    p.cross_slope_pct = get("cross_slope_pct", -50, 50, 0);
    p.width_m = get("width_m", 0.5, 100, 0);
    p.mu = get("mu", 0.0, 10.0, 1.0);
    if (!axis.empty()) {
      const double d = std::hypot(p.x_m - axis.back().x_m, p.y_m - axis.back().y_m);
      if (d < 1e-3) table.fail(row, 0, "axis point repeats the previous one (less than 1 mm apart)");
      if (column.count("s_m") && p.x_m <= axis.back().x_m) table.fail(row, column.at("s_m"), "s_m must increase from row to row");
    }
    axis.push_back(p);
  }
  if (axis.size() < 2) throw InputError(table.file(), 0, 0, "the axis needs at least two points, has " + std::to_string(axis.size()));
  return axis;
}

SurfaceMesh road_mesh(const std::vector<RoadAxisPoint>& axis, const RoadMeshOptions& o, const std::string& source) {
  if (axis.size() < 2) throw InputError(source, 0, 0, "the axis needs at least two points");
  if (o.lateral_points < 2 || o.lateral_points > 101) throw InputError(source, 0, 0, "lateral points must be 2 .. 101");
  SurfaceMesh mesh;
  mesh.source = source;
  const std::size_t n = axis.size();
  const int lat = o.lateral_points;
  for (std::size_t i = 0; i < n; ++i) {
    // Square to the axis: the direction from the previous to the next point (the bisector of
    // the two segments' headings at a survey point, as long as the segments are similar).
    const RoadAxisPoint& a = axis[i == 0 ? 0 : i - 1];
    const RoadAxisPoint& b = axis[i + 1 < n ? i + 1 : n - 1];
    double tx = b.x_m - a.x_m, ty = b.y_m - a.y_m;
    const double len = std::hypot(tx, ty);
    if (len < 1e-9) throw InputError(source, axis[i].line, 0, "axis turns back on itself here (no direction)");
    tx /= len;
    ty /= len;
    const RoadAxisPoint& p = axis[i];
    for (int j = 0; j < lat; ++j) {
      const double v = -0.5 * p.width_m + p.width_m * j / (lat - 1);  // negative: right of the axis
      mesh.vertices.push_back({p.x_m - ty * v, p.y_m + tx * v, p.z_m + v * p.cross_slope_pct / 100.0});
    }
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const auto mu = static_cast<float>(0.5 * (axis[i].mu + axis[i + 1].mu));
    for (int j = 0; j + 1 < lat; ++j) {
      const auto r0 = static_cast<std::uint32_t>(i * lat + j), r1 = r0 + 1, n0 = r0 + static_cast<std::uint32_t>(lat), n1 = n0 + 1;
      mesh.add_triangle(r0, n0, r1, o.surface, mu);
      mesh.add_triangle(r1, n0, n1, o.surface, mu);
    }
  }
  return mesh;
}

RoadPatchFiles write_road_patch(const StaticSurface& road, const std::filesystem::path& prefix, const RoadPatchOptions& o,
                                const std::string& road_surface) {
  if (!(o.cell_m >= 0.01 && o.cell_m <= 100.0)) throw InputError("--cell " + std::to_string(o.cell_m) + " is out of range 0.01 .. 100");
  if (!(o.margin_m >= 0.0 && o.margin_m <= 1000.0)) throw InputError("--margin is out of range 0 .. 1000");
  RoadPatchFiles f;
  f.origin_x_m = road.min_corner()[0] - o.margin_m;
  f.origin_y_m = road.min_corner()[1] - o.margin_m;
  f.columns = static_cast<int>(std::ceil((road.max_corner()[0] + o.margin_m - f.origin_x_m) / o.cell_m)) + 1;
  f.rows = static_cast<int>(std::ceil((road.max_corner()[1] + o.margin_m - f.origin_y_m) / o.cell_m)) + 1;
  if (static_cast<double>(f.columns) * f.rows > 64e6)
    throw InputError("the patch would be " + std::to_string(f.columns) + " x " + std::to_string(f.rows) +
                     " samples (more than 64 million); use a larger --cell");
  const std::size_t cells = static_cast<std::size_t>(f.columns) * f.rows;
  std::vector<double> z(cells, 0.0);
  std::vector<char> on_road(cells, 0);
  std::deque<std::size_t> frontier;
  for (int r = 0; r < f.rows; ++r)
    for (int c = 0; c < f.columns; ++c) {
      SurfaceHit hit;
      const std::size_t k = static_cast<std::size_t>(r) * f.columns + c;
      if (road.height_at(f.origin_x_m + c * o.cell_m, f.origin_y_m + r * o.cell_m, hit)) {
        z[k] = hit.z;
        on_road[k] = 1;
        frontier.push_back(k);
      }
    }
  if (frontier.empty()) throw InputError("the road covers no sample of the patch grid; use a smaller --cell");
  // Ground off the road: the height of the nearest road sample (breadth-first), a flat verge.
  std::vector<char> done(on_road);
  while (!frontier.empty()) {
    const std::size_t k = frontier.front();
    frontier.pop_front();
    const int r = static_cast<int>(k / f.columns), c = static_cast<int>(k % f.columns);
    const int dr[4] = {1, -1, 0, 0}, dc[4] = {0, 0, 1, -1};
    for (int d = 0; d < 4; ++d) {
      const int rr = r + dr[d], cc = c + dc[d];
      if (rr < 0 || rr >= f.rows || cc < 0 || cc >= f.columns) continue;
      const std::size_t kk = static_cast<std::size_t>(rr) * f.columns + cc;
      if (done[kk]) continue;
      done[kk] = 1;
      z[kk] = z[k];
      frontier.push_back(kk);
    }
  }
  const auto [lo, hi] = std::minmax_element(z.begin(), z.end());
  f.height_offset_m = *lo;
  f.height_scale_m = std::max(*hi - *lo, 0.01);
  std::vector<std::uint16_t> grey(cells);
  RgbImage mask{f.columns, f.rows, std::vector<std::uint8_t>(cells * 3)};
  for (int r = 0; r < f.rows; ++r)
    for (int c = 0; c < f.columns; ++c) {
      const std::size_t k = static_cast<std::size_t>(r) * f.columns + c;
      const std::size_t img = static_cast<std::size_t>(f.rows - 1 - r) * f.columns + c;  // image top is north
      grey[img] = static_cast<std::uint16_t>(std::lround((z[k] - f.height_offset_m) / f.height_scale_m * 65535.0));
      const std::uint8_t road_rgb[3] = {80, 80, 80}, verge_rgb[3] = {60, 140, 50};
      for (int ch = 0; ch < 3; ++ch) mask.rgb[img * 3 + ch] = on_road[k] ? road_rgb[ch] : verge_rgb[ch];
    }
  const std::string stem = prefix.filename().string();
  f.toml = prefix.string() + ".toml";
  f.height_png = prefix.string() + "_height.png";
  f.mask_png = prefix.string() + "_mask.png";
  write_grey16_png(f.height_png, f.columns, f.rows, grey);
  write_rgb_png(f.mask_png, mask);
  std::ofstream t(f.toml);
  if (!t) throw RuntimeFailure("cannot write " + f.toml.string());
  char text[4096];
  std::snprintf(text, sizeof text,
                "# Terrain patch written by `cabsim road`: the road mesh sampled every %.4g m; off the road the\n"
                "# ground continues at the height of the nearest road sample. 16-bit heights: %.6g m per step.\n"
                "heightmap = \"%s_height.png\"\nmask = \"%s_mask.png\"\ncell_m = %.17g\nheight_scale_m = %.17g\n"
                "height_offset_m = %.17g\norigin_m = [%.17g, %.17g]\ndefault_surface = \"grass\"\n\n"
                "[[material]]\ncolour = [80, 80, 80]\nsurface = \"%s\"\n\n[[material]]\ncolour = [60, 140, 50]\nsurface = \"grass\"\n",
                o.cell_m, f.height_scale_m / 65535.0, stem.c_str(), stem.c_str(), o.cell_m, f.height_scale_m,
                f.height_offset_m, f.origin_x_m, f.origin_y_m, road_surface.c_str());
  t << text;
  t.close();
  if (!t) throw RuntimeFailure("writing " + f.toml.string() + " failed");
  return f;
}

}  // namespace cabsim::terrain
