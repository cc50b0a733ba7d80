#pragma once
// `cabsim washout --perceived`: the vehicle's motion at the driver's head and the platform's
// motion at the head, both through the vestibular model, compared per head axis (fx fy fz p q r).
#include <array>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "motion/offline.hpp"
#include "motion/vestibular.hpp"

namespace cabsim::motion {

// A false cue: the platform's perceived signal has the opposite sign to the vehicle's and is
// larger than the threshold, for at least `min_duration_s` (one event however long it lasts).
// The thresholds are the usual vestibular detection thresholds used in washout tuning (Reid &
// Nahon): 0.17 m/s² of specific force and 3 deg/s of angular velocity, applied to the model's
// perceived signals. fz is judged by its deviation from the perceived rest (1 g).
struct FalseCueRule {
  double specific_force_mps2 = 0.17;
  double angular_velocity_rad_s = 3.0 * 3.14159265358979323846 / 180.0;
  double min_duration_s = 0.1;
};

struct AxisScore {
  double rmse = 0.0;         // perceived vehicle − perceived platform, RMS
  double correlation = 0.0;  // Pearson; NaN where either signal is constant
  int false_cues = 0;
};

struct PerceivedComparison {
  static constexpr std::array<const char*, 6> axis_names{"fx", "fy", "fz", "p", "q", "r"};
  std::array<AxisScore, 6> axes{};
  FalseCueRule rule{};
  double workspace_used = 0.0;  // largest leg travel (max − min length in the run) over the stroke
  std::vector<Perception> vehicle, platform;  // per step of the run
};

// Both models start settled at their first input, so neither begins with a transient.
PerceivedComparison compare_perceived(const OfflineRun& run, const MotionSettings& settings, double dt,
                                      const VestibularDef& vestibular = {}, const HeadDef& head = {},
                                      const FalseCueRule& rule = {});

// Counts false-cue events in a pair of perceived signals (`rest` is subtracted from both first).
int count_false_cues(const std::vector<double>& vehicle, const std::vector<double>& platform, double rest,
                     double threshold, double min_duration_s, double dt);

// The summary's `perceived` object (CONTRACT "Washout, perceived motion"); a NaN correlation is null.
nlohmann::json perceived_json(const PerceivedComparison& c);

}  // namespace cabsim::motion
