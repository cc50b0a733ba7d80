#pragma once
// `cabsim ig` (CONTRACT "Second wave", Classroom): an image generator of a classroom's cab.
#include <CLI/CLI.hpp>

namespace cabsim {
void register_ig_commands(CLI::App& app);
}
