#include "motion/png_plot.hpp"

#include <png.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>

#include "sim/core/error.hpp"

namespace cabsim::motion {

namespace {

using Rgb = std::array<std::uint8_t, 3>;
constexpr Rgb kBlack{0, 0, 0}, kFrame{0x88, 0x88, 0x88}, kGrid{0xee, 0xee, 0xee}, kZero{0xaa, 0xaa, 0xaa};
constexpr double kLineHalfWidth = 1.0;  // 2 px: every curve has pixels of exactly its colour
constexpr double kDash = 6, kDashGap = 4;

Rgb parse_colour(const std::string& s) {
  if (s.size() != 7 || s[0] != '#') return kBlack;
  Rgb c{};
  for (int i = 0; i < 3; ++i) {
    unsigned v = 0;
    for (int k = 0; k < 2; ++k) {
      const char h = static_cast<char>(std::tolower(static_cast<unsigned char>(s[static_cast<std::size_t>(1 + 2 * i + k)])));
      if (h >= '0' && h <= '9') v = v * 16 + static_cast<unsigned>(h - '0');
      else if (h >= 'a' && h <= 'f') v = v * 16 + static_cast<unsigned>(h - 'a' + 10);
      else return kBlack;
    }
    c[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v);
  }
  return c;
}

// 5x7 glyphs, rows top to bottom, '#' set. Lower case is drawn as upper case.
struct Glyph {
  char c;
  const char* rows[7];
};
constexpr Glyph kFont[] = {
    {' ', {".....", ".....", ".....", ".....", ".....", ".....", "....."}},
    {'0', {".###.", "#...#", "#..##", "#.#.#", "##..#", "#...#", ".###."}},
    {'1', {"..#..", ".##..", "..#..", "..#..", "..#..", "..#..", ".###."}},
    {'2', {".###.", "#...#", "....#", "...#.", "..#..", ".#...", "#####"}},
    {'3', {"#####", "...#.", "..#..", "...#.", "....#", "#...#", ".###."}},
    {'4', {"...#.", "..##.", ".#.#.", "#..#.", "#####", "...#.", "...#."}},
    {'5', {"#####", "#....", "####.", "....#", "....#", "#...#", ".###."}},
    {'6', {"..##.", ".#...", "#....", "####.", "#...#", "#...#", ".###."}},
    {'7', {"#####", "....#", "...#.", "..#..", ".#...", ".#...", ".#..."}},
    {'8', {".###.", "#...#", "#...#", ".###.", "#...#", "#...#", ".###."}},
    {'9', {".###.", "#...#", "#...#", ".####", "....#", "...#.", ".##.."}},
    {'A', {".###.", "#...#", "#...#", "#####", "#...#", "#...#", "#...#"}},
    {'B', {"####.", "#...#", "#...#", "####.", "#...#", "#...#", "####."}},
    {'C', {".###.", "#...#", "#....", "#....", "#....", "#...#", ".###."}},
    {'D', {"###..", "#..#.", "#...#", "#...#", "#...#", "#..#.", "###.."}},
    {'E', {"#####", "#....", "#....", "####.", "#....", "#....", "#####"}},
    {'F', {"#####", "#....", "#....", "####.", "#....", "#....", "#...."}},
    {'G', {".###.", "#...#", "#....", "#.###", "#...#", "#...#", ".####"}},
    {'H', {"#...#", "#...#", "#...#", "#####", "#...#", "#...#", "#...#"}},
    {'I', {".###.", "..#..", "..#..", "..#..", "..#..", "..#..", ".###."}},
    {'J', {"..###", "...#.", "...#.", "...#.", "...#.", "#..#.", ".##.."}},
    {'K', {"#...#", "#..#.", "#.#..", "##...", "#.#..", "#..#.", "#...#"}},
    {'L', {"#....", "#....", "#....", "#....", "#....", "#....", "#####"}},
    {'M', {"#...#", "##.##", "#.#.#", "#.#.#", "#...#", "#...#", "#...#"}},
    {'N', {"#...#", "#...#", "##..#", "#.#.#", "#..##", "#...#", "#...#"}},
    {'O', {".###.", "#...#", "#...#", "#...#", "#...#", "#...#", ".###."}},
    {'P', {"####.", "#...#", "#...#", "####.", "#....", "#....", "#...."}},
    {'Q', {".###.", "#...#", "#...#", "#...#", "#.#.#", "#..#.", ".##.#"}},
    {'R', {"####.", "#...#", "#...#", "####.", "#.#..", "#..#.", "#...#"}},
    {'S', {".####", "#....", "#....", ".###.", "....#", "....#", "####."}},
    {'T', {"#####", "..#..", "..#..", "..#..", "..#..", "..#..", "..#.."}},
    {'U', {"#...#", "#...#", "#...#", "#...#", "#...#", "#...#", ".###."}},
    {'V', {"#...#", "#...#", "#...#", "#...#", "#...#", ".#.#.", "..#.."}},
    {'W', {"#...#", "#...#", "#...#", "#.#.#", "#.#.#", "#.#.#", ".#.#."}},
    {'X', {"#...#", "#...#", ".#.#.", "..#..", ".#.#.", "#...#", "#...#"}},
    {'Y', {"#...#", "#...#", ".#.#.", "..#..", "..#..", "..#..", "..#.."}},
    {'Z', {"#####", "....#", "...#.", "..#..", ".#...", "#....", "#####"}},
    {'.', {".....", ".....", ".....", ".....", ".....", ".##..", ".##.."}},
    {',', {".....", ".....", ".....", ".....", ".##..", "..#..", ".#..."}},
    {'-', {".....", ".....", ".....", "#####", ".....", ".....", "....."}},
    {'+', {".....", "..#..", "..#..", "#####", "..#..", "..#..", "....."}},
    {'=', {".....", ".....", "#####", ".....", "#####", ".....", "....."}},
    {'(', {"...#.", "..#..", ".#...", ".#...", ".#...", "..#..", "...#."}},
    {')', {".#...", "..#..", "...#.", "...#.", "...#.", "..#..", ".#..."}},
    {'[', {".###.", ".#...", ".#...", ".#...", ".#...", ".#...", ".###."}},
    {']', {".###.", "...#.", "...#.", "...#.", "...#.", "...#.", ".###."}},
    {'/', {".....", "....#", "...#.", "..#..", ".#...", "#....", "....."}},
    {'^', {"..#..", ".#.#.", "#...#", ".....", ".....", ".....", "....."}},
    {':', {".....", ".##..", ".##..", ".....", ".##..", ".##..", "....."}},
    {'%', {"##...", "##..#", "...#.", "..#..", ".#...", "#..##", "...##"}},
    {'_', {".....", ".....", ".....", ".....", ".....", ".....", "#####"}},
    {'*', {".....", "..#..", "#.#.#", ".###.", "#.#.#", "..#..", "....."}},
    {'<', {"...#.", "..#..", ".#...", "#....", ".#...", "..#..", "...#."}},
    {'>', {".#...", "..#..", "...#.", "....#", "...#.", "..#..", ".#..."}},
    {'\'', {"..#..", "..#..", ".#...", ".....", ".....", ".....", "....."}},
};
constexpr const char* kUnknown[7] = {"#####", "#...#", "#...#", "#...#", "#...#", "#...#", "#####"};

const char* const* glyph(char c) {
  const char u = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  for (const Glyph& g : kFont)
    if (g.c == u) return g.rows;
  return kUnknown;
}

class Canvas {
public:
  Canvas(int w, int h) : img_{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3, 255)} {
    coverage_.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0.0f);
  }

