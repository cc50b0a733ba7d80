#pragma once
// Engineers' plots: stacked panels of time series over a shared time axis, written as SVG text
// (rendered to PNG by motion/png_plot.hpp), in the layout below.
#include <cstddef>
#include <string>
#include <vector>

namespace cabsim::motion {

struct PlotSeries {
  std::string label;
  std::vector<double> y;
  std::string colour = "#1f77b4";
  bool dashed = false;
};

struct PlotPanel {
  std::string title;
  std::string unit;
  std::vector<PlotSeries> series;
};

// The picture's layout in pixels (y down): panels stacked under the title, the legend to the
// right of each panel.
struct PlotLayout {
  static constexpr double width = 1000, panel_height = 220, left = 80, right = 200, top = 40, gap = 50;
  static constexpr double plot_width = width - left - right;
  static double height(std::size_t panels) { return top + static_cast<double>(panels) * (panel_height + gap); }
  static double panel_top(std::size_t index) { return top + static_cast<double>(index) * (panel_height + gap) + 20; }
};

// Panels share the time axis `t`. Returns the whole SVG document.
std::string svg_plot(const std::string& title, const std::vector<double>& t, const std::vector<PlotPanel>& panels);

}  // namespace cabsim::motion
