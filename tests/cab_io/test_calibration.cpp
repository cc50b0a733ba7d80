// Analogue channel calibration and its strict file reader (the shipped calibration/cab_inputs.toml
// and broken variants of it).
#include <gtest/gtest.h>

#include "cab_io/input_calibration.hpp"
#include "sim/core/error.hpp"

using namespace cabsim;
using namespace cabsim::cab;

namespace {

std::string error_of(const std::string& text) {
  try {
    read_cab_input_calibration(parse_toml_text(text, "cab_inputs.toml"));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(CabCalibration, ShippedFileLoadsAndMapsTheEndStops) {
  const CabInputCalibration cal = load_cab_input_calibration(CABSIM_CALIBRATION_DIR "/cab_inputs.toml");
  EXPECT_DOUBLE_EQ(cal.safe_state.link_timeout_s, 0.1);
  const DriverInput full = calibrate(cal, CabInFrame{0, 10000, 10000, 10000, 10000, 3, 0x3});
  EXPECT_DOUBLE_EQ(full.steer, 1.0);
  EXPECT_DOUBLE_EQ(full.throttle, 1.0);
  EXPECT_DOUBLE_EQ(full.brake, 1.0);
  EXPECT_DOUBLE_EQ(full.clutch, 1.0);
  EXPECT_EQ(full.gear, 3);
  EXPECT_EQ(full.buttons, 0x3);
  const DriverInput rest = calibrate(cal, CabInFrame{0, -10000, 0, 0, 0, -1, 0});
  EXPECT_DOUBLE_EQ(rest.steer, -1.0);
  EXPECT_DOUBLE_EQ(rest.throttle, 0.0);
  EXPECT_EQ(rest.gear, -1);
}

TEST(CabCalibration, DeadZoneCurveAndInversion) {
  ChannelCalibration pedal{1000.0, 9000.0, 0.0, 0.1, 2.0, false};
  EXPECT_DOUBLE_EQ(calibrate_unipolar(pedal, 500.0), 0.0);    // below the end stop
  EXPECT_DOUBLE_EQ(calibrate_unipolar(pedal, 1800.0), 0.0);   // 10 % travel: inside the dead zone
  EXPECT_NEAR(calibrate_unipolar(pedal, 5400.0), 0.25, 1e-12); // 55 % travel -> 50 % live -> squared
  EXPECT_DOUBLE_EQ(calibrate_unipolar(pedal, 9500.0), 1.0);   // beyond the end stop
  pedal.invert = true;
  EXPECT_DOUBLE_EQ(calibrate_unipolar(pedal, 9000.0), 0.0);
  EXPECT_DOUBLE_EQ(calibrate_unipolar(pedal, 1000.0), 1.0);

  // An off-centre wheel: each side scales to its own end stop.
  ChannelCalibration wheel{-8000.0, 12000.0, 2000.0, 0.0, 1.0, false};
  EXPECT_DOUBLE_EQ(calibrate_bipolar(wheel, 2000.0), 0.0);
  EXPECT_DOUBLE_EQ(calibrate_bipolar(wheel, 7000.0), 0.5);
  EXPECT_DOUBLE_EQ(calibrate_bipolar(wheel, -3000.0), -0.5);
  wheel.invert = true;
  EXPECT_DOUBLE_EQ(calibrate_bipolar(wheel, 7000.0), -0.5);
  wheel.dead_zone = 0.2;
  EXPECT_DOUBLE_EQ(calibrate_bipolar(wheel, 3000.0), 0.0);  // 0.1 of half travel: in the dead zone
  EXPECT_NEAR(calibrate_bipolar(wheel, 12000.0), -1.0, 1e-12);
}

TEST(CabCalibration, RefusesUnknownKeysWithASuggestion) {
  const std::string e = error_of("[throttle]\nraw_min = 0\ndead_zon = 0.1\n");
  EXPECT_NE(e.find("cab_inputs.toml:"), std::string::npos) << e;
  EXPECT_NE(e.find("dead_zon"), std::string::npos) << e;
  EXPECT_NE(e.find("dead_zone"), std::string::npos) << e;
  const std::string top = error_of("[throtle]\nraw_min = 0\n");
  EXPECT_NE(top.find("throttle"), std::string::npos) << top;
}

TEST(CabCalibration, RefusesBadValuesNamingTheRange) {
  EXPECT_NE(error_of("[brake]\nraw_min = 9000\nraw_max = 1000\n").find("greater than raw_min"), std::string::npos);
  EXPECT_NE(error_of("[brake]\ndead_zone = 0.9\n").find("allowed range [0, 0.5]"), std::string::npos);
  EXPECT_NE(error_of("[brake]\ncurve = nan\n").find("finite"), std::string::npos);
  EXPECT_NE(error_of("[steer]\nraw_center = 20000\n").find("raw_center"), std::string::npos);
  EXPECT_NE(error_of("[steer]\ninvert = 1\n").find("true or false"), std::string::npos);
  EXPECT_NE(error_of("[safe_state]\nlink_timeout_s = 0\n").find("link_timeout_s"), std::string::npos);
  EXPECT_NE(error_of("[brake\n").find("cab_inputs.toml:1"), std::string::npos);
}

TEST(CabCalibration, MissingFileIsAnInputError) {
  EXPECT_THROW(load_cab_input_calibration("/nonexistent/cab_inputs.toml"), InputError);
}
