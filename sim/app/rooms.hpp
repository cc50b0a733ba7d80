#pragma once
// The rooms this build has (a developer build may leave some out: -DCABSIM_SKIP_ROOMS), listed
// once in rooms.cpp: their subcommands, and what each adds to a session, in run order.
#include <memory>
#include <vector>

#include <CLI/CLI.hpp>

#include "sim/session/session_part.hpp"

namespace cabsim::app {

// Each room's subcommands (`cabsim terrain ...`, `cabsim motion ...`).
void register_room_commands(CLI::App& app);

// What the rooms add to a session, in the session's run order (rooms.cpp says it).
std::vector<std::unique_ptr<session::SessionPart>> session_parts();

}  // namespace cabsim::app
