// The `cabsim` command: one executable, subcommands contributed by each room.
#include <iostream>

#include <CLI/CLI.hpp>

#include "sim/app/bench_command.hpp"
#include "sim/app/session_commands.hpp"
#include "sim/core/error.hpp"
// ROOM COMMAND HEADERS (one line per room)
#ifdef CABSIM_WITH_CAB_IO
#include "cab_io/cli.hpp"
#endif
#include "sim/terrain/cli.hpp"
#ifdef CABSIM_WITH_MOTION
#include "motion/cli.hpp"
#endif
#ifdef CABSIM_WITH_RENDER
#include "render/cli.hpp"
#endif
#include "sim/vehicle/cli.hpp"

int main(int argc, char** argv) {
  CLI::App app{"cabsim — motion-platform driving simulator"};
  app.require_subcommand(1);
  cabsim::app::register_session_commands(app);
  cabsim::app::register_bench_command(app);
  // ROOM COMMANDS (one line per room, in this block)
#ifdef CABSIM_WITH_CAB_IO
  cabsim::register_cab_io_commands(app);
#endif
  cabsim::register_terrain_commands(app);
#ifdef CABSIM_WITH_MOTION
  cabsim::register_motion_commands(app);
#endif
#ifdef CABSIM_WITH_RENDER
  cabsim::register_render_commands(app);
#endif
  cabsim::register_vehicle_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::cerr << "cabsim: error: " << e.what() << "\n";
    return 2;
  } catch (const cabsim::InputError& e) {
    std::cerr << "cabsim: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "cabsim: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
