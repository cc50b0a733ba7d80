#include "motion/perceived.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

#include "sim/core/constants.hpp"

namespace cabsim::motion {

namespace {
double axis_of(const Perception& p, std::size_t axis) {
  return axis < 3 ? p.specific_force[static_cast<Eigen::Index>(axis)] : p.angular_velocity[static_cast<Eigen::Index>(axis - 3)];
}

double rmse(const std::vector<double>& a, const std::vector<double>& b) {
  double sum = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) sum += (a[k] - b[k]) * (a[k] - b[k]);
  return a.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(a.size()));
}

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const auto n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    ma += a[k] / n;
    mb += b[k] / n;
  }
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    sab += (a[k] - ma) * (b[k] - mb);
    saa += (a[k] - ma) * (a[k] - ma);
    sbb += (b[k] - mb) * (b[k] - mb);
  }
  // A signal constant to rounding has no correlation to speak of.
  const double tiny = 1e-18 * n;
  if (saa <= tiny || sbb <= tiny) return std::numeric_limits<double>::quiet_NaN();
  return sab / std::sqrt(saa * sbb);
}

// Largest leg travel over the stroke: for each leg, the span of lengths it took in the run.
double workspace_used(const OfflineRun& run, const PlatformGeometry& g) {
  if (run.frames.empty()) return 0.0;
  Lengths lo = run.frames.front().lengths, hi = lo;
  for (const MotionFrame& f : run.frames)
    for (std::size_t i = 0; i < 6; ++i) {
      lo[i] = std::min(lo[i], f.lengths[i]);
      hi[i] = std::max(hi[i], f.lengths[i]);
    }
  double used = 0.0;
  for (std::size_t i = 0; i < 6; ++i) used = std::max(used, (hi[i] - lo[i]) / (g.max_length - g.min_length));
  return used;
}
}  // namespace

int count_false_cues(const std::vector<double>& vehicle, const std::vector<double>& platform, double rest,
                     double threshold, double min_duration_s, double dt) {
  int events = 0;
  double run_s = 0.0;
  bool counted = false;
  for (std::size_t k = 0; k < vehicle.size(); ++k) {
    const double v = vehicle[k] - rest, p = platform[k] - rest;
    const bool false_cue = std::abs(p) > threshold && v * p < 0.0;
    if (!false_cue) {
      run_s = 0.0;
      counted = false;
      continue;
    }
    run_s += dt;
    if (!counted && run_s >= min_duration_s - 1e-9) {
      ++events;
      counted = true;
    }
  }
  return events;
}

PerceivedComparison compare_perceived(const OfflineRun& run, const MotionSettings& settings, double dt,
                                      const VestibularDef& vestibular, const HeadDef& head, const FalseCueRule& rule) {
  PerceivedComparison c;
  c.rule = rule;
  c.workspace_used = workspace_used(run, settings.geometry);
  if (run.frames.empty()) return c;
  VestibularModel vehicle(vestibular, dt), platform(vestibular, dt);
  LeverArm lever(head, dt);
  const auto& first_in = run.input.front().in;
  vehicle.settle(first_in.specific_force, first_in.angular_velocity);
  const MotionFrame& f0 = run.frames.front();
  platform.settle(f0.felt_specific_force, f0.felt_angular_velocity);
  for (std::size_t k = 0; k < run.frames.size(); ++k) {
    const WashoutInput& in = run.input[k].in;
    const MotionFrame& f = run.frames[k];
    c.vehicle.push_back(vehicle.step(in.specific_force, in.angular_velocity));
    const Vec3 at_head = lever.step(f.felt_specific_force, f.felt_angular_velocity);
    c.platform.push_back(platform.step(at_head, f.felt_angular_velocity));
  }
  // The perceived rest: 1 g through the otolith's static gain.
  const double fz_rest = vestibular.otolith.gain * standard_gravity_mps2;
  for (std::size_t axis = 0; axis < 6; ++axis) {
    std::vector<double> v, p;
    v.reserve(c.vehicle.size());
    p.reserve(c.platform.size());
    for (std::size_t k = 0; k < c.vehicle.size(); ++k) {
      v.push_back(axis_of(c.vehicle[k], axis));
      p.push_back(axis_of(c.platform[k], axis));
    }
    AxisScore& s = c.axes[axis];
    s.rmse = rmse(v, p);
    s.correlation = correlation(v, p);
    const double threshold = axis < 3 ? rule.specific_force_mps2 : rule.angular_velocity_rad_s;
    s.false_cues = count_false_cues(v, p, axis == 2 ? fz_rest : 0.0, threshold, rule.min_duration_s, dt);
  }
  return c;
}

nlohmann::json perceived_json(const PerceivedComparison& c) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t axis = 0; axis < 6; ++axis) {
    const AxisScore& s = c.axes[axis];
    j[PerceivedComparison::axis_names[axis]] = {
        {"rmse", s.rmse},
        {"correlation", std::isfinite(s.correlation) ? nlohmann::json(s.correlation) : nlohmann::json(nullptr)},
        {"false_cues", s.false_cues}};
  }
  j["false_cue_rule"] = {{"specific_force_threshold_mps2", c.rule.specific_force_mps2},
                         {"angular_velocity_threshold_rad_s", c.rule.angular_velocity_rad_s},
                         {"min_duration_s", c.rule.min_duration_s},
                         {"rule", "perceived platform opposite in sign to perceived vehicle and above the threshold "
                                  "(fz: deviation from the perceived 1 g)"}};
  return j;
}

}  // namespace cabsim::motion
