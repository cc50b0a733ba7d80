#pragma once
// render/'s subcommands: `cabsim screens` (CONTRACT) and `cabsim calibrate pattern`.
#include <CLI/CLI.hpp>

namespace cabsim {
void register_render_commands(CLI::App& app);
}
