#pragma once
// A small SVG writer for engineers' plots: stacked panels of time series, written as text.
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

// Panels share the time axis `t`. Returns the whole SVG document.
std::string svg_plot(const std::string& title, const std::vector<double>& t, const std::vector<PlotPanel>& panels);

}  // namespace cabsim::motion
