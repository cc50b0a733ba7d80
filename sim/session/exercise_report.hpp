#pragma once
// The trainee's report: one self-contained HTML page (inline SVG, no scripts, no external files)
// with the exercise, the score and each penalty with its time, a map of the track coloured by
// speed with the scoring events marked, and plots of speed, pedals, steering and the felt
// longitudinal acceleration over time.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/core/game_manager.hpp"
#include "sim/core/signals.hpp"
#include "sim/session/scenario.hpp"

namespace cabsim::session {

struct TrackSample {
  double t = 0.0, x = 0.0, y = 0.0, speed = 0.0, throttle = 0.0, brake = 0.0, steer = 0.0, fx = 0.0;
};

// Samples the track every `every` external steps (add it to a session or a replay).
class TrackRecorder : public Component {
public:
  explicit TrackRecorder(const SignalTable& signals, int every = 10);
  void on_external_step(const StepContext& ctx) override;
  const std::vector<TrackSample>& samples() const { return samples_; }

private:
  const SignalTable& signals_;
  int every_;
  SignalId x_, y_, speed_, throttle_, brake_, steer_, fx_;
  std::vector<TrackSample> samples_;
};

// The scenario's objects for the report's map, read after the run: [{"name", "kind", "length",
// "width" (m, footprint), "x", "y", "yaw" (where it stood), "end_x", "end_y", "end_yaw" (where it
// ended), "hit" (the vehicle touched it)}].
nlohmann::json report_objects(const std::vector<ObjectDef>& objects, const SignalTable& signals);

// `exercise`: ExerciseComponent::result_json(); `title`: the scenario's title; `objects`:
// report_objects() (drawn where they ended, outlined where they stood if they were moved);
// `trainee`: the recording's trainee, at the top ("": no line for it).
std::string exercise_report_html(const nlohmann::json& exercise, const std::vector<TrackSample>& track,
                                 const std::string& title, const nlohmann::json& objects = nlohmann::json::array(),
                                 const std::string& trainee = "");

}  // namespace cabsim::session
