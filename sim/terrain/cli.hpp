#pragma once
// sim/terrain's subcommands: `cabsim terrain mesh`, `cabsim terrain bench` and `cabsim road` (CONTRACT).
#include <CLI/CLI.hpp>

namespace cabsim {
void register_terrain_commands(CLI::App& app);
}