  void set(int x, int y, const Rgb& c) {
    if (x < 0 || y < 0 || x >= img_.width || y >= img_.height) return;
    std::memcpy(&img_.rgb[index(x, y) * 3], c.data(), 3);
  }
  // Crisp 1 px lines for frames and grids (the SVG's 1 px strokes).
  void hline(double x0, double x1, double y, const Rgb& c) {
    for (int x = static_cast<int>(std::floor(x0)); x <= static_cast<int>(std::floor(x1)); ++x) set(x, static_cast<int>(std::floor(y)), c);
  }
  void vline(double x, double y0, double y1, const Rgb& c) {
    for (int y = static_cast<int>(std::floor(y0)); y <= static_cast<int>(std::floor(y1)); ++y) set(static_cast<int>(std::floor(x)), y, c);
  }

  // Text at SVG's anchor: (x, baseline y); anchor -1 start, 0 middle, 1 end.
  void text(const std::string& s, double x, double baseline, int anchor, int scale = 1, bool bold = false) {
    const int advance = 6 * scale;
    const double width = static_cast<double>(s.size()) * advance - scale;
    double left = anchor < 0 ? x : anchor == 0 ? x - width / 2 : x - width;
    const int top = static_cast<int>(std::lround(baseline)) - 7 * scale;
    for (char ch : s) {
      const char* const* rows = glyph(ch);
      const int gx = static_cast<int>(std::lround(left));
      for (int r = 0; r < 7; ++r)
        for (int col = 0; col < 5; ++col)
          if (rows[r][col] == '#')
            for (int dy = 0; dy < scale; ++dy)
              for (int dx = 0; dx < scale + (bold ? 1 : 0); ++dx) set(gx + col * scale + dx, top + r * scale + dy, kBlack);
      left += advance + (bold ? 1 : 0);
    }
  }

