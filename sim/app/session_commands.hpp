#pragma once
#include <CLI/CLI.hpp>

namespace cabsim::app {
// `run`, `replay` and `list`: the session's commands. They live in the application because the
// application composes the rooms (motion, cab I/O, render) around a session; sim/session itself
// knows none of them.
void register_session_commands(CLI::App& app);
}  // namespace cabsim::app
