#pragma once
// Standard vehicle tests on flat (or evenly tilted) ground of one surface, built in memory:
// brake, accelerate, circle (ISO 4138 constant radius), step-steer (ISO 7401), slope-hold,
// coastdown (CONTRACT, `cabsim maneuver`). Each runs the real vehicle model on the game manager's
// 1 ms tick with 10 ms external steps, deterministically, and keeps every signal of every
// external step so that tests and the CSV log see the same trace.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/vehicle/vehicle_def.hpp"

namespace cabsim::vehicle {

struct ManeuverOptions {
  std::string name;                      // brake | accelerate | circle | step-steer | slope-hold | coastdown
  std::filesystem::path vehicle_file = "content/vehicles/light_utility_4x4.toml";
  std::filesystem::path surfaces_file = "content/surfaces.toml";
  std::string surface = "asphalt_dry";
  std::optional<double> speed_kmh;       // brake 100, step-steer 80, coastdown 100
  std::optional<bool> abs;               // default: the vehicle file's [brakes] abs
  double radius_m = 50.0;                // circle
  double grade_percent = 20.0;           // slope-hold: rise per run, in percent
  std::optional<double> duration_s;      // accelerate 60 s, slope-hold 30 s (tests shorten them)
  std::optional<double> brake_steer;     // brake: hold this steering input while stopping
  double brake_steer_after_s = 0.0;      // brake: ... from this long after the brake step on
                                         // (otherwise the driver keeps the lane)
  bool engine_on = false;                // slope-hold: engine running (idle, neutral) instead of off
};

// Every signal (columns) at the end of every external step (rows); column 0 is t.
struct ManeuverTrace {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  std::size_t column(const std::string& name) const;  // throws std::out_of_range for an unknown name
  std::vector<double> series(const std::string& name) const;
  void write_csv(const std::filesystem::path& file) const;
};

struct ManeuverResult {
  nlohmann::json summary;
  ManeuverTrace trace;
  VehicleDef def;           // as driven (with the --abs override)
};

// Throws InputError for an unknown maneuver, surface, bad option or vehicle file.
ManeuverResult run_maneuver(const ManeuverOptions& options);
// The same on an already loaded definition (tests vary a shipped vehicle).
ManeuverResult run_maneuver(const ManeuverOptions& options, const VehicleDef& def);

const std::vector<std::string>& maneuver_names();

// content/vehicles/*.toml, sorted (tests and `cabsim bench` run every shipped vehicle).
std::vector<std::filesystem::path> shipped_vehicle_files();

}  // namespace cabsim::vehicle
