#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "motion/motion_component.hpp"
#include "tests/motion/motion_test_signals.hpp"
#include "motion/offline.hpp"
#include "sim/core/error.hpp"

using namespace cabsim;
using namespace cabsim::motion;

namespace {
const std::filesystem::path kSource = CABSIM_SOURCE_DIR;
const std::filesystem::path kPlatform = kSource / "calibration/platform.toml";
const std::filesystem::path kWashout = kSource / "calibration/washout.toml";

std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("cabsim_motion_test_" + name);
  std::ofstream(p) << text;
  return p;
}

using test::declare_safe_state;
using test::declare_vehicle_motion;

void run_steps(MotionComponent& m, int n, std::int64_t& step) {
  for (int k = 0; k < n; ++k, ++step) m.on_external_step(StepContext{step, step * 0.01, 0.01});
}
}  // namespace

TEST(MotionSettingsFiles, ShippedCalibrationLoadsAndMatchesTheDefaults) {
  const MotionSettings s = load_motion_settings(kPlatform, kWashout);
  const MotionSettings d;
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_LT((s.geometry.base_joints[i] - d.geometry.base_joints[i]).norm(), 1e-5);
    EXPECT_LT((s.geometry.platform_joints[i] - d.geometry.platform_joints[i]).norm(), 1e-5);
  }
  EXPECT_DOUBLE_EQ(s.geometry.max_length - s.geometry.min_length, 0.5);
  EXPECT_NEAR(s.washout.tilt.rate_limit, 3.0 * M_PI / 180.0, 1e-15);
  EXPECT_DOUBLE_EQ(s.washout.translation[2].hp_omega, 4.0);
}