  // An anti-aliased polyline of width 2 kLineHalfWidth: coverage is taken as the maximum over its
  // segments (joints are not blended twice), then composited once over what is there.
  void polyline(const std::vector<std::array<double, 2>>& pts, const Rgb& c, bool dashed) {
    touched_.clear();
    double along = 0.0;  // path length so far, for the dash pattern
    for (std::size_t i = 1; i < pts.size(); ++i) {
      const auto a = pts[i - 1], b = pts[i];
      const double len = std::hypot(b[0] - a[0], b[1] - a[1]);
      if (!dashed) {
        segment(a, b);
      } else {
        double s = 0.0;
        while (s < len) {  // split the segment at the dash pattern's edges
          const double phase = std::fmod(along + s, kDash + kDashGap);
          const bool on = phase < kDash;
          const double next = std::min(len, s + (on ? kDash - phase : kDash + kDashGap - phase));
          if (on) segment(lerp(a, b, s / len), lerp(a, b, next / len));
          s = next;
        }
      }
      along += len;
    }
    for (const std::size_t i : touched_) {
      const float k = coverage_[i];
      coverage_[i] = 0.0f;
      for (int ch = 0; ch < 3; ++ch) {
        std::uint8_t& v = img_.rgb[i * 3 + static_cast<std::size_t>(ch)];
        v = static_cast<std::uint8_t>(std::lround(k * c[static_cast<std::size_t>(ch)] + (1.0f - k) * v));
      }
    }
  }

  RgbImage take() { return std::move(img_); }

private:
  std::size_t index(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(img_.width) + static_cast<std::size_t>(x);
  }
  static std::array<double, 2> lerp(const std::array<double, 2>& a, const std::array<double, 2>& b, double u) {
    return {a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])};
  }
  void segment(const std::array<double, 2>& a, const std::array<double, 2>& b) {
    const double reach = kLineHalfWidth + 1.0;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min(a[0], b[0]) - reach)));
    const int x1 = std::min(img_.width - 1, static_cast<int>(std::ceil(std::max(a[0], b[0]) + reach)));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min(a[1], b[1]) - reach)));
    const int y1 = std::min(img_.height - 1, static_cast<int>(std::ceil(std::max(a[1], b[1]) + reach)));
    const double dx = b[0] - a[0], dy = b[1] - a[1], len2 = dx * dx + dy * dy;
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double px = x + 0.5 - a[0], py = y + 0.5 - a[1];
        const double u = len2 > 0 ? std::clamp((px * dx + py * dy) / len2, 0.0, 1.0) : 0.0;
        const double d = std::hypot(px - u * dx, py - u * dy);
        const auto k = static_cast<float>(std::clamp(kLineHalfWidth + 0.5 - d, 0.0, 1.0));
        if (k <= 0.0f) continue;
        float& cov = coverage_[index(x, y)];
        if (cov == 0.0f) touched_.push_back(index(x, y));
        cov = std::max(cov, k);
      }
  }

  RgbImage img_;
  std::vector<float> coverage_;
  std::vector<std::size_t> touched_;
};

