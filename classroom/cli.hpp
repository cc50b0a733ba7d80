#pragma once
// The classroom's subcommand: `cabsim classroom`, the instructor station (CONTRACT, "Classroom
// (Cyclone DDS)"): the roster of the classroom's cabs served on the console's server
// (sim/console's ConsoleServer, GET /api/classroom and the page content/classroom), and the
// instructor's pause / resume / e-stop sent to one cab or to all.
#include <CLI/CLI.hpp>

namespace cabsim {
void register_classroom_commands(CLI::App& app);
}
