#pragma once
// cab_io's subcommands: `cabsim cab-sim`, `cabsim calibrate inputs` and `cabsim calibrate controller`.
#include <CLI/CLI.hpp>

namespace cabsim {
void register_cab_io_commands(CLI::App& app);
}
