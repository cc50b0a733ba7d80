#include <bit>
#include <chrono>
#include <cstring>
#include <thread>
#include <utility>

#include <boost/asio.hpp>
#include <gtest/gtest.h>

#include "motion/link.hpp"
#include "motion/moog.hpp"
#include "motion/motion_component.hpp"
#include "tests/motion/motion_test_signals.hpp"
#include "sim/core/signals.hpp"
#include "tests/support/test_support.hpp"

using namespace cabsim::motion;

namespace {
std::uint32_t be(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}
std::uint32_t le(const std::uint8_t* p) {
  return (std::uint32_t{p[3]} << 24) | (std::uint32_t{p[2]} << 16) | (std::uint32_t{p[1]} << 8) | p[0];
}
std::array<std::uint8_t, 40> response(std::uint32_t faults, std::uint32_t state, float heave) {
  std::array<std::uint8_t, 40> r{};
  const auto put = [&](std::size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) r[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (24 - 8 * i));
  };
  put(0, faults);
  put(8, state);
  put(20, std::bit_cast<std::uint32_t>(heave));
  return r;
}
}  // namespace

TEST(Moog, CommandIsEightBigEndianWordsInMoogAxisOrder) {
  const Pose p{0.1, 0.2, -0.05, 0.01, 0.02, 0.03};
  const auto d = moog_encode_command(MoogCommand::new_position, p);
  EXPECT_EQ(be(d.data()), 130u);
  EXPECT_EQ(d[3], 130);
  EXPECT_EQ(be(d.data() + 4), std::bit_cast<std::uint32_t>(0.01f));    // roll
  EXPECT_EQ(be(d.data() + 8), std::bit_cast<std::uint32_t>(0.02f));    // pitch
  EXPECT_EQ(be(d.data() + 12), std::bit_cast<std::uint32_t>(-0.05f));  // heave
  EXPECT_EQ(be(d.data() + 16), std::bit_cast<std::uint32_t>(0.1f));    // surge
  EXPECT_EQ(be(d.data() + 20), std::bit_cast<std::uint32_t>(0.03f));   // yaw
  EXPECT_EQ(be(d.data() + 24), std::bit_cast<std::uint32_t>(0.2f));    // lateral
  EXPECT_EQ(be(d.data() + 28), 0u);
  EXPECT_EQ(moog_command_for(PlatformState::engaging), MoogCommand::engage);
  EXPECT_EQ(moog_command_for(PlatformState::engaged), MoogCommand::new_position);
  EXPECT_EQ(moog_command_for(PlatformState::estop), MoogCommand::park);
  EXPECT_EQ(moog_command_for(PlatformState::fault), MoogCommand::park);
}

TEST(Moog, ResponseDecodingAndMalformedFeedback) {
  const auto r = response(0x8000 | 0x0080 | 0x0002, 0x20 | 3, 0.25f);
  const auto f = moog_decode_response(r);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->machine_state(), 3);
  EXPECT_STREQ(moog_machine_state_name(f->machine_state()), "engaged");
  EXPECT_EQ(f->command_mode(), 1);
  EXPECT_FLOAT_EQ(f->dof[2], 0.25f);
  EXPECT_EQ(moog_fault_names(f->faults), "e-stop, watchdog, envelope");
  EXPECT_EQ(moog_fault_names(0x0200 | 0x0100 | 0x0008 | 0x0001), "command range error, invalid frame, comm, torque monitor");
  EXPECT_FALSE(moog_decode_response(std::span<const std::uint8_t>(r.data(), 39)));
  EXPECT_FALSE(moog_decode_response(response(0, 3, std::numeric_limits<float>::quiet_NaN())));
}

TEST(OutSim, PacketLayoutAndAxes) {
  OutSimState s;
  s.time_s = 1.234;
  s.yaw = M_PI / 2;  // facing north: LFS heading 0
  s.pitch = 0.1;     // ISO nose down: LFS pitch negative
  s.roll = 0.05;
  s.acceleration_world = Vec3(1, 2, 3);
  s.position_world = Vec3(1.5, -2.0, 0.25);
  std::size_t size = 0;
  const auto d = outsim_encode(s, std::nullopt, size);
  EXPECT_EQ(size, 64u);
  EXPECT_EQ(le(d.data()), 1234u);
  EXPECT_NEAR(std::bit_cast<float>(le(d.data() + 16)), 0.0f, 1e-7);
  EXPECT_FLOAT_EQ(std::bit_cast<float>(le(d.data() + 20)), -0.1f);
  EXPECT_FLOAT_EQ(std::bit_cast<float>(le(d.data() + 24)), 0.05f);
  EXPECT_FLOAT_EQ(std::bit_cast<float>(le(d.data() + 32)), 2.0f);
  EXPECT_EQ(static_cast<std::int32_t>(le(d.data() + 52)), 98304);
  EXPECT_EQ(static_cast<std::int32_t>(le(d.data() + 56)), -131072);
  outsim_encode(s, 7, size);
  EXPECT_EQ(size, 68u);
}

