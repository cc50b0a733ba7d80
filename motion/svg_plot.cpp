#include "motion/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace cabsim::motion {

namespace {
struct PlotRange {
  double lo = -1, hi = 1;
};

// Tick labels: 4 significant digits.
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// A panel's value range: its finite values, padded 5 % each side ([-1, 1] when it has none).
PlotRange panel_range(const PlotPanel& panel) {
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& series : panel.series)
    for (double v : series.y)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!std::isfinite(lo)) lo = -1, hi = 1;
  if (hi - lo < 1e-12) lo -= 0.5, hi += 0.5;
  const double pad = 0.05 * (hi - lo);
  return {lo - pad, hi + pad};
}

// At most ~2000 points a line: a 10 ms log of an hour stays a readable picture.
std::size_t plot_stride(std::size_t points) { return std::max<std::size_t>(1, points / 2000); }

constexpr double kWidth = PlotLayout::width, kPanelHeight = PlotLayout::panel_height, kLeft = PlotLayout::left;

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}
}  // namespace

std::string svg_plot(const std::string& title, const std::vector<double>& t, const std::vector<PlotPanel>& panels) {
  const double height = PlotLayout::height(panels.size());
  const double plot_w = PlotLayout::plot_width;
  const double t0 = t.empty() ? 0.0 : t.front();
  const double t1 = t.empty() ? 1.0 : std::max(t.back(), t0 + 1e-9);
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kWidth << "\" height=\"" << height
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << kWidth / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"16\">" << escape(title) << "</text>\n";
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const PlotPanel& panel = panels[p];
    const double top = PlotLayout::panel_top(p);
    const PlotRange range = panel_range(panel);
    const double lo = range.lo, hi = range.hi;
    const auto x_of = [&](double tt) { return kLeft + (tt - t0) / (t1 - t0) * plot_w; };
    const auto y_of = [&](double v) { return top + (hi - v) / (hi - lo) * kPanelHeight; };
    s << "<text x=\"" << kLeft << "\" y=\"" << top - 6 << "\" font-weight=\"bold\">" << escape(panel.title) << " ["
      << escape(panel.unit) << "]</text>\n";
    s << "<rect x=\"" << kLeft << "\" y=\"" << top << "\" width=\"" << plot_w << "\" height=\"" << kPanelHeight
      << "\" fill=\"none\" stroke=\"#888\"/>\n";
    for (int k = 0; k <= 4; ++k) {  // grid and tick labels
      const double v = lo + (hi - lo) * k / 4.0;
      const double tt = t0 + (t1 - t0) * k / 4.0;
      s << "<line x1=\"" << kLeft << "\" x2=\"" << kLeft + plot_w << "\" y1=\"" << y_of(v) << "\" y2=\"" << y_of(v)
        << "\" stroke=\"#eee\"/>\n<text x=\"" << kLeft - 6 << "\" y=\"" << y_of(v) + 4 << "\" text-anchor=\"end\">"
        << num(v) << "</text>\n<text x=\"" << x_of(tt) << "\" y=\"" << top + kPanelHeight + 16
        << "\" text-anchor=\"middle\">" << num(tt) << " s</text>\n";
    }
    if (lo < 0 && hi > 0)
      s << "<line x1=\"" << kLeft << "\" x2=\"" << kLeft + plot_w << "\" y1=\"" << y_of(0) << "\" y2=\"" << y_of(0)
        << "\" stroke=\"#aaa\"/>\n";
    for (std::size_t k = 0; k < panel.series.size(); ++k) {
      const PlotSeries& series = panel.series[k];
      s << "<polyline fill=\"none\" stroke=\"" << series.colour << "\" stroke-width=\"1.5\""
        << (series.dashed ? " stroke-dasharray=\"6,4\"" : "") << " points=\"";
      const std::size_t n = std::min(series.y.size(), t.size());
      const std::size_t stride = plot_stride(n);
      for (std::size_t i = 0; i < n; i += stride)
        if (std::isfinite(series.y[i])) s << num(x_of(t[i])) << "," << num(y_of(series.y[i])) << " ";
      s << "\"/>\n";
      const double ly = top + 14 + 16 * static_cast<double>(k);
      s << "<line x1=\"" << kLeft + plot_w + 10 << "\" x2=\"" << kLeft + plot_w + 34 << "\" y1=\"" << ly - 4
        << "\" y2=\"" << ly - 4 << "\" stroke=\"" << series.colour << "\" stroke-width=\"2\""
        << (series.dashed ? " stroke-dasharray=\"6,4\"" : "") << "/>\n<text x=\"" << kLeft + plot_w + 40 << "\" y=\""
        << ly << "\">" << escape(series.label) << "</text>\n";
    }
  }
  s << "</svg>\n";
  return s.str();
}

}  // namespace cabsim::motion
