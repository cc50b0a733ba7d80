#pragma once
// The engineers' plot as a PNG: the SVG document of motion/svg_plot.hpp rendered by librsvg onto
// a cairo image surface (its fonts through Pango and fontconfig), written by cairo. One picture,
// drawn once: the PNG is exactly what a browser shows of the SVG, at one pixel per SVG unit.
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

// The picture svg_plot() describes, rendered.
RgbImage raster_plot(const std::string& title, const std::vector<double>& t, const std::vector<PlotPanel>& panels);

// The same written as a PNG; RuntimeFailure when it cannot be rendered or written.
void write_png_plot(const std::filesystem::path& path, const std::string& title, const std::vector<double>& t,
                    const std::vector<PlotPanel>& panels);

}  // namespace cabsim::motion
