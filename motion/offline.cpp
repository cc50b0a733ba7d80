#include "motion/offline.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>

#include "motion/perceived.hpp"
#include "motion/png_plot.hpp"
#include "motion/svg_plot.hpp"
#include "sim/core/constants.hpp"
#include "sim/core/csv_table.hpp"
#include "sim/core/error.hpp"
#include "sim/core/error_text.hpp"
#include "sim/core/input_file.hpp"

namespace cabsim::motion {

namespace {
constexpr double kMaxInputSpan_s = 36000.0;  // as --duration's limit
}  // namespace

const std::vector<std::string>& profile_names() {
  static const std::vector<std::string> names{"step", "ramp", "sweep", "braking"};
  return names;
}

std::vector<InputSample> read_input_csv(const std::filesystem::path& path) {
  const CsvTable table = CsvTable::read(path, 256 * kMiB, "input file");
  // A cabsim session log's columns serve as well as the short names.
  const auto column = [&](std::initializer_list<const char*> names) -> std::optional<std::size_t> {
    for (const char* n : names)
      if (const auto c = table.column(n)) return c;
    return std::nullopt;
  };
  const std::array<std::optional<std::size_t>, 7> cols{column({"t"}),
                                                       column({"fx", "driver/fx", "vehicle/fx"}),
                                                       column({"fy", "driver/fy", "vehicle/fy"}),
                                                       column({"fz", "driver/fz", "vehicle/fz"}),
                                                       column({"p", "vehicle/p"}),
                                                       column({"q", "vehicle/q"}),
                                                       column({"r", "vehicle/r"})};
  static const std::array<const char*, 7> names{"t", "fx", "fy", "fz", "p", "q", "r"};
  for (std::size_t k = 0; k < 7; ++k)
    if (!cols[k]) table.fail_header(std::string("header lacks column '") + names[k] + "' (expected t,fx,fy,fz,p,q,r)");
  std::vector<InputSample> out;
  for (const CsvTable::Row& row : table.rows()) {
    std::array<double, 7> v{};
    for (std::size_t k = 0; k < 7; ++k) {
      const double bound = k == 0 ? 1e7 : k <= 3 ? 1000.0 : 100.0;
      v[k] = table.number(row, *cols[k], names[k], -bound, bound);
    }
    if (!out.empty() && v[0] <= out.back().t) table.fail(row, *cols[0], "time " + printable(row.fields[*cols[0]]) + " is not after the previous row's");
    // The run steps through every dt of the span, so a span of 1e7 s would run for hours.
    if (!out.empty() && v[0] - out.front().t > kMaxInputSpan_s)
      table.fail(row, *cols[0], "time " + printable(row.fields[*cols[0]]) + " is more than the limit of " +
                                    std::to_string(static_cast<int>(kMaxInputSpan_s)) + " s after the first row's");
    InputSample s;
    s.t = v[0];
    s.in.specific_force = Vec3(v[1], v[2], v[3]);
    s.in.angular_velocity = Vec3(v[4], v[5], v[6]);
    out.push_back(s);
  }
  if (out.empty()) throw InputError(table.file(), table.header_line() + 1, 0, "no data rows after the header");
  return out;
}

std::vector<InputSample> synthetic_profile(const std::string& name, double duration_s, double dt) {
  std::vector<InputSample> out;
  const auto n = static_cast<long>(std::floor(duration_s / dt + 1e-9)) + 1;
  double speed = 15.0;  // braking: m/s
  for (long k = 0; k < n; ++k) {
    InputSample s;
    s.t = static_cast<double>(k) * dt;
    double fx = 0, fy = 0, q = 0;
    if (name == "step") {
      fx = s.t >= 1.0 ? 2.0 : 0.0;
    } else if (name == "ramp") {
      fx = std::clamp((s.t - 1.0) / 5.0, 0.0, 1.0) * 3.0;
    } else if (name == "sweep") {
      // Logarithmic sweep: phase is the integral of 2π f(t).
      const double f0 = 0.1, f1 = 5.0, k_rate = std::log(f1 / f0) / duration_s;
      fy = std::sin(2 * std::numbers::pi * f0 * (std::exp(k_rate * s.t) - 1.0) / k_rate);
    } else if (name == "braking") {
      if (s.t >= 2.0 && speed > 0.0) {
        const double decel = 6.0 * std::min(1.0, (s.t - 2.0) / 0.3);  // brake pressure builds up
        fx = -decel;
        q = 0.05 * std::min(1.0, (s.t - 2.0) / 0.3) * std::exp(-(s.t - 2.0) / 0.5);  // body dives
        speed = std::max(0.0, speed - decel * dt);
      }
    } else {
      std::string list;
      for (const auto& p : profile_names()) list += (list.empty() ? "" : ", ") + p;
      throw InputError("--profile: '" + name + "' is not one of: " + list);
    }
    s.in.specific_force = Vec3(fx, fy, standard_gravity_mps2);
    s.in.angular_velocity = Vec3(0, q, 0);
    out.push_back(s);
  }
  return out;
}

OfflineRun run_offline(const MotionSettings& settings, const std::vector<InputSample>& samples, double dt) {
  MotionCueing cue(settings, dt);
  cue.envelope().engage();
  const WashoutInput rest;
  // Engage and fade the cue in before the recorded time starts.
  for (long k = 0; k < 1000000 && !(cue.frame().state == PlatformState::engaged && cue.envelope().blend() >= 1.0); ++k)
    cue.step(0.0, rest);
  OfflineRun run;
  if (samples.empty()) return run;
  std::size_t next = 0;
  InputSample held = samples.front();
  const double t0 = samples.front().t;
  const auto n = static_cast<long>(std::floor((samples.back().t - t0) / dt + 1e-9)) + 1;
  for (long k = 0; k < n; ++k) {
    const double t = t0 + static_cast<double>(k) * dt;
    while (next < samples.size() && samples[next].t <= t + 1e-9) held = samples[next++];
    const MotionFrame& f = cue.step(t, held.in);
    InputSample applied = held;
    applied.t = t;
    run.input.push_back(applied);
    run.frames.push_back(f);
  }
  if (const MpcStats* m = cue.mpc_stats()) run.mpc = *m;
  return run;
}

void write_output_csv(const std::filesystem::path& path, const OfflineRun& run) {
  std::ofstream out(path);
  if (!out) throw InputError(path.string(), 0, 0, "cannot write file");
  out << "t,x,y,z,roll,pitch,yaw,l1,l2,l3,l4,l5,l6,sf_x,sf_y,sf_z,w_x,w_y,w_z,state\n";
  out.precision(9);
  for (const MotionFrame& f : run.frames) {
    out << f.time_s << ',' << f.pose.x << ',' << f.pose.y << ',' << f.pose.z << ',' << f.pose.roll << ','
        << f.pose.pitch << ',' << f.pose.yaw;
    for (double l : f.lengths) out << ',' << l;
    for (int i = 0; i < 3; ++i) out << ',' << f.felt_specific_force[i];
    for (int i = 0; i < 3; ++i) out << ',' << f.felt_angular_velocity[i];
    out << ',' << static_cast<int>(f.state) << '\n';
  }
  if (!out) throw RuntimeFailure("writing " + path.string() + " failed");
}

namespace {
// The three panels of the washout plot: vehicle vs felt specific force; tilt angle and rate
// against the threshold; each actuator's use of its stroke.
// Perceived vehicle (dashed) and platform (solid) per axis, forces and rates in two panels.
void add_perceived_panels(const PerceivedComparison& c, std::vector<PlotPanel>& panels) {
  constexpr double kDeg = 180.0 / std::numbers::pi;
  static const char* colours[3] = {"#1f77b4", "#d62728", "#2ca02c"};
  PlotPanel force{"Perceived specific force (otoliths), vehicle vs platform", "model output, m/s^2 x gain", {}};
  PlotPanel rate{"Perceived angular velocity (canals), vehicle vs platform", "deg/s", {}};
  for (std::size_t axis = 0; axis < 6; ++axis) {
    const std::string name = PerceivedComparison::axis_names[axis];
    PlotSeries v{"vehicle " + name, {}, colours[axis % 3], true}, p{"platform " + name, {}, colours[axis % 3]};
    for (std::size_t k = 0; k < c.vehicle.size(); ++k) {
      const bool f = axis < 3;
      const auto i = static_cast<Eigen::Index>(axis % 3);
      v.y.push_back(f ? c.vehicle[k].specific_force[i] : c.vehicle[k].angular_velocity[i] * kDeg);
      p.y.push_back(f ? c.platform[k].specific_force[i] : c.platform[k].angular_velocity[i] * kDeg);
    }
    (axis < 3 ? force : rate).series.push_back(v);
    (axis < 3 ? force : rate).series.push_back(p);
  }
  panels.push_back(force);
  panels.push_back(rate);
}

std::vector<PlotPanel> washout_panels(const OfflineRun& run, const MotionSettings& settings, std::vector<double>& t) {
  constexpr double kDeg = 180.0 / std::numbers::pi;
  PlotPanel force{"Specific force, vehicle vs felt", "m/s^2", {}};
  PlotPanel tilt{"Platform roll and pitch (tilt) and their rate vs the threshold", "deg, deg/s", {}};
  PlotPanel stroke{"Actuator stroke used", "0 = retracted, 1 = extended", {}};
  PlotSeries vx{"vehicle fx", {}, "#1f77b4", true}, fx{"felt fx", {}, "#1f77b4"}, vy{"vehicle fy", {}, "#d62728", true},
      fy{"felt fy", {}, "#d62728"};
  PlotSeries roll{"roll", {}, "#2ca02c"}, pitch{"pitch", {}, "#9467bd"}, roll_rate{"roll rate", {}, "#2ca02c", true},
      pitch_rate{"pitch rate", {}, "#9467bd", true};
  const double limit = settings.washout.tilt.rate_limit * kDeg;
  PlotSeries hi{"+rate threshold", {}, "#000000", true}, lo{"-rate threshold", {}, "#000000", true};
  static const char* colours[6] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"};
  std::vector<PlotSeries> legs;
  for (int i = 0; i < 6; ++i) legs.push_back({"actuator " + std::to_string(i + 1), {}, colours[i]});
  const auto& g = settings.geometry;
  for (std::size_t k = 0; k < run.frames.size(); ++k) {
    const MotionFrame& f = run.frames[k];
    t.push_back(f.time_s);
    vx.y.push_back(run.input[k].in.specific_force.x());
    vy.y.push_back(run.input[k].in.specific_force.y());
    fx.y.push_back(f.felt_specific_force.x());
    fy.y.push_back(f.felt_specific_force.y());
    roll.y.push_back(f.pose.roll * kDeg);
    pitch.y.push_back(f.pose.pitch * kDeg);
    const MotionFrame& prev = run.frames[k == 0 ? 0 : k - 1];
    const double dt = k == 0 ? 1.0 : f.time_s - prev.time_s;
    roll_rate.y.push_back((f.pose.roll - prev.pose.roll) / dt * kDeg);
    pitch_rate.y.push_back((f.pose.pitch - prev.pose.pitch) / dt * kDeg);
    hi.y.push_back(limit);
    lo.y.push_back(-limit);
    for (std::size_t i = 0; i < 6; ++i)
      legs[i].y.push_back((f.lengths[i] - g.min_length) / (g.max_length - g.min_length));
  }
  force.series = {vx, fx, vy, fy};
  tilt.series = {roll, pitch, roll_rate, pitch_rate, hi, lo};
  stroke.series = legs;
  return {force, tilt, stroke};
}
}  // namespace

void write_plot_svg(const std::filesystem::path& path, const OfflineRun& run, const MotionSettings& settings,
                    const PerceivedComparison* perceived) {
  std::vector<double> t;
  std::vector<PlotPanel> panels = washout_panels(run, settings, t);
  if (perceived) add_perceived_panels(*perceived, panels);
  std::ofstream out(path);
  if (!out) throw InputError(path.string(), 0, 0, "cannot write file");
  out << svg_plot("cabsim washout", t, panels);
  if (!out) throw RuntimeFailure("writing " + path.string() + " failed");
}

void write_plot_png(const std::filesystem::path& path, const OfflineRun& run, const MotionSettings& settings,
                    const PerceivedComparison* perceived) {
  std::vector<double> t;
  std::vector<PlotPanel> panels = washout_panels(run, settings, t);
  if (perceived) add_perceived_panels(*perceived, panels);
  write_png_plot(path, "cabsim washout", t, panels);
}

void write_plot(const std::filesystem::path& path, const OfflineRun& run, const MotionSettings& settings,
                const PerceivedComparison* perceived) {
  if (plot_format(path) == PlotFormat::png) write_plot_png(path, run, settings, perceived);
  else write_plot_svg(path, run, settings, perceived);
}

PlotFormat plot_format(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".svg") return PlotFormat::svg;
  if (ext == ".png") return PlotFormat::png;
  throw InputError("--plot " + path.string() + ": the picture's format is chosen by its extension: .svg or .png");
}

}  // namespace cabsim::motion
