#pragma once
// `cabsim stewart ik|fk`, `cabsim washout`, `cabsim platform-sim`.
#include <CLI/CLI.hpp>

namespace cabsim {
void register_motion_commands(CLI::App& app);
}
