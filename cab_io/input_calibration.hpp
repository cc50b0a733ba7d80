#pragma once
// Per-installation calibration of the cab's analogue channels (calibration/cab_inputs.toml):
// each pot has its own end stops, play around rest, response curve and wiring direction. Raw
// counts are what the cab sends in $CABIN; calibrated values are DriverInput's ranges.
#include <filesystem>

#include "cab_io/cab_protocol.hpp"
#include "sim/core/config.hpp"
#include "sim/core/driver_input.hpp"

namespace cabsim::cab {

struct ChannelCalibration {
  double raw_min = 0.0;     // raw count at one end stop (pedal released, or wheel full right)
  double raw_max = 10000.0; // raw count at the other end stop
  double raw_center = 0.0;  // steering only: raw count with the wheel straight ahead
  double dead_zone = 0.0;   // fraction of travel near rest that reads as 0 (pedal) or centre (wheel)
  double curve = 1.0;       // exponent of the response: 1 linear, > 1 finer control near rest
  bool invert = false;      // the pot is wired the other way round
};

// A bipolar channel (steering, -1..1) and a unipolar one (pedal, 0..1).
double calibrate_bipolar(const ChannelCalibration& c, double raw);
double calibrate_unipolar(const ChannelCalibration& c, double raw);

struct SafeStateDef {
  double link_timeout_s = 0.1;    // CONTRACT's default
  double brake_ramp_s = 0.5;      // time for the brake to go from 0 to full when the link is lost
  double throttle_release = 0.02; // calibrated throttle at or below which the driver has let go
};

struct CabInputCalibration {
  ChannelCalibration steer{-10000.0, 10000.0, 0.0, 0.0, 1.0, false};
  ChannelCalibration throttle;
  ChannelCalibration brake;
  ChannelCalibration clutch;
  SafeStateDef safe_state;
};

DriverInput calibrate(const CabInputCalibration& cal, const CabInFrame& raw);

// Reads the file strictly (unknown keys are errors with a suggestion); throws InputError.
CabInputCalibration load_cab_input_calibration(const std::filesystem::path& path);
CabInputCalibration read_cab_input_calibration(const TomlDocument& doc);

inline constexpr const char* kDefaultCabInputsFile = "calibration/cab_inputs.toml";

}  // namespace cabsim::cab
