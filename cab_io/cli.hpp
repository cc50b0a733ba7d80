#pragma once
// cab_io's subcommands: `cabsim cab-sim` and `cabsim calibrate inputs`.
#include <CLI/CLI.hpp>

namespace cabsim {
void register_cab_io_commands(CLI::App& app);
}
