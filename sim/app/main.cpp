// The `cabsim` command: one executable, subcommands contributed by each room.
#include <iostream>

#include <CLI/CLI.hpp>

#include "sim/app/bench_command.hpp"
#include "sim/app/rooms.hpp"
#include "sim/app/session_commands.hpp"
#include "sim/core/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"cabsim — motion-platform driving simulator"};
  app.require_subcommand(1);
  cabsim::app::register_session_commands(app);
  cabsim::app::register_bench_command(app);
  cabsim::app::register_room_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::cerr << "cabsim: error: " << e.what() << "\n";
    return 2;
  } catch (const cabsim::InputError& e) {
    std::cerr << "cabsim: error: " << e.what() << "\n";
    return 2;
  } catch (const cabsim::OutputLost& e) {
    std::cerr << "cabsim: error: " << e.what() << "\n";
    return cabsim::kExitOutputLost;
  } catch (const std::exception& e) {
    std::cerr << "cabsim: error: " << e.what() << "\n";
    return 1;
  }
  // What a command printed (`cabsim list`, a session's paths) is output too: lost to a full disk
  // or a closed pipe, it is an error, not exit 0.
  if (!std::cout.flush()) {
    std::cerr << "cabsim: error: standard output: cannot write\n";
    return 1;
  }
  return 0;
}
