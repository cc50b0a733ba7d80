#include "sim/session/exercise_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace cabsim::session {

namespace {

std::string esc(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;  // the page's attributes are in single quotes
      default: out += c;
    }
  }
  return out;
}

std::string num(double v, int decimals = 1) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// Blue (slow) through green to red (fast).
std::string speed_colour(double v, double vmax) {
  const double f = vmax > 0 ? std::clamp(v / vmax, 0.0, 1.0) : 0.0;
  const int r = static_cast<int>(255 * std::clamp(2 * f - 1, 0.0, 1.0));
  const int b = static_cast<int>(255 * std::clamp(1 - 2 * f, 0.0, 1.0));
  const int g = 255 - r - b;
  char buf[16];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", r, g < 0 ? 0 : g, b);
  return buf;
}

struct Box {
  double x0, x1, y0, y1;
};

// One object's footprint at (x, y, yaw): a circle for the round ones, else a rotated rectangle.
template <class Px, class Py>
std::string footprint_svg(const nlohmann::json& obj, double x, double y, double yaw, double scale, Px px, Py py,
                          const std::string& style) {
  const double l = std::max(obj.value("length", 0.3) * scale, 3.0), w = std::max(obj.value("width", 0.3) * scale, 3.0);
  const std::string kind = obj.value("kind", "");
  std::ostringstream o;
  if (kind == "cone" || kind == "barrel" || kind == "post")
    o << "<circle cx='" << num(px(x)) << "' cy='" << num(py(y)) << "' r='" << num(0.5 * std::max(l, w)) << "' " << style << "/>";
  else
    o << "<rect x='" << num(-0.5 * l) << "' y='" << num(-0.5 * w) << "' width='" << num(l) << "' height='" << num(w)
      << "' transform='translate(" << num(px(x)) << " " << num(py(y)) << ") rotate(" << num(-yaw * 180.0 / M_PI) << ")' "
      << style << "/>";
  return o.str();
}

std::string map_svg(const std::vector<TrackSample>& track, const nlohmann::json& events, const nlohmann::json& zones,
                    const nlohmann::json& routes, const nlohmann::json& objects) {
  const double w = 640, h = 480, pad = 20;
  Box b{1e300, -1e300, 1e300, -1e300};
  double vmax = 0.1;
  for (const auto& s : track) {
    b.x0 = std::min(b.x0, s.x), b.x1 = std::max(b.x1, s.x), b.y0 = std::min(b.y0, s.y), b.y1 = std::max(b.y1, s.y);
    vmax = std::max(vmax, std::fabs(s.speed));
  }
  for (const auto& z : zones)
    for (const auto& p : z.value("points", nlohmann::json::array())) {
      const double x = p[0].get<double>(), y = p[1].get<double>();
      b.x0 = std::min(b.x0, x), b.x1 = std::max(b.x1, x), b.y0 = std::min(b.y0, y), b.y1 = std::max(b.y1, y);
    }
  for (const auto& obj : objects)
    for (const char* k : {"x", "end_x"}) b.x0 = std::min(b.x0, obj.value(k, 0.0)), b.x1 = std::max(b.x1, obj.value(k, 0.0));
  for (const auto& obj : objects)
    for (const char* k : {"y", "end_y"}) b.y0 = std::min(b.y0, obj.value(k, 0.0)), b.y1 = std::max(b.y1, obj.value(k, 0.0));
  if (b.x0 > b.x1) b = {0, 1, 0, 1};
  // The routes are drawn only where the track is: a lap of a long loop shows the part driven.
  const double span = std::max({b.x1 - b.x0, b.y1 - b.y0, 10.0});
  const double scale = std::min((w - 2 * pad) / span, (h - 2 * pad) / span);
  const double cx = 0.5 * (b.x0 + b.x1), cy = 0.5 * (b.y0 + b.y1);
  auto px = [&](double x) { return w / 2 + (x - cx) * scale; };
  auto py = [&](double y) { return h / 2 - (y - cy) * scale; };  // north up
  std::ostringstream o;
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w << "' height='" << h << "' class='map'>\n";
  o << "<rect width='100%' height='100%' fill='#f4f4ef'/>\n";
  for (const auto& z : zones) {
    o << "<polygon fill='#dde' fill-opacity='0.5' stroke='#99a' points='";
    for (const auto& p : z.value("points", nlohmann::json::array()))
      o << num(px(p[0].get<double>())) << "," << num(py(p[1].get<double>())) << " ";
    o << "'><title>" << esc(z.value("name", "")) << "</title></polygon>\n";
  }
  for (const auto& r : routes) {  // the lane, at its width
    const auto& pts = r.value("points", nlohmann::json::array());
    o << "<poly" << (r.value("closed", false) ? "gon" : "line") << " fill='none' stroke='#ccc' stroke-opacity='0.7' "
      << "stroke-linejoin='round' stroke-width='" << num(std::max(1.0, r.value("width_m", 3.5) * scale)) << "' points='";
    for (const auto& p : pts) o << num(px(p[0].get<double>())) << "," << num(py(p[1].get<double>())) << " ";
    o << "'><title>route " << esc(r.value("name", "")) << "</title></poly" << (r.value("closed", false) ? "gon" : "line")
      << ">\n";
  }
  for (std::size_t i = 1; i < track.size(); ++i)
    o << "<line x1='" << num(px(track[i - 1].x)) << "' y1='" << num(py(track[i - 1].y)) << "' x2='" << num(px(track[i].x))
      << "' y2='" << num(py(track[i].y)) << "' stroke='" << speed_colour(std::fabs(track[i].speed), vmax)
      << "' stroke-width='3'/>\n";
  for (const auto& obj : objects) {
    const bool hit = obj.value("hit", false);
    const double x = obj.value("x", 0.0), y = obj.value("y", 0.0), ex = obj.value("end_x", x), ey = obj.value("end_y", y);
    o << "<g class='object" << (hit ? " hit" : "") << "'><title>" << esc(obj.value("name", "")) << (hit ? " (hit)" : "")
      << "</title>";
    if (std::hypot(ex - x, ey - y) > 0.25)  // moved: where it stood, and the way it went
      o << footprint_svg(obj, x, y, obj.value("yaw", 0.0), scale, px, py, "fill='none' stroke='#888' stroke-dasharray='3 2'")
        << "<line x1='" << num(px(x)) << "' y1='" << num(py(y)) << "' x2='" << num(px(ex)) << "' y2='" << num(py(ey))
        << "' stroke='#888'/>";
    const std::string fill = obj.value("kind", "") == "cone" ? "#f80" : "#777";
    o << footprint_svg(obj, ex, ey, obj.value("end_yaw", 0.0), scale, px, py,
                       "fill='" + fill + "' stroke='" + (hit ? "#c00" : "#333") + "' stroke-width='" + (hit ? "2" : "1") + "'")
      << "</g>\n";
  }
  int n = 0;
  for (const auto& e : events) {
    ++n;
    const double x = px(e.value("x", 0.0)), y = py(e.value("y", 0.0));
    o << "<circle cx='" << num(x) << "' cy='" << num(y) << "' r='7' fill='none' stroke='#c00' stroke-width='2'/>"
      << "<text x='" << num(x + 9) << "' y='" << num(y - 6) << "' fill='#c00' font-size='13'>" << n << "</text>\n";
  }
  o << "<text x='" << pad << "' y='" << h - 4 << "' font-size='11'>speed: blue 0 m/s, red " << num(vmax)
    << " m/s; scale " << num(span) << " m across</text>\n</svg>\n";
  return o.str();
}

