#pragma once
// The engineers' tools on the cab link, as functions the `cabsim` subcommands call:
// - cab-sim: a cab emulator sending $CABIN lines from a scripted-inputs CSV or typed commands,
//   printing every $CABOUT line it gets back (checking a cab's wiring, driving tests);
// - calibrate inputs: live raw and calibrated values of the cab's channels, for setting up
//   calibration/cab_inputs.toml.
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "cab_io/cab_protocol.hpp"
#include "cab_io/input_calibration.hpp"

namespace cabsim::cab {

// One row of CONTRACT's scripted inputs CSV, header t,steer,throttle,brake,clutch,gear,handbrake.
struct ScriptRow {
  double t = 0.0;
  CabInFrame frame;  // raw counts; seq unset
};

// The rows of load_scripted_inputs (sim/core/scripted_inputs.hpp: the exact header, CONTRACT's
// ranges, t not decreasing; InputError(file, line, column, what)) as the cab's raw counts.
std::vector<ScriptRow> read_scripted_inputs(const std::filesystem::path& path);

struct CabSimOptions {
  std::string to;               // link URI
  std::filesystem::path csv;    // empty: interactive, commands from `in`
  double rate_hz = 100.0;       // $CABIN lines per second
  double linger_s = 0.2;        // after the script, keep listening for $CABOUT this long
};

// Runs until the script ends (CSV) or `quit` / end of input (interactive). $CABOUT lines go to
// `out` as received; notes and command errors to `err`. Returns the number of lines sent.
std::uint64_t run_cab_sim(const CabSimOptions& options, std::istream& in, std::ostream& out, std::ostream& err);

struct CalibrateInputsOptions {
  std::string from;                                   // link URI the cab sends to
  std::filesystem::path calibration = kDefaultCabInputsFile;
  double rate_hz = 10.0;                              // printed lines per second
  double duration_s = 0.0;                            // 0: until interrupted
};

void run_calibrate_inputs(const CalibrateInputsOptions& options, std::ostream& out);

}  // namespace cabsim::cab
