// The terrain room's subcommands alone, with main()'s error handling, so that the room can run and
// test `terrain mesh` / `terrain bench` without building every other room into `cabsim`.
#include <iostream>

#include <CLI/CLI.hpp>

#include "sim/core/error.hpp"
#include "sim/terrain/cli.hpp"

int main(int argc, char** argv) {
  CLI::App app{"cabsim terrain commands"};
  app.require_subcommand(1);
  cabsim::register_terrain_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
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
