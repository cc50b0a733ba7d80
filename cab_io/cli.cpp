#include "cab_io/cli.hpp"

#include <iostream>
#include <memory>

#include "cab_io/cab_tools.hpp"
#include "cab_io/controller_tools.hpp"
#include "sim/core/paths.hpp"

namespace cabsim {

namespace {

void add_cab_sim(CLI::App& app) {
  auto options = std::make_shared<cab::CabSimOptions>();
  auto csv = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand(
      "cab-sim", "Cab emulator: sends $CABIN lines from a scripted-inputs CSV or typed commands, prints the $CABOUT "
                 "lines it gets back");
  sub->add_option("--to", options->to, "link URI of the simulator: udp:HOST:PORT or serial:DEVICE[@BAUD]")->required();
  auto* csv_opt = sub->add_option("--csv", *csv, "scripted inputs, header t,steer,throttle,brake,clutch,gear,handbrake");
  auto interactive = std::make_shared<bool>(false);
  CLI::Option* interactive_opt = sub->add_flag(
      "--interactive", *interactive,
      "read commands from the terminal: steer X, throttle X, brake X, clutch X, gear N, press|release|toggle BUTTON, quit");
  csv_opt->excludes(interactive_opt);
  sub->add_option("--rate", options->rate_hz, "$CABIN lines per second (1..1000)")->capture_default_str();
  sub->add_option("--linger", options->linger_s, "seconds to keep printing $CABOUT after the script")->capture_default_str();
  sub->callback([options, csv, interactive] {
    if (csv->empty() && !*interactive) throw InputError("cab-sim: give --csv FILE or --interactive");
    options->csv = csv->empty() ? std::filesystem::path() : resolve_content_path(*csv);
    cab::run_cab_sim(*options, std::cin, std::cout, std::cerr);
  });
}

// `calibrate` is shared with the calibration room (`calibrate pattern`): join it if it exists.
CLI::App* calibrate_command(CLI::App& app) {
  CLI::App* calibrate = nullptr;
  const auto found = app.get_subcommands([](CLI::App* a) { return a->get_name() == "calibrate"; });
  if (!found.empty()) {
    calibrate = found.front();
  } else {
    calibrate = app.add_subcommand("calibrate", "Engineer tools for setting up an installation");
    calibrate->require_subcommand(1);
  }
  return calibrate;
}

void add_calibrate_inputs(CLI::App& app) {
  CLI::App* calibrate = calibrate_command(app);
  auto options = std::make_shared<cab::CalibrateInputsOptions>();
  auto file = std::make_shared<std::string>(cab::kDefaultCabInputsFile);
  CLI::App* sub = calibrate->add_subcommand(
      "inputs", "Live raw and calibrated values of the cab's analogue channels, for setting up cab_inputs.toml");
  sub->add_option("--from", options->from, "link URI the cab sends to: udp:HOST:PORT or serial:DEVICE[@BAUD]")->required();
  sub->add_option("--calibration", *file, "channel calibration file")->capture_default_str();
  sub->add_option("--rate", options->rate_hz, "printed lines per second")->capture_default_str();
  sub->add_option("--duration", options->duration_s, "seconds to run, 0 until interrupted")->capture_default_str();
  sub->callback([options, file] {
    options->calibration = resolve_content_path(*file);
    cab::run_calibrate_inputs(*options, std::cout);
  });
}

void add_calibrate_controller(CLI::App& app) {
  CLI::App* calibrate = calibrate_command(app);
  auto options = std::make_shared<cab::CalibrateControllerOptions>();
  auto file = std::make_shared<std::string>(cab::kDefaultControllersFile);
  CLI::App* sub = calibrate->add_subcommand(
      "controller", "Game controllers and wheels SDL sees, then live raw axes/buttons/hats and the mapped driver input");
  sub->add_option("--mapping", *file, "controller mapping file")->capture_default_str();
  sub->add_flag("--list", options->list_only, "list the devices and stop");
  sub->add_flag("!--no-window", options->allow_window, "no keyboard window (keys are not read)");
  sub->add_option("--rate", options->rate_hz, "printed lines per second")->capture_default_str();
  sub->add_option("--duration", options->duration_s, "seconds to run, 0 until interrupted")->capture_default_str();
  sub->callback([options, file] {
    options->mapping = resolve_content_path(*file);
    cab::run_calibrate_controller(*options, std::cout);
  });
}

}  // namespace

void register_cab_io_commands(CLI::App& app) {
  add_cab_sim(app);
  add_calibrate_inputs(app);
  add_calibrate_controller(app);
}

}  // namespace cabsim
