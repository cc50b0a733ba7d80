// The one list of the rooms: a room that adds subcommands or a part of a session is one entry in
// kRooms (with its header, under its CABSIM_WITH_<ROOM> where the room may be left out of a
// build: the top-level CMakeLists.txt's CABSIM_OPTIONAL_ROOMS).
#include "sim/app/rooms.hpp"

#include "sim/session/exercise_part.hpp"
#include "sim/terrain/cli.hpp"
#include "sim/vehicle/cli.hpp"
#ifdef CABSIM_WITH_CAB_IO
#include "cab_io/cli.hpp"
#include "cab_io/session_part.hpp"
#endif
#ifdef CABSIM_WITH_MOTION
#include "motion/bench_figures.hpp"
#include "motion/cli.hpp"
#include "motion/session_part.hpp"
#endif
#ifdef CABSIM_WITH_RENDER
#include "render/bench_figures.hpp"
#include "render/cli.hpp"
#include "render/session_part.hpp"
#endif
#ifdef CABSIM_WITH_SOUND
#include "sound/session_part.hpp"
#endif
#ifdef CABSIM_WITH_CLASSROOM
#include "classroom/cli.hpp"
#include "classroom/session_part.hpp"
#endif
#ifdef CABSIM_WITH_DIS
#include "dis/session_part.hpp"
#endif
#ifdef CABSIM_WITH_IG
#include "ig/cli.hpp"
#endif
#ifdef CABSIM_WITH_CONSOLE
#include "sim/console/session_part.hpp"
#endif

namespace cabsim::app {

namespace {
struct Room {
  void (*register_commands)(CLI::App&) = nullptr;                  // its subcommands, if any
  std::unique_ptr<session::SessionPart> (*session_part)() = nullptr;  // what it adds to a session
  BenchFigure bench{};                                             // its figure in `cabsim bench`
};

#ifdef CABSIM_WITH_MOTION
nlohmann::json washout_step_us(const terrain::Terrain&) { return motion::washout_step_us(); }
#endif
#ifdef CABSIM_WITH_RENDER
nlohmann::json render_frame_ms(const terrain::Terrain& terrain) {
  const std::optional<double> ms = render::render_frame_ms(terrain);
  return ms ? nlohmann::json(*ms) : nlohmann::json(nullptr);
}
#endif

// The rooms, in a session's run order, decided here and in Session (sim/session/session.hpp):
//   1. the session's own world: terrain, physics, the vehicle, the scenario's objects;
//   2. the actors on it: the driver's input source (the virtual driver, scripted inputs, or
//      what a part below sets: the cab link, a controller) and the recorded inputs in a replay;
//   3. the components the parts below add, each external step in this order (a part's
//      components in the order it adds them), so each sees what the ones before it wrote;
//   4. the CSV logger, last, added by Session::run, so the log holds everything above.
// Signals are declared in this order too, and so are the log's columns: a new part goes at the
// end, before the console (which shows the others), or the logs of old sessions change.
// `cabsim --help` lists the subcommands in this order.
const Room kRooms[] = {
#ifdef CABSIM_WITH_CAB_IO
    {register_cab_io_commands, cab::make_session_part},  // the cab link or a controller; $CABOUT, feedback
#endif
    {register_terrain_commands, nullptr},
#ifdef CABSIM_WITH_MOTION
    {register_motion_commands, motion::make_session_part, {"washout_step_us", washout_step_us}},  // washout, platform link; OutSim
#endif
#ifdef CABSIM_WITH_RENDER
    {register_render_commands, render::make_session_part, {"render_frame_ms", render_frame_ms}},  // frames, video, the live display
#endif
#ifdef CABSIM_WITH_SOUND
    {nullptr, sound::make_session_part},
#endif
    {register_vehicle_commands, nullptr},
#ifdef CABSIM_WITH_CLASSROOM
    // Before the exercise, whose conditions read its signals (gap_to, classroom/collision); it
    // declares nothing without --classroom, so the logs of other sessions keep their columns.
    {register_classroom_commands, classroom::make_session_part},  // the other cabs of the classroom; this cab's state out; the station
#endif
#ifdef CABSIM_WITH_DIS
    // Like the classroom: the other simulators' entities before the exercise; nothing declared
    // without --dis.
    {nullptr, dis::make_session_part},  // Entity State PDUs out and in (IEEE 1278.1, UDP)
#endif
#ifdef CABSIM_WITH_IG
    {register_ig_commands, nullptr},  // `cabsim ig`: a classroom cab's screens drawn on a PC of their own
#endif
    {nullptr, session::make_exercise_part},
#ifdef CABSIM_WITH_CONSOLE
    {nullptr, console::make_session_part},  // last: it shows what the others wrote
#endif
};
}  // namespace

void register_room_commands(CLI::App& app) {
  for (const Room& room : kRooms)
    if (room.register_commands) room.register_commands(app);
}

std::vector<std::unique_ptr<session::SessionPart>> session_parts() {
  std::vector<std::unique_ptr<session::SessionPart>> parts;
  for (const Room& room : kRooms)
    if (room.session_part) parts.push_back(room.session_part());
  return parts;
}

std::vector<BenchFigure> room_bench_figures() {
  std::vector<BenchFigure> figures;
  for (const Room& room : kRooms)
    if (room.bench.measure) figures.push_back(room.bench);
  return figures;
}

}  // namespace cabsim::app