// A fake base on loopback: the host sends DOF mode first, then park words while parked, at
// 60 Hz; the base's answers (and one malformed one) come back through moog_status().
TEST(Moog, LinkTalksToAFakeBase) {
  namespace asio = boost::asio;
  asio::io_context ctx;
  asio::ip::udp::socket base(ctx, asio::ip::udp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
  PlatformLink link("moog:127.0.0.1:" + std::to_string(base.local_endpoint().port()), 0.01);
  ASSERT_TRUE(link.is_moog());
  MotionSettings settings;
  MotionCueing cue(settings, 0.01);
  link.publish(cue.step(0, {}));
  std::vector<std::uint32_t> words;
  std::array<std::uint8_t, 64> buf{};
  asio::ip::udp::endpoint host;
  for (int k = 0; k < 40; ++k) {
    for (int tries = 0; tries < 2000 && base.available() == 0; ++tries)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    ASSERT_GT(base.available(), 0u);
    const std::size_t n = base.receive_from(asio::buffer(buf), host);
    ASSERT_EQ(n, 32u);
    words.push_back(be(buf.data()));
    if (k == 5) {
      const std::array<std::uint8_t, 7> junk{1, 2, 3, 4, 5, 6, 7};
      base.send_to(asio::buffer(junk), host);
    } else {
      base.send_to(asio::buffer(response(0x0080, 2, 0.0f)), host);
    }
  }
  EXPECT_EQ(words.front(), 170u);  // DOF mode first
  EXPECT_EQ(words.back(), 210u);   // parked: park
  // The link's I/O thread takes the last answer in its own time: wait for it, never a fixed sleep.
  EXPECT_TRUE(cabsim::test::wait_until([&] { return link.moog_status().machine_state == 2 && link.moog_status().answered; }));
  const auto st = link.moog_status();
  EXPECT_TRUE(st.answered);
  EXPECT_EQ(st.machine_state, 2);
  EXPECT_EQ(st.faults, 0x0080u);
  EXPECT_EQ(st.malformed, 1u);
}

// A base that answers "fault 2" with the envelope and comm bits: the component reports it once,
// naming the state and the faults, and (with no handler) e-stops the platform; a latched fault
// bit in standby is not a fault state.
TEST(Moog, FaultStateIsReportedOnceAndStopsThePlatform) {
  EXPECT_FALSE(moog_state_is_fault(2));
  EXPECT_TRUE(moog_state_is_fault(8) && moog_state_is_fault(9) && moog_state_is_fault(10));
  EXPECT_FALSE(moog_state_is_fault(11));
  namespace asio = boost::asio;
  for (const bool with_handler : {true, false}) {
    asio::io_context ctx;
    asio::ip::udp::socket base(ctx, asio::ip::udp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
    cabsim::SignalTable signals;
    cabsim::test::declare_vehicle_motion(signals);
    cabsim::test::declare_safe_state(signals);
    MotionSettings settings;
    MotionComponent motion(signals, settings, ("moog:127.0.0.1:" + std::to_string(base.local_endpoint().port())).c_str());
    std::vector<std::string> reports;
    if (with_handler) motion.on_base_fault([&](const std::string& why) { reports.push_back(why); });
    std::array<std::uint8_t, 64> buf{};
    asio::ip::udp::endpoint host;
    std::int64_t step = 0;
    for (int k = 0; k < 60; ++k) {  // the base answers each command; the session steps meanwhile
      for (int tries = 0; tries < 2000 && base.available() == 0; ++tries) {
        motion.on_external_step(cabsim::StepContext{step, step * 0.01, 0.01});
        ++step;
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      ASSERT_GT(base.available(), 0u);
      base.receive_from(asio::buffer(buf), host);
      base.send_to(asio::buffer(k < 10 ? response(0, 2, 0.0f) : response(0x0002 | 0x0008, 9, 0.0f)), host);
    }
    for (int k = 0; k < 20; ++k, ++step) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      motion.on_external_step(cabsim::StepContext{step, step * 0.01, 0.01});
    }
    EXPECT_EQ(signals.value(signals.resolve("motion/moog/state")), 9.0);
    if (with_handler) {
      ASSERT_EQ(reports.size(), 1u) << "reported once, when the fault came";
      EXPECT_EQ(reports[0], "the Moog base reports fault 2 (comm, envelope)");
    } else {
      EXPECT_EQ(static_cast<int>(signals.value(signals.resolve("motion/state"))), static_cast<int>(PlatformState::estop));
    }
  }
}
