#pragma once
// sim/vehicle's subcommands: `cabsim maneuver NAME` and `cabsim tyre eval` (CONTRACT).
#include <CLI/CLI.hpp>

namespace cabsim {
void register_vehicle_commands(CLI::App& app);
}