TEST(MotionSettingsFiles, BadFilesGiveOneClearError) {
  const auto expect_error = [](const std::filesystem::path& p, const std::string& fragment) {
    try {
      load_washout_params(p);
      FAIL() << "no error for " << p;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_error(write_temp("w1.toml", "[tilt]\nrate_limt_deg_s = 3.0\n"), "did you mean 'tilt.rate_limit_deg_s'");
  expect_error(write_temp("w2.toml", "[surge]\nscale = nan\n"), "finite");
  expect_error(write_temp("w3.toml", "[surge]\nhp_omega = -1\n"), "allowed range");
  expect_error(write_temp("w4.toml", "[surge\nscale = 1\n"), ":1:");
  try {
    load_platform_geometry(write_temp("p1.toml", "[platform]\nbase_radius = 1.2\nplatform_radius = 0.8\n"
                                                 "base_separation_deg = 20\nplatform_separation_deg = 30\n"
                                                 "neutral_z = 3.0\nmin_length = 1.0\nmax_length = 1.5\n"
                                                 "max_speed = 0.6\nmax_accel = 10\n"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("neutral_z"), std::string::npos) << e.what();
  }
  try {
    load_platform_geometry(write_temp("p2.toml", "[platform]\nbase_joints = [[1,2,3]]\n"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("six"), std::string::npos) << e.what();
  }
  // The radial description gives the same platform as the explicit joints shipped.
  const PlatformGeometry radial = load_platform_geometry(
      write_temp("p3.toml", "[platform]\nbase_radius = 1.2\nplatform_radius = 0.8\nbase_separation_deg = 20\n"
                            "platform_separation_deg = 30\nneutral_z = 1.027\nmin_length = 1.0\nmax_length = 1.5\n"
                            "max_speed = 0.6\nmax_accel = 10\n"));
  const PlatformGeometry shipped = load_platform_geometry(kPlatform);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_LT((radial.base_joints[i] - shipped.base_joints[i]).norm(), 1e-5);
}

TEST(MotionComponentTest, EngagesOnStartOnceTheSafeStateEnds) {
  // A session with a cab link starts in the safe state until the cab's first lines arrive.
  SignalTable t;
  declare_vehicle_motion(t);
  const Signal safe = t.add("session/safe_state", {.unit = "bool", .kind = SignalKind::integer, .initial = 1});
  MotionComponent m(t, load_motion_settings(kPlatform, kWashout), nullptr);
  const SignalId state = t.resolve("motion/state");
  std::int64_t step = 0;
  run_steps(m, 30, step);
  EXPECT_EQ(t.value(state), 0.0);  // parked while the link is not up
  safe.set(0);
  run_steps(m, 1, step);
  EXPECT_EQ(t.value(state), 1.0);  // engaging by itself
  // Once engaged and parked again by the safe state, it stays parked: engage_on_start is once.
  run_steps(m, 1500, step);
  ASSERT_EQ(t.value(state), 2.0);
  safe.set(1);
  run_steps(m, 3000, step);
  safe.set(0);
  run_steps(m, 10, step);
  EXPECT_EQ(t.value(state), 0.0);
}

TEST(MotionComponentTest, TheCabsEmergencyStopButtonEStopsThePlatform) {
  SignalTable t;
  declare_vehicle_motion(t);
  declare_safe_state(t);
  const Signal buttons = t.add("input/buttons", {.unit = "bits", .kind = SignalKind::integer});
  MotionComponent m(t, load_motion_settings(kPlatform, kWashout), nullptr);
  const SignalId state = t.resolve("motion/state");
  std::int64_t step = 0;
  buttons.set(0x2 | 0x100);  // ignition, low range: not the e-stop
  run_steps(m, 1500, step);
  ASSERT_EQ(t.value(state), 2.0);
  buttons.set(0x2 | 0x200);  // the e-stop button
  run_steps(m, 1, step);
  EXPECT_EQ(t.value(state), 4.0);
  buttons.set(0x2);  // released: still e-stopped (latched) until a reset
  run_steps(m, 1000, step);
  EXPECT_EQ(t.value(state), 4.0);
  ASSERT_EQ(t.try_set(t.resolve("motion/command"), 4), "");
  run_steps(m, 1, step);
  EXPECT_NE(t.value(state), 4.0);
}

TEST(MotionComponentTest, EngagesCuesAndParksOnSafeState) {
  SignalTable t;
  declare_vehicle_motion(t);
  declare_safe_state(t);
  MotionComponent m(t, load_motion_settings(kPlatform, kWashout), nullptr);
  const SignalId state = t.resolve("motion/state");
  std::int64_t step = 0;
  run_steps(m, 1, step);
  EXPECT_EQ(t.value(state), 1.0);  // engaging by itself
  run_steps(m, 1500, step);
  ASSERT_EQ(t.value(state), 2.0);
  run_steps(m, 300, step);
  // Accelerate: surge cue, then pitch up, and the felt force follows.
  ASSERT_EQ(t.try_set(t.resolve("driver/fx"), 2.0), "");
  run_steps(m, 50, step);
  EXPECT_GT(t.value(t.resolve("motion/x")), 0.01);
  run_steps(m, 1000, step);
  EXPECT_LT(t.value(t.resolve("motion/pitch")), -0.05);
  EXPECT_GT(t.value(t.resolve("motion/felt/fx")), 1.0);
  for (int i = 0; i < 6; ++i) {
    const double l = t.value(t.resolve("motion/actuator/" + std::to_string(i) + "/length"));
    EXPECT_GT(l, 1.0);
    EXPECT_LT(l, 1.5);
  }
  // Lost link: smoothly back to neutral and parked.
  ASSERT_EQ(t.try_set(t.resolve("session/safe_state"), 1), "");
  run_steps(m, 1, step);
  EXPECT_EQ(t.value(state), 3.0);
  run_steps(m, 3000, step);
  EXPECT_EQ(t.value(state), 0.0);
  EXPECT_NEAR(t.value(t.resolve("motion/actuator/0/length")), 1.01, 1e-6);
  // Back on by command only.
  ASSERT_EQ(t.try_set(t.resolve("session/safe_state"), 0), "");
  run_steps(m, 10, step);
  EXPECT_EQ(t.value(state), 0.0);
  ASSERT_EQ(t.try_set(t.resolve("motion/command"), 1), "");
  run_steps(m, 1, step);
  EXPECT_EQ(t.value(state), 1.0);
  EXPECT_EQ(t.value(t.resolve("motion/command")), 0.0);
}

TEST(MotionComponentTest, ATableWithoutTheVehicleIsOneClearError) {
  SignalTable t;
  declare_safe_state(t);
  try {
    MotionComponent m(t, load_motion_settings(kPlatform, kWashout), nullptr);
    FAIL() << "the motion ran on inputs nobody declares";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown signal 'driver/fx'"), std::string::npos) << e.what();
  }
}

TEST(MotionComponentTest, ReloadIsSmoothAndEstopLatches) {
  SignalTable t;
  declare_vehicle_motion(t);
  declare_safe_state(t);
  const MotionSettings s = load_motion_settings(kPlatform, kWashout);
  MotionComponent m(t, s, nullptr);
  std::int64_t step = 0;
  run_steps(m, 1800, step);
  ASSERT_EQ(m.frame().state, PlatformState::engaged);
  ASSERT_EQ(t.try_set(t.resolve("driver/fy"), 3.0), "");
  run_steps(m, 100, step);
  MotionSettings tuned = s;
  tuned.washout.translation[1].scale = 1.0;
  tuned.washout.tilt.scale = 1.0;
  const Lengths before = m.frame().lengths;
  m.reload(tuned);
  run_steps(m, 1, step);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_LT(std::abs(m.frame().lengths[i] - before[i]), 0.6 * 0.01 + 1e-12);
  ASSERT_EQ(t.try_set(t.resolve("motion/command"), 3), "");
  run_steps(m, 300, step);
  EXPECT_EQ(m.frame().state, PlatformState::estop);
  ASSERT_EQ(t.try_set(t.resolve("motion/command"), 4), "");
  run_steps(m, 1, step);
  EXPECT_EQ(m.frame().state, PlatformState::parked);
}

TEST(OfflineWashout, CsvInputErrorsNameTheLine) {
  const auto p = write_temp("in.csv", "t,fx,fy,fz,p,q,r\n0,0,0,9.81,0,0,0\n0.01,1,0,nan,0,0,0\n");
  try {
    read_input_csv(p);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(std::string(e.what()).find("fz"), std::string::npos);
  }
  EXPECT_THROW(read_input_csv(write_temp("in2.csv", "t,fx,fy\n0,0,0\n")), InputError);
  EXPECT_THROW(read_input_csv(write_temp("in3.csv", "t,fx,fy,fz,p,q,r\n1,0,0,9.8,0,0,0\n0.5,0,0,9.8,0,0,0\n")),
               InputError);
  const auto ok = read_input_csv(write_temp("in4.csv", "t,fx,fy,fz,p,q,r\n0,0,0,9.81,0,0,0\n0.5,1,0,9.81,0,0,0.1\n"));
  ASSERT_EQ(ok.size(), 2u);
  EXPECT_DOUBLE_EQ(ok[1].in.angular_velocity.z(), 0.1);
}

TEST(OfflineWashout, BrakingProfileWritesCsvAndPlot) {
  const MotionSettings s = load_motion_settings(kPlatform, kWashout);
  const OfflineRun run = run_offline(s, synthetic_profile("braking", 10.0, 0.01), 0.01);
  ASSERT_EQ(run.frames.size(), 1001u);
  for (const auto& f : run.frames) EXPECT_EQ(f.state, PlatformState::engaged);
  double max_pitch = 0;
  for (const auto& f : run.frames) max_pitch = std::max(max_pitch, f.pose.pitch);
  EXPECT_GT(max_pitch, 0.02);  // braking: nose down
  const auto csv = std::filesystem::temp_directory_path() / "cabsim_motion_out.csv";
  const auto svg = std::filesystem::temp_directory_path() / "cabsim_motion_out.svg";
  write_output_csv(csv, run);
  write_plot_svg(svg, run, s);
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "t,x,y,z,roll,pitch,yaw,l1,l2,l3,l4,l5,l6,sf_x,sf_y,sf_z,w_x,w_y,w_z,state");
  std::ifstream plot(svg);
  const std::string text((std::istreambuf_iterator<char>(plot)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("<svg"), std::string::npos);
  EXPECT_NE(text.find("felt fx"), std::string::npos);
  EXPECT_NE(text.find("actuator 6"), std::string::npos);
  EXPECT_GE(std::count(text.begin(), text.end(), '\n'), 50);
}
