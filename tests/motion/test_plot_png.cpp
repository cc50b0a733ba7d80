// The washout plot as a PNG (the SVG rendered by librsvg): it decodes (libpng, as any viewer
// would), has the SVG's size, every curve's colour lies in its own panel where the data puts it,
// and the labels are drawn text.
#include <png.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include <gtest/gtest.h>

#include "motion/offline.hpp"
#include "motion/png_plot.hpp"
#include "motion/settings.hpp"
#include "sim/core/error.hpp"

using namespace cabsim;
using namespace cabsim::motion;

namespace {
const std::filesystem::path kSource = CABSIM_SOURCE_DIR;

std::filesystem::path temp_png(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("cabsim_motion_" + std::to_string(static_cast<long>(::getpid())) + "_" + name + ".png");
}

RgbImage decode(const std::filesystem::path& path) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  EXPECT_NE(png_image_begin_read_from_file(&png, path.string().c_str()), 0) << png.message;
  png.format = PNG_FORMAT_RGB;
  RgbImage img{static_cast<int>(png.width), static_cast<int>(png.height), {}};
  img.rgb.resize(PNG_IMAGE_SIZE(png));
  EXPECT_NE(png_image_finish_read(&png, nullptr, img.rgb.data(), 0, nullptr), 0) << png.message;
  return img;
}

using Rgb = std::array<std::uint8_t, 3>;
// Whether a pixel is ink of colour c: c laid over the white page at coverage of at least a half
// (the renderer anti-aliases, so a line's edge pixels are c partly over white).
bool ink_of(const Rgb& pixel, const Rgb& c) {
  double num = 0, den = 0;
  for (std::size_t k = 0; k < 3; ++k) {
    num += (255.0 - pixel[k]) * (255.0 - c[k]);
    den += (255.0 - c[k]) * (255.0 - c[k]);
  }
  const double coverage = den > 0 ? num / den : 0;
  if (coverage < 0.5 || coverage > 1.05) return false;
  for (std::size_t k = 0; k < 3; ++k)
    if (std::abs(pixel[k] - (255.0 - coverage * (255.0 - c[k]))) > 12.0) return false;
  return true;
}
// Pixels of ink of this colour in [x0, x1) x [y0, y1).
int count(const RgbImage& img, const Rgb& c, int x0, int x1, int y0, int y1) {
  int n = 0;
  for (int y = std::max(0, y0); y < std::min(img.height, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(img.width, x1); ++x) n += ink_of(img.at(x, y), c);
  return n;
}

// The plot area of panel p (inside its frame).
struct Area {
  int x0, x1, y0, y1;
};
Area plot_area(std::size_t p) {
  const int top = static_cast<int>(PlotLayout::panel_top(p));
  return {static_cast<int>(PlotLayout::left) + 2, static_cast<int>(PlotLayout::left + PlotLayout::plot_width) - 1, top + 2,
          top + static_cast<int>(PlotLayout::panel_height) - 1};
}
}  // namespace

TEST(PlotPng, ALineLiesOnTheRowItsValueMapsTo) {
  // One panel, values 0 then 1 then 0.5: the range [0, 1] padded 5 %, so 0.5 is the middle row.
  const std::vector<double> t{0, 1, 2, 3};
  PlotPanel panel{"test", "m", {{"half", {0.5, 0.5, 0.5, 0.5}, "#ff7f0e"}, {"edges", {0, 1, 0, 1}, "#2ca02c"}}};
  const RgbImage img = raster_plot("t", t, {panel});
  ASSERT_EQ(img.width, 1000);
  ASSERT_EQ(img.height, static_cast<int>(PlotLayout::height(1)));
  const double mid = PlotLayout::panel_top(0) + 0.5 * PlotLayout::panel_height;
  const Rgb orange{0xff, 0x7f, 0x0e};
  const Area a = plot_area(0);
  // Along the whole width (but where the green zig-zag crosses), at the middle row.
  EXPECT_GT(count(img, orange, a.x0, a.x1, static_cast<int>(mid) - 1, static_cast<int>(mid) + 2), 600);
  EXPECT_EQ(count(img, orange, a.x0, a.x1, a.y0, static_cast<int>(mid) - 3), 0);
  EXPECT_EQ(count(img, orange, a.x0, a.x1, static_cast<int>(mid) + 4, a.y1), 0);
  // The legend swatch sits right of the plot, the label's text is black.
  EXPECT_GT(count(img, orange, a.x1 + 8, a.x1 + 40, a.y0, a.y0 + 20), 20);
  EXPECT_GT(count(img, Rgb{0, 0, 0}, a.x1 + 38, 1000, a.y0, a.y0 + 20), 10);
}