std::string plot_svg(const std::vector<TrackSample>& track, const nlohmann::json& events, const std::string& label,
                     const std::vector<std::pair<std::string, double TrackSample::*>>& series,
                     const std::vector<std::string>& colours) {
  const double w = 640, h = 160, pad = 30;
  double t1 = track.empty() ? 1.0 : std::max(track.back().t, 1e-3), lo = 0.0, hi = 1.0;
  for (const auto& s : track)
    for (const auto& [name, field] : series) lo = std::min(lo, s.*field), hi = std::max(hi, s.*field);
  auto px = [&](double t) { return pad + t / t1 * (w - 2 * pad); };
  auto py = [&](double v) { return h - pad / 2 - (v - lo) / (hi - lo) * (h - pad); };
  std::ostringstream o;
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w << "' height='" << h << "' class='plot'>\n";
  o << "<rect width='100%' height='100%' fill='#fafafa'/>\n";
  o << "<line x1='" << pad << "' x2='" << w - pad << "' y1='" << num(py(0)) << "' y2='" << num(py(0))
    << "' stroke='#bbb'/>\n";
  int n = 0;
  for (const auto& e : events) {  // numbered as in the table and on the map
    const double x = px(e.value("t", 0.0));
    o << "<line x1='" << num(x) << "' x2='" << num(x) << "' y1='0' y2='" << h << "' stroke='#c00' stroke-dasharray='3,3'/>"
      << "<text x='" << num(x + 2) << "' y='" << h - 4 << "' fill='#c00' font-size='11'>" << ++n << "</text>\n";
  }
  for (std::size_t k = 0; k < series.size(); ++k) {
    o << "<polyline fill='none' stroke='" << colours[k % colours.size()] << "' stroke-width='1.5' points='";
    for (const auto& s : track) o << num(px(s.t)) << "," << num(py(s.*(series[k].second))) << " ";
    o << "'/>\n";
  }
  o << "<text x='" << pad << "' y='12' font-size='12'>" << esc(label) << " (";
  for (std::size_t k = 0; k < series.size(); ++k)
    o << (k ? ", " : "") << "<tspan fill='" << colours[k % colours.size()] << "'>" << esc(series[k].first) << "</tspan>";
  o << "; " << num(lo) << " .. " << num(hi) << "; 0 .. " << num(t1) << " s)</text>\n</svg>\n";
  return o.str();
}

}  // namespace

