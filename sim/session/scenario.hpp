#pragma once
// A scenario: which terrain, which vehicle, where it starts, the clock, and the course the
// virtual driver follows when no one else drives. Files are TOML (content/scenarios/*.toml);
// relative paths are relative to the scenario file.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "sim/core/clock.hpp"
#include "sim/core/config.hpp"
#include "sim/vehicle/vehicle.hpp"
#include "sim/vehicle/virtual_driver.hpp"

namespace cabsim::session {

struct ScenarioDef {
  std::string title;
  std::filesystem::path terrain_file;
  std::filesystem::path surfaces_file;
  std::filesystem::path vehicle_file;
  ClockDef clock;
  double duration_s = 120.0;
  vehicle::StartPose start;
  bool engine_running = true;
  std::vector<std::array<double, 2>> course;  // the virtual driver's path
  bool course_closed = true;
  double target_speed_mps = 10.0;
};

ScenarioDef load_scenario_def(const TomlDocument& doc);

}  // namespace cabsim::session
