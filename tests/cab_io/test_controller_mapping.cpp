// The desk mapping without a device: the strict reader of calibration/controllers.toml (the
// shipped file and broken variants), the mapper from raw SDL state to DriverInput, and the
// force-feedback shaping from wheel torque to device level.
#include <gtest/gtest.h>

#include <SDL2/SDL_joystick.h>

#include "cab_io/controller_feedback.hpp"
#include "cab_io/controller_input_source.hpp"
#include "cab_io/controller_mapping.hpp"
#include "sim/core/error.hpp"

using namespace cabsim;
using namespace cabsim::cab;

namespace {

ControllerMapping mapping_of(const std::string& text) {
  return read_controller_mapping(parse_toml_text(text, "controllers.toml"));
}

std::string error_of(const std::string& text) {
  try {
    mapping_of(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

ControllerSnapshot device(std::initializer_list<std::int16_t> axes) {
  ControllerSnapshot s;
  s.connected = true;
  s.axis_count = static_cast<int>(axes.size());
  s.button_count = 16;
  s.hat_count = 1;
  int i = 0;
  for (std::int16_t a : axes) s.axes[static_cast<std::size_t>(i++)] = a;
  return s;
}

void press(ControllerSnapshot& s, int button, bool on = true) {
  if (on) s.buttons[0] |= std::uint64_t{1} << button;
  else s.buttons[0] &= ~(std::uint64_t{1} << button);
}

}  // namespace

TEST(ControllerMapping, ShippedFileLoads) {
  const ControllerMapping m = load_controller_mapping(CABSIM_CALIBRATION_DIR "/controllers.toml");
  EXPECT_EQ(m.steer.axis, 0);
  EXPECT_TRUE(m.steer.calibration.invert);
  EXPECT_EQ(m.throttle.axis, 5);
  EXPECT_EQ(m.brake.axis, 2);
  EXPECT_TRUE(m.uses_controller());
  EXPECT_TRUE(m.keyboard.enabled);
  EXPECT_FALSE(m.uses_h_shifter());
  EXPECT_GE(m.keys.size(), 10u);
  EXPECT_DOUBLE_EQ(m.feedback.max_torque_nm, 8.0);
}

TEST(ControllerMapping, BadFilesAreRefusedWithFileAndLine) {
  const std::string typo = error_of("[axes.steer]\naxis = 0\nraw_minn = 3\n");
  EXPECT_EQ(typo.rfind("controllers.toml:3:", 0), 0u) << typo;
  EXPECT_NE(typo.find("unknown key 'axes.steer.raw_minn' (did you mean 'axes.steer.raw_min'?)"), std::string::npos) << typo;
  EXPECT_NE(error_of("[axes.throttle]\naxis = 64\n").find("controllers.toml:2:"), std::string::npos);
  EXPECT_NE(error_of("[axes.throttle]\naxis = 1\nraw_min = 100\nraw_max = -100\n").find("controllers.toml:4:"),
            std::string::npos);
  EXPECT_NE(error_of("[buttons]\ngear_up = { button = 3, mode = \"toggle\" }\n").find("'toggle' is only for"), std::string::npos);
  EXPECT_NE(error_of("[buttons]\nhorn = { hat = 0, direction = \"north\" }\n").find("controllers.toml:2:"), std::string::npos);
  EXPECT_NE(error_of("[buttons]\nhorn = { button = 1, hat = 0, direction = \"up\" }\n").find("either 'button' or 'hat'"),
            std::string::npos);
  EXPECT_NE(error_of("[buttons]\nthrottle = 3\n").find("only for [keyboard.keys]"), std::string::npos);
  EXPECT_NE(error_of("[keyboard.keys]\nthrottle = \"Upp\"\n").find("controllers.toml:2:"), std::string::npos);
  EXPECT_NE(error_of("[axes.pedals]\naxis = 1\n[axes.throttle]\naxis = 2\n").find("combined pedal axis"), std::string::npos);
  EXPECT_NE(error_of("[device]\nname = \"x\"\n").find("maps nothing"), std::string::npos);
  EXPECT_NE(error_of("[force_feedback]\ngain = 1.5\n[buttons]\nhorn = 1\n").find("controllers.toml:2:"), std::string::npos);
  EXPECT_NE(error_of("[buttons]\nhorn = 1\n[gears]\nmax_gear = 4\nstart_gear = 5\n").find("controllers.toml:5:"),
            std::string::npos);
}

TEST(ControllerMapper, AxesThroughDeadZoneCurveAndInversion) {
  ControllerMapper m(mapping_of(
      "[axes.steer]\naxis = 0\nraw_min = -32768\nraw_max = 32767\nraw_center = 0\ndead_zone = 0.1\ncurve = 2\ninvert = true\n"
      "[axes.throttle]\naxis = 1\nraw_min = -32768\nraw_max = 32767\ndead_zone = 0.05\n"
      "[axes.brake]\naxis = 2\nraw_min = -32768\nraw_max = 32767\ninvert = true\n"));
  // steer: 16384/32767 = 0.50002 right of centre, inverted (SDL + is right, steer + is left),
  // less the 0.1 dead zone over 0.9, squared: -((0.50002 - 0.1) / 0.9)^2 = -0.19755
  DriverInput in = m.map(device({16384, -32768, 32767}), 0.0);
  EXPECT_NEAR(in.steer, -0.19755, 1e-4);
  EXPECT_EQ(in.throttle, 0.0);
  EXPECT_EQ(in.brake, 0.0) << "inverted brake axis at +32767 is released";
  in = m.map(device({-3000, 0, -32768}), 0.01);  // steer inside the dead zone; throttle half way
  EXPECT_EQ(in.steer, 0.0);
  EXPECT_NEAR(in.throttle, (32768.0 / 65535.0 - 0.05) / 0.95, 1e-9);
  EXPECT_EQ(in.brake, 1.0);
  EXPECT_TRUE(in.pressed(CabButton::ignition)) << "an unmapped ignition stays on";
}

TEST(ControllerMapper, CombinedPedalAxisSplitsIntoThrottleAndBrake) {
  ControllerMapper m(mapping_of("[axes.pedals]\naxis = 1\nraw_min = -32768\nraw_max = 32767\nraw_center = 0\ninvert = true\n"
                                "dead_zone = 0.0\n"));
  DriverInput in = m.map(device({0, -32768}), 0.0);  // stick up (SDL -) is throttle, inverted
  EXPECT_EQ(in.throttle, 1.0);
  EXPECT_EQ(in.brake, 0.0);
  in = m.map(device({0, 16384}), 0.0);
  EXPECT_EQ(in.throttle, 0.0);
  EXPECT_NEAR(in.brake, 16384.0 / 32767.0, 1e-9);
}

TEST(ControllerMapper, SequentialGearsTogglesAndHats) {
  ControllerMapper m(mapping_of("[buttons]\ngear_up = 5\ngear_down = 4\nheadlights = { button = 3, mode = \"toggle\" }\n"
                                "horn = { hat = 0, direction = \"up\" }\nignition = { button = 6, mode = \"toggle\" }\n"
                                "[gears]\nstart_gear = 1\nmax_gear = 2\n"));
  ControllerSnapshot s = device({});
  EXPECT_EQ(m.map(s, 0.0).gear, 1);
  EXPECT_TRUE(m.map(s, 0.0).pressed(CabButton::ignition)) << "a toggled ignition starts on";
  press(s, 5);
  EXPECT_EQ(m.map(s, 0.01).gear, 2);
  EXPECT_EQ(m.map(s, 0.02).gear, 2) << "held is one press";
  press(s, 5, false);
  m.map(s, 0.03);
  press(s, 5);
  EXPECT_EQ(m.map(s, 0.04).gear, 2) << "max_gear";
  press(s, 5, false);
  for (int i = 0; i < 4; ++i) {
    press(s, 4);
    m.map(s, 0.05);
    press(s, 4, false);
    m.map(s, 0.06);
  }
  EXPECT_EQ(m.map(s, 0.07).gear, -1) << "down to reverse, no further";
  press(s, 3);
  EXPECT_TRUE(m.map(s, 0.08).pressed(CabButton::headlights));
  press(s, 3, false);
  EXPECT_TRUE(m.map(s, 0.09).pressed(CabButton::headlights)) << "a toggle stays on when released";
  press(s, 3);
  EXPECT_FALSE(m.map(s, 0.10).pressed(CabButton::headlights));
  s.hats[0] = SDL_HAT_UP | SDL_HAT_LEFT;  // a diagonal includes up
  EXPECT_TRUE(m.map(s, 0.11).pressed(CabButton::horn));
  s.hats[0] = SDL_HAT_CENTERED;
  EXPECT_FALSE(m.map(s, 0.12).pressed(CabButton::horn));
  press(s, 6);
  EXPECT_FALSE(m.map(s, 0.13).pressed(CabButton::ignition));
}

TEST(ControllerMapper, HShifterIsInGearWhileHeldAndNeutralInBetween) {
  ControllerMapper m(mapping_of("[buttons]\ngear_reverse = 11\ngear_1 = 12\ngear_2 = 13\n[gears]\nstart_gear = 0\n"));
  ControllerSnapshot s = device({});
  EXPECT_EQ(m.map(s, 0.0).gear, 0);
  press(s, 13);
  EXPECT_EQ(m.map(s, 0.01).gear, 2);
  press(s, 13, false);
  EXPECT_EQ(m.map(s, 0.02).gear, 0);
  press(s, 11);
  EXPECT_EQ(m.map(s, 0.03).gear, -1);
}

TEST(ControllerMapper, LostDeviceKeepsItsLastValuesForTheSafeStateToOverride) {
  ControllerMapper m(mapping_of("[axes.throttle]\naxis = 0\nraw_min = -32768\nraw_max = 32767\ndead_zone = 0\n"));
  EXPECT_EQ(m.map(device({32767}), 0.0).throttle, 1.0);
  ControllerSnapshot gone;  // axes all 0: a trigger at rest -32768 would read 0.5 if mapped
  EXPECT_FALSE(m.sources_ok(gone));
  EXPECT_EQ(m.map(gone, 0.01).throttle, 1.0);
  EXPECT_NEAR(m.map(device({0}), 0.02).throttle, 32768.0 / 65535.0, 1e-9);
}

TEST(ControllerFeedback, TorqueIsLimitedRateLimitedAndZeroAtOnce) {
  FeedbackDef def;
  def.max_torque_nm = 8.0;
  def.torque_rate_nm_per_s = 80.0;
  def.gain = 0.5;
  FeedbackShaper f(def);
  EXPECT_NEAR(f.next(20.0, 0.01, false), 0.8 / 8.0 * 0.5, 1e-12) << "0.8 N m per 10 ms at 80 N m/s";
  for (int i = 0; i < 20; ++i) f.next(20.0, 0.01, false);
  EXPECT_DOUBLE_EQ(f.torque_nm(), 8.0) << "limited to max_torque_nm";
  EXPECT_DOUBLE_EQ(f.next(20.0, 0.01, false), 0.5) << "full torque is gain of the device's force";
  EXPECT_EQ(f.next(20.0, 0.01, true), 0.0) << "e-stop, safe state or lost device: zero at once";
  EXPECT_EQ(f.torque_nm(), 0.0);
  EXPECT_NEAR(f.next(-4.0, 0.01, false), -0.8 / 8.0 * 0.5, 1e-12) << "and ramps up again from zero";
  EXPECT_EQ(f.next(std::nan(""), 1.0, false), 0.0) << "NaN torque asks for nothing";
  def.invert = true;
  def.gain = 1.0;
  FeedbackShaper inverted(def);
  EXPECT_NEAR(inverted.next(0.4, 0.01, false), -0.05, 1e-12);
  def.enabled = false;
  FeedbackShaper off(def);
  EXPECT_EQ(off.next(5.0, 1.0, false), 0.0);
}
