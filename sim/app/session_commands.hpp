#pragma once
#include <CLI/CLI.hpp>

namespace cabsim::app {
// `run`, `replay`, `report` and `list`: the session's commands. Run and replay build each session
// from the rooms' parts (rooms.cpp), in their one order; sim/session itself knows none of them.
void register_session_commands(CLI::App& app);
}  // namespace cabsim::app
