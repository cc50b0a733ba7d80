#include "motion/cli.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <fstream>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "motion/link.hpp"
#include "motion/offline.hpp"
#include "motion/perceived.hpp"
#include "motion/settings.hpp"
#include "motion/stewart.hpp"
#include "sim/core/cli_support.hpp"
#include "sim/core/config.hpp"
#include "sim/core/error.hpp"
#include "sim/core/paths.hpp"
#include "sim/core/text_file.hpp"

namespace cabsim {

namespace {
using namespace cabsim::motion;

struct Options {
  std::string geometry = "calibration/platform.toml";
  std::string params = "calibration/washout.toml";
  std::string pose = "0,0,0,0,0,0";
  std::string lengths;
  std::string in, out, plot, profile = "braking", listen = "udp:127.0.0.1:5600", report, summary;
  std::string algorithm;  // empty: washout.toml's [cueing] algorithm
  bool perceived = false;
  double duration = 20.0, dt = 0.01, rate = 100.0;
};

PlatformGeometry geometry_of(const std::string& path) { return load_platform_geometry(resolve_content_path(path)); }

void stewart_ik(const Options& o) {
  const PlatformGeometry g = geometry_of(o.geometry);
  const auto v = parse_number_list(o.pose, 6, "--pose x,y,z,roll,pitch,yaw");
  const Lengths l = inverse_kinematics(g, Pose{v[0], v[1], v[2], v[3], v[4], v[5]});
  std::cout << nlohmann::json{{"lengths", l}, {"within_limits", within_limits(g, l)}}.dump() << "\n";
}

void stewart_fk(const Options& o) {
  const PlatformGeometry g = geometry_of(o.geometry);
  if (o.lengths.empty()) throw InputError("--lengths l1,...,l6 is required");
  const auto v = parse_number_list(o.lengths, 6, "--lengths");
  for (double l : v)
    if (l <= 0.0) throw InputError("--lengths: every length must be > 0 m");
  const ForwardResult fk = forward_kinematics(g, Lengths{v[0], v[1], v[2], v[3], v[4], v[5]});
  if (!fk.converged)
    throw InputError("--lengths: no platform pose has these lengths (Newton stopped at residual " +
                     std::to_string(fk.residual) + " m)");
  const auto p = fk.pose.vector();
  std::cout << nlohmann::json{{"pose", {p[0], p[1], p[2], p[3], p[4], p[5]}},
                              {"iterations", fk.iterations},
                              {"residual", fk.residual}}
                   .dump()
            << "\n";
}

// The MPC's solves: how many fell back, and the distribution of their wall time.
nlohmann::json mpc_json(const MpcStats& m) {
  std::vector<double> t = m.solve_s;
  std::sort(t.begin(), t.end());
  const auto q = [&](double share) {
    return t.empty() ? 0.0 : 1000.0 * t[std::min(t.size() - 1, static_cast<std::size_t>(share * static_cast<double>(t.size())))];
  };
  return {{"solves", m.solves}, {"fallbacks", m.fallbacks}, {"late", m.late}, {"max_iterations", m.max_iterations},
          {"solve_ms", {{"p50", q(0.5)}, {"p90", q(0.9)}, {"p99", q(0.99)}, {"max", t.empty() ? 0.0 : 1000.0 * t.back()}}}};
}

// What the safety envelope had to do: breaches (a leg outside the usable stroke or faster than its
// limit, or the platform e-stopped or faulted: none should ever happen) and the steps on which a leg
// was in the soft zone, where the envelope bends the command.
nlohmann::json envelope_json(const OfflineRun& run, const MotionSettings& s) {
  const auto& g = s.geometry;
  const double lo = g.min_length + s.safety.end_margin, hi = g.max_length - s.safety.end_margin;
  long breaches = 0, soft = 0;
  for (const MotionFrame& f : run.frames) {
    bool breach = f.state == PlatformState::estop || f.state == PlatformState::fault, bent = false;
    for (std::size_t i = 0; i < 6; ++i) {
      breach = breach || f.lengths[i] < lo - 1e-9 || f.lengths[i] > hi + 1e-9 || std::abs(f.velocities[i]) > g.max_speed + 1e-9;
      bent = bent || f.lengths[i] < lo + s.safety.soft_zone || f.lengths[i] > hi - s.safety.soft_zone;
    }
    breaches += breach ? 1 : 0;
    soft += bent ? 1 : 0;
  }
  return {{"breaches", breaches}, {"soft_zone_steps", soft}};
}

void washout(const Options& o) {
  MotionSettings s;
  s.geometry = load_platform_geometry(resolve_content_path(o.geometry), &s.safety);
  s.washout = read_washout_params(read_toml_file(resolve_content_path(o.params)), &s.cueing);
  if (o.algorithm == "mpc") s.cueing.algorithm = CueingAlgorithm::mpc;
  else if (o.algorithm == "classical") s.cueing.algorithm = CueingAlgorithm::classical;
  else if (!o.algorithm.empty()) throw InputError("--algorithm: '" + o.algorithm + "' is not one of: classical, mpc");
  if (!(o.dt > 0.0005 && o.dt <= 0.1)) throw InputError("--dt: allowed range [0.0005, 0.1] s");
  if (!(o.duration > 0 && o.duration <= 36000)) throw InputError("--duration: allowed range (0, 36000] s");
  const auto samples = o.in.empty() ? synthetic_profile(o.profile, o.duration, o.dt) : read_input_csv(o.in);
  if (!o.plot.empty()) plot_format(o.plot);  // a bad extension is refused before the run
  const OfflineRun run = run_offline(s, samples, o.dt);
  std::optional<PerceivedComparison> perceived;
  if (o.perceived) perceived = compare_perceived(run, s, o.dt);
  if (!o.out.empty()) write_output_csv(o.out, run);
  if (!o.plot.empty()) write_plot(o.plot, run, s, perceived ? &*perceived : nullptr);
  // A short summary on stdout, so a run without --out still says something useful.
  double max_tilt_rate = 0, max_stroke = 0, min_stroke = 1;
  const auto& g = s.geometry;
  for (std::size_t k = 1; k < run.frames.size(); ++k) {
    const auto& a = run.frames[k - 1].pose;
    const auto& b = run.frames[k].pose;
    max_tilt_rate = std::max({max_tilt_rate, std::abs(b.roll - a.roll) / o.dt, std::abs(b.pitch - a.pitch) / o.dt});
    for (double l : run.frames[k].lengths) {
      const double u = (l - g.min_length) / (g.max_length - g.min_length);
      max_stroke = std::max(max_stroke, u);
      min_stroke = std::min(min_stroke, u);
    }
  }
  nlohmann::json summary{{"steps", run.frames.size()},
                         {"max_angle_rate_deg_s", max_tilt_rate * 180.0 / 3.14159265358979323846},
                         {"tilt_rate_limit_deg_s", s.washout.tilt.rate_limit * 180.0 / 3.14159265358979323846},
                         {"stroke_used", {min_stroke, max_stroke}},
                         {"final_state", static_cast<int>(run.frames.empty() ? 0 : static_cast<int>(run.frames.back().state))}};
  summary["algorithm"] = algorithm_name(s.cueing.algorithm);
  summary["envelope"] = envelope_json(run, s);
  if (run.mpc) summary["mpc"] = mpc_json(*run.mpc);
  if (perceived) {
    summary["perceived"] = perceived_json(*perceived);
    summary["workspace_used"] = perceived->workspace_used;
  }
  const std::string text = summary.dump();
  std::cout << text << "\n";
  if (!o.summary.empty()) write_text_file_checked(o.summary, text + "\n");
}

void platform_sim(const Options& o) {
  LinkCheckLimits limits;
  limits.geometry = geometry_of(o.geometry);
  if (!(o.rate > 0 && o.rate <= 10000)) throw InputError("--rate: allowed range (0, 10000] Hz");
  if (!(o.duration > 0 && o.duration <= 86400)) throw InputError("--duration: allowed range (0, 86400] s");
  limits.period_s = 1.0 / o.rate;
  const LinkReport r = run_platform_sim(o.listen, limits, o.duration);
  const std::string json = r.to_json();
  std::cout << json << "\n";
  if (!o.report.empty()) {
    std::ofstream f(o.report);
    f << json << "\n";
    if (!f) throw RuntimeFailure("cannot write " + o.report);
  }
}
}  // namespace

void register_motion_commands(CLI::App& app) {
  auto o = std::make_shared<Options>();
  CLI::App* stewart = app.add_subcommand("stewart", "Stewart platform kinematics");
  stewart->require_subcommand(1);
  CLI::App* ik = stewart->add_subcommand("ik", "actuator lengths of a pose");
  ik->add_option("--geometry", o->geometry, "platform file")->capture_default_str();
  ik->add_option("--pose", o->pose, "x,y,z,roll,pitch,yaw (m, rad)")->capture_default_str();
  ik->callback([o]() { stewart_ik(*o); });
  CLI::App* fk = stewart->add_subcommand("fk", "pose of six actuator lengths (Newton iteration)");
  fk->add_option("--geometry", o->geometry, "platform file")->capture_default_str();
  fk->add_option("--lengths", o->lengths, "l1,...,l6 (m)")->required();
  fk->callback([o]() { stewart_fk(*o); });

  CLI::App* w = app.add_subcommand("washout", "run the washout offline on a recording or a synthetic profile");
  w->add_option("--params", o->params, "washout tuning file")->capture_default_str();
  w->add_option("--geometry", o->geometry, "platform file")->capture_default_str();
  w->add_option("--in", o->in, "input CSV t,fx,fy,fz,p,q,r (or a session log)");
  w->add_option("--profile", o->profile, "synthetic input without --in: step, ramp, sweep, braking")->capture_default_str();
  w->add_option("--duration", o->duration, "synthetic profile length, s")->capture_default_str();
  w->add_option("--dt", o->dt, "step, s")->capture_default_str();
  w->add_option("--out", o->out, "output CSV");
  w->add_option("--plot", o->plot, "plot, .svg or .png by the extension (vehicle vs felt force, tilt vs threshold, stroke used)");
  w->add_option("--algorithm", o->algorithm, "classical or mpc (default: washout.toml's [cueing] algorithm)");
  w->add_flag("--perceived", o->perceived,
              "judge by the vestibular model: per axis RMSE, correlation and false cues of perceived platform vs vehicle");
  w->add_option("--summary", o->summary, "also write the JSON summary here");
  w->callback([o]() { washout(*o); });

  CLI::App* ps = app.add_subcommand("platform-sim", "motion-computer emulator: listen on a link and check every datagram");
  ps->add_option("--listen", o->listen, "udp:HOST:PORT or serial:DEVICE[@BAUD]")->capture_default_str();
  ps->add_option("--geometry", o->geometry, "platform file (limits to check)")->capture_default_str();
  ps->add_option("--duration", o->duration, "how long to listen, s")->capture_default_str();
  ps->add_option("--rate", o->rate, "expected datagram rate, Hz")->capture_default_str();
  ps->add_option("--report", o->report, "also write the JSON report here");
  ps->callback([o]() { platform_sim(*o); });
}

}  // namespace cabsim
