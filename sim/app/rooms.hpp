#pragma once
// The rooms this build has (a developer build may leave some out: -DCABSIM_SKIP_ROOMS), listed
// once in rooms.cpp: their subcommands, and what each adds to a session, in run order.
#include <memory>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "sim/session/session_part.hpp"

namespace cabsim::terrain {
class Terrain;
}

namespace cabsim::app {

// A figure a room adds to `cabsim bench`: its key in the JSON, and how it is measured on the
// default terrain (null where it cannot be, as a render frame without a GL context).
struct BenchFigure {
  const char* name = nullptr;
  nlohmann::json (*measure)(const terrain::Terrain&) = nullptr;
};

// Each room's subcommands (`cabsim terrain ...`, `cabsim motion ...`).
void register_room_commands(CLI::App& app);

// What the rooms add to a session, in the session's run order (rooms.cpp says it).
std::vector<std::unique_ptr<session::SessionPart>> session_parts();

// The rooms' figures for `cabsim bench`, in the rooms' order.
std::vector<BenchFigure> room_bench_figures();

}  // namespace cabsim::app
