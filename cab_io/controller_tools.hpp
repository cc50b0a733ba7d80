#pragma once
// `cabsim calibrate controller`: the game controllers and wheels SDL sees (axes, buttons, hats,
// force feedback), then live raw values of the mapped device beside the DriverInput they give
// through calibration/controllers.toml — for setting up a desk's mapping.
#include <filesystem>
#include <iosfwd>

#include "cab_io/controller_link.hpp"
#include "cab_io/controller_mapping.hpp"

namespace cabsim::cab {

struct CalibrateControllerOptions {
  std::filesystem::path mapping = kDefaultControllersFile;
  double rate_hz = 10.0;      // printed lines per second
  double duration_s = 0.0;    // 0: until interrupted
  bool list_only = false;     // print the devices and stop
  bool allow_window = true;   // false: no keyboard window
};

void print_devices(const std::vector<DeviceInfo>& devices, std::ostream& out);
// One line: the raw device state and the mapped input.
std::string live_line(const ControllerSnapshot& s, const DriverInput& mapped);

void run_calibrate_controller(const CalibrateControllerOptions& options, std::ostream& out);

}  // namespace cabsim::cab
