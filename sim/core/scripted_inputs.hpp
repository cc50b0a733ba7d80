#pragma once
// Scripted driver inputs from a CSV file (CONTRACT): header t,steer,throttle,brake,clutch,gear,
// handbrake; each row's values hold until the next row's time. Read by a session (--inputs) and
// by the cab simulator tool (cab-sim --csv), so here once.
#include <filesystem>
#include <vector>

#include "sim/core/driver_input.hpp"

namespace cabsim {

struct ScriptedRow {
  double t = 0.0;
  DriverInput input;  // ignition on, as DriverInput's default
};

// Reads and validates the whole file: times must not decrease, values must be in range; errors
// name the file, line and column.
std::vector<ScriptedRow> load_scripted_inputs(const std::filesystem::path& file);

}  // namespace cabsim
