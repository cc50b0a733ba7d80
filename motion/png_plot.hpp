#pragma once
// The engineers' plot (motion/svg_plot.hpp) rasterised to a PNG: the SVG's layout, grid, tick
// labels, anti-aliased lines (1.5 px, dashed where the SVG dashes) and legend, drawn here and
// written with libpng. Text uses a built-in 5x7 bitmap font of upper-case letters, digits and the
// usual signs (labels are shown in capitals): a picture for an engineer, not typography — and no
// font library or file to find at run time.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "motion/svg_plot.hpp"

namespace cabsim::motion {

struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // row-major, 3 bytes a pixel
  std::array<std::uint8_t, 3> at(int x, int y) const {
    const std::size_t i = 3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x));
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

// The same picture svg_plot() describes. Colours "#rrggbb"; anything else draws black.
RgbImage raster_plot(const std::string& title, const std::vector<double>& t, const std::vector<PlotPanel>& panels);

// 8-bit RGB PNG; RuntimeFailure when the file cannot be written.
void write_png(const std::filesystem::path& path, const RgbImage& image);

}  // namespace cabsim::motion
