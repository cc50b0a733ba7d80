// Generates the default training ground (content/terrains/training_ground_*.png): a 512 m square
// at 1 m cells with a road loop, a mud field inside it, a gravel track, a 20 % slope and gently
// rolling grass around them. Deterministic: the committed PNGs are this program's output
// (`build/content/generate_training_ground content/terrains`).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "sim/terrain/heightmap.hpp"

namespace {
constexpr int kSize = 513;
constexpr double kCell = 1.0;
constexpr double kOrigin = -256.0;
constexpr double kHeightScale = 40.0;  // full white, m

// Road loop: a stadium centred on the origin, straights along x at y = +-80 from x = -120 to
// 120, half circles of radius 80 at the ends.
constexpr double kLoopHalfStraight = 120.0, kLoopRadius = 80.0, kRoadHalfWidth = 4.0;

double distance_to_loop(double x, double y) {
  const double cx = std::clamp(x, -kLoopHalfStraight, kLoopHalfStraight);
  return std::fabs(std::hypot(x - cx, y) - kLoopRadius);
}

double rolling_ground(double x, double y) {
  return 12.0 + 1.2 * std::sin(x / 47.0) * std::cos(y / 61.0) + 0.8 * std::sin((x + 2.0 * y) / 83.0) +
         0.3 * std::sin(x / 13.0 + 1.0) * std::sin(y / 17.0);
}

// The slope: a ramp climbing north at 20 % between y = 100 and y = 140 on x in [150, 200],
// then a plateau to y = 170, then down again at 20 %.
bool on_slope(double x, double y) { return x >= 150.0 && x <= 200.0 && y >= 95.0 && y <= 205.0; }
double slope_height(double y) {
  const double base = 12.0;
  if (y < 100.0) return base;
  if (y < 140.0) return base + 0.2 * (y - 100.0);
  if (y < 160.0) return base + 8.0;
  if (y < 200.0) return base + 8.0 - 0.2 * (y - 160.0);
  return base;
}

enum class Ground { grass, road, mud, gravel, slope };

Ground classify(double x, double y) {
  if (distance_to_loop(x, y) <= kRoadHalfWidth) return Ground::road;
  if (on_slope(x, y) && x >= 160.0 && x <= 190.0) return Ground::slope;
  if (std::fabs(x) <= 50.0 && y >= -62.0 && y <= 20.0) return Ground::mud;
  if (std::fabs(y + 160.0 + 20.0 * std::sin(x / 40.0)) <= 3.0 && std::fabs(x) <= 200.0) return Ground::gravel;
  return Ground::grass;
}

double height_at(double x, double y) {
  // The road and mud field are levelled to the loop's reference height with a smooth blend of
  // 15 m; the rolling ground takes over beyond it.
  const double level = 12.0;
  double h = rolling_ground(x, y);
  const double road_blend = std::clamp((distance_to_loop(x, y) - kRoadHalfWidth) / 15.0, 0.0, 1.0);
  h = level + (h - level) * road_blend;
  const double mud_dx = std::max(0.0, std::fabs(x) - 50.0), mud_dy = std::max({0.0, -62.0 - y, y - 20.0});
  const double mud_blend = std::clamp(std::hypot(mud_dx, mud_dy) / 15.0, 0.0, 1.0);
  h = (level - 0.15) + (h - (level - 0.15)) * mud_blend;
  if (on_slope(x, y)) {
    const double edge = std::min(x - 150.0, 200.0 - x);
    const double w = std::clamp(edge / 10.0, 0.0, 1.0);
    h = h + (slope_height(y) - h) * w;
  }
  return h;
}
}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  std::vector<std::uint16_t> grey(static_cast<std::size_t>(kSize) * kSize);
  cabsim::terrain::RgbImage mask{kSize, kSize, std::vector<std::uint8_t>(static_cast<std::size_t>(kSize) * kSize * 3)};
  for (int image_row = 0; image_row < kSize; ++image_row) {
    const double y = kOrigin + (kSize - 1 - image_row) * kCell;  // image top is north
    for (int col = 0; col < kSize; ++col) {
      const double x = kOrigin + col * kCell;
      const std::size_t i = static_cast<std::size_t>(image_row) * kSize + col;
      grey[i] = static_cast<std::uint16_t>(std::lround(std::clamp(height_at(x, y) / kHeightScale, 0.0, 1.0) * 65535.0));
      std::uint8_t rgb[3];
      switch (classify(x, y)) {
        case Ground::road: rgb[0] = 80; rgb[1] = 80; rgb[2] = 80; break;
        case Ground::slope: rgb[0] = 80; rgb[1] = 80; rgb[2] = 80; break;
        case Ground::mud: rgb[0] = 100; rgb[1] = 70; rgb[2] = 40; break;
        case Ground::gravel: rgb[0] = 170; rgb[1] = 150; rgb[2] = 110; break;
        case Ground::grass: rgb[0] = 60; rgb[1] = 140; rgb[2] = 50; break;
      }
      std::copy(rgb, rgb + 3, &mask.rgb[i * 3]);
    }
  }
  cabsim::terrain::write_grey16_png(dir + "/training_ground_height.png", kSize, kSize, grey);
  cabsim::terrain::write_rgb_png(dir + "/training_ground_mask.png", mask);
  std::printf("wrote %s/training_ground_height.png and _mask.png (%dx%d, %.0f m cells)\n", dir.c_str(), kSize, kSize, kCell);
  return 0;
}
