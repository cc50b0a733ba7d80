#pragma once
// sim/terrain's subcommands: `cabsim terrain mesh` and `cabsim terrain bench` (CONTRACT).
#include <CLI/CLI.hpp>

namespace cabsim {
void register_terrain_commands(CLI::App& app);
}
