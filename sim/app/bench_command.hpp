#pragma once
#include <CLI/CLI.hpp>

namespace cabsim::app {
// `cabsim bench` (CONTRACT): each shipped vehicle's 1 kHz tick on the default terrain beside a
// bare btRaycastVehicle of the same wheel count on the same terrain, measured in the same run,
// and the washout, ROAM and render figures.
void register_bench_command(CLI::App& app);
}  // namespace cabsim::app