void draw_panel(Canvas& cv, const PlotPanel& panel, std::size_t index, const std::vector<double>& t, double t0, double t1) {
  using L = PlotLayout;
  const double top = L::panel_top(index);
  const PlotRange r = panel_range(panel);
  const auto x_of = [&](double tt) { return L::left + (tt - t0) / (t1 - t0) * L::plot_width; };
  const auto y_of = [&](double v) { return top + (r.hi - v) / (r.hi - r.lo) * L::panel_height; };
  cv.text(panel.title + " [" + panel.unit + "]", L::left, top - 6, -1, 1, true);
  for (int k = 0; k <= 4; ++k) {
    const double v = r.lo + (r.hi - r.lo) * k / 4.0;
    const double tt = t0 + (t1 - t0) * k / 4.0;
    cv.hline(L::left, L::left + L::plot_width, y_of(v), kGrid);
    cv.text(plot_number(v), L::left - 6, y_of(v) + 4, 1);
    cv.text(plot_number(tt) + " s", x_of(tt), top + L::panel_height + 16, 0);
  }
  if (r.lo < 0 && r.hi > 0) cv.hline(L::left, L::left + L::plot_width, y_of(0), kZero);
  cv.hline(L::left, L::left + L::plot_width, top, kFrame);
  cv.hline(L::left, L::left + L::plot_width, top + L::panel_height, kFrame);
  cv.vline(L::left, top, top + L::panel_height, kFrame);
  cv.vline(L::left + L::plot_width, top, top + L::panel_height, kFrame);
  for (std::size_t k = 0; k < panel.series.size(); ++k) {
    const PlotSeries& series = panel.series[k];
    const Rgb colour = parse_colour(series.colour);
    const std::size_t n = std::min(series.y.size(), t.size());
    std::vector<std::array<double, 2>> pts;
    for (std::size_t i = 0; i < n; i += plot_stride(n)) {
      if (std::isfinite(series.y[i])) {
        pts.push_back({x_of(t[i]), y_of(series.y[i])});
      } else {  // a gap: the line breaks there, as the SVG's skips the point
        cv.polyline(pts, colour, series.dashed);
        pts.clear();
      }
    }
    cv.polyline(pts, colour, series.dashed);
    const double ly = top + 14 + 16 * static_cast<double>(k);
    cv.polyline({{L::left + L::plot_width + 10, ly - 4}, {L::left + L::plot_width + 34, ly - 4}}, colour, series.dashed);
    cv.text(series.label, L::left + L::plot_width + 40, ly, -1);
  }
}

}  // namespace

RgbImage raster_plot(const std::string& title, const std::vector<double>& t, const std::vector<PlotPanel>& panels) {
  Canvas cv(static_cast<int>(PlotLayout::width), static_cast<int>(PlotLayout::height(panels.size())));
  const double t0 = t.empty() ? 0.0 : t.front();
  const double t1 = t.empty() ? 1.0 : std::max(t.back(), t0 + 1e-9);
  cv.text(title, PlotLayout::width / 2, 24, 0, 2);
  for (std::size_t p = 0; p < panels.size(); ++p) draw_panel(cv, panels[p], p, t, t0, t1);
  return cv.take();
}

void write_png(const std::filesystem::path& path, const RgbImage& image) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;
  if (png_image_write_to_file(&png, path.string().c_str(), 0, image.rgb.data(), 0, nullptr) == 0)
    throw RuntimeFailure("cannot write " + path.string() + ": " + png.message);
}

}  // namespace cabsim::motion