TEST(PlotPng, WashoutPlotDecodesWithEachCurveInItsPanel) {
  const MotionSettings s =
      load_motion_settings(kSource / "calibration/platform.toml", kSource / "calibration/washout.toml");
  const OfflineRun run = run_offline(s, synthetic_profile("braking", 10.0, 0.01), 0.01);
  const auto path = temp_png("washout");
  ASSERT_EQ(plot_format(path), PlotFormat::png);
  write_plot(path, run, s);
  const RgbImage img = decode(path);
  std::filesystem::remove(path);
  ASSERT_EQ(img.width, 1000);
  ASSERT_EQ(img.height, static_cast<int>(PlotLayout::height(3)));
  const Rgb blue{0x1f, 0x77, 0xb4}, orange{0xff, 0x7f, 0x0e}, green{0x2c, 0xa0, 0x2c}, purple{0x94, 0x67, 0xbd},
      brown{0x8c, 0x56, 0x4b};
  const Area force = plot_area(0), tilt = plot_area(1), stroke = plot_area(2);
  // Specific force: fx (blue) drawn; no actuator's orange or brown there.
  EXPECT_GT(count(img, blue, force.x0, force.x1, force.y0, force.y1), 200);
  EXPECT_EQ(count(img, orange, force.x0, force.x1, force.y0, force.y1), 0);
  EXPECT_EQ(count(img, brown, force.x0, force.x1, force.y0, force.y1), 0);
  // Tilt: roll (green) and pitch (purple).
  EXPECT_GT(count(img, purple, tilt.x0, tilt.x1, tilt.y0, tilt.y1), 200);
  EXPECT_GT(count(img, green, tilt.x0, tilt.x1, tilt.y0, tilt.y1), 100);
  EXPECT_EQ(count(img, orange, tilt.x0, tilt.x1, tilt.y0, tilt.y1), 0);
  // Stroke: the actuators' colours, orange and brown among them.
  EXPECT_GT(count(img, orange, stroke.x0, stroke.x1, stroke.y0, stroke.y1), 100);
  EXPECT_GT(count(img, brown, stroke.x0, stroke.x1, stroke.y0, stroke.y1), 100);
  // The title is text, centred above the panels; the page beside it is blank.
  EXPECT_GT(count(img, Rgb{0, 0, 0}, 400, 600, 4, 30), 50);
  EXPECT_EQ(count(img, Rgb{0, 0, 0}, 0, 300, 4, 30), 0);
  // Braking pitches nose down (positive pitch, ISO): the purple curve reaches the upper half
  // of the tilt panel early in the run and is drawn in the left part of it.
  const int upper = tilt.y0 + (tilt.y1 - tilt.y0) / 2;
  EXPECT_GT(count(img, purple, tilt.x0, tilt.x0 + (tilt.x1 - tilt.x0) / 2, tilt.y0, upper), 20);
}

TEST(PlotPng, OnlySvgAndPngAreChosenByExtension) {
  EXPECT_EQ(plot_format("a/b.SVG"), PlotFormat::svg);
  EXPECT_EQ(plot_format("b.png"), PlotFormat::png);
  EXPECT_THROW(plot_format("b.jpg"), InputError);
  EXPECT_THROW(plot_format("b"), InputError);
}