TrackRecorder::TrackRecorder(const SignalTable& signals, int every)
    : signals_(signals),
      every_(std::max(1, every)),
      x_(signals.resolve("vehicle/x")),
      y_(signals.resolve("vehicle/y")),
      speed_(signals.resolve("vehicle/speed")),
      throttle_(signals.resolve("input/throttle")),
      brake_(signals.resolve("input/brake")),
      steer_(signals.resolve("input/steer")),
      fx_(signals.resolve("vehicle/fx")) {}

void TrackRecorder::on_external_step(const StepContext& ctx) {
  if (ctx.step % every_ != 0) return;
  samples_.push_back({ctx.time_s, signals_.value(x_), signals_.value(y_), signals_.value(speed_), signals_.value(throttle_),
                      signals_.value(brake_), signals_.value(steer_), signals_.value(fx_)});
}

std::string exercise_report_html(const nlohmann::json& ex, const std::vector<TrackSample>& track,
                                 const std::string& title, const nlohmann::json& objects, const std::string& trainee) {
  const nlohmann::json events = ex.value("events", nlohmann::json::array());
  const bool passed = ex.value("passed", false);
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>" << esc(ex.value("title", title)) << "</title>\n"
    << "<style>body{font-family:sans-serif;margin:2em;max-width:700px}.pass{color:#080}.fail{color:#c00}"
       "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:3px 8px;text-align:left}</style>\n"
    << "</head><body>\n";
  o << "<h1>" << esc(ex.value("title", title)) << "</h1>\n";
  if (!trainee.empty()) o << "<p class='trainee'>Trainee: <b>" << esc(trainee) << "</b></p>\n";
  o << "<p>Scenario: " << esc(title) << "</p>\n";
  o << "<h2 class='" << (passed ? "pass" : "fail") << "'>Score " << num(ex.value("score", 0.0), 0) << " of "
    << num(ex.value("start_score", 100.0), 0) << " (pass mark " << num(ex.value("pass_mark", 0.0), 0) << "): "
    << (passed ? "passed" : "not passed") << "</h2>\n";
  if (!ex.value("completed", true)) o << "<p class='fail'>The task was not completed.</p>\n";
  if (ex.value("scored_from_recording", false)) o << "<p>Score and penalties as recorded during the session.</p>\n";
  if (events.empty()) {
    o << "<p>No penalties.</p>\n";
  } else {
    o << "<table><tr><th>#</th><th>time (s)</th><th>what</th><th>penalty</th><th>place (x, y m)</th></tr>\n";
    int n = 0;
    for (const auto& e : events)
      o << "<tr><td>" << ++n << "</td><td>" << num(e.value("t", 0.0), 2) << "</td><td>" << esc(e.value("what", ""))
        << "</td><td>" << num(e.value("penalty", 0.0), 0) << "</td><td>" << num(e.value("x", 0.0)) << ", "
        << num(e.value("y", 0.0)) << "</td></tr>\n";
    o << "</table>\n";
  }
  const nlohmann::json messages = ex.value("messages", nlohmann::json::array());
  if (!messages.empty()) {
    o << "<h3>Instructions given</h3><ul>\n";
    for (const auto& m : messages) o << "<li>" << num(m.value("t", 0.0), 1) << " s: " << esc(m.value("text", "")) << "</li>\n";
    o << "</ul>\n";
  }
  o << "<h3>Track</h3>\n"
    << map_svg(track, events, ex.value("zones", nlohmann::json::array()), ex.value("routes", nlohmann::json::array()),
               objects);
  o << "<h3>Over time</h3>\n";
  o << plot_svg(track, events, "speed m/s", {{"speed", &TrackSample::speed}}, {"#06c"});
  o << plot_svg(track, events, "pedals and steering",
                {{"throttle", &TrackSample::throttle}, {"brake", &TrackSample::brake}, {"steer", &TrackSample::steer}},
                {"#080", "#c00", "#888"});
  o << plot_svg(track, events, "felt longitudinal acceleration m/s^2", {{"fx", &TrackSample::fx}}, {"#a50"});
  o << "</body></html>\n";
  return o.str();
}

nlohmann::json report_objects(const std::vector<ObjectDef>& objects, const SignalTable& signals) {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const ObjectDef& d = objects[i];
    const std::string n = "object/" + std::to_string(i) + "/";
    auto v = [&](const char* what) { return signals.value(signals.resolve(n + what)); };
    out.push_back({{"name", d.name}, {"kind", object_kind_name(d.kind)}, {"length", d.size_m[0]}, {"width", d.size_m[1]},
                   {"x", d.x_m}, {"y", d.y_m}, {"yaw", d.yaw_rad}, {"end_x", v("x")}, {"end_y", v("y")},
                   {"end_yaw", v("yaw")}, {"hit", v("hit") != 0.0}});
  }
  return out;
}

}  // namespace cabsim::session
