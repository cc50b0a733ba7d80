// OutSim output (motion/outsim_component.hpp): a UDP listener on loopback receives the packets
// and decodes them by PROTOCOLS-EXTERNAL.md's layout; each one matches the signals of the step
// it was made from — a bare table with a known attitude, and a real session driving the default
// scenario (the vehicle, physics and virtual driver all running).
#include <bit>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>
#include <thread>
#include <utility>  // Boost 1.74 Asio uses std::exchange without including it (C++20)

#include <boost/asio.hpp>
#include <gtest/gtest.h>

#include "motion/outsim_component.hpp"
#include "sim/core/error.hpp"
#include "sim/session/session.hpp"

using namespace cabsim;
using namespace cabsim::motion;
namespace asio = boost::asio;

namespace {
const std::filesystem::path kSource = CABSIM_SOURCE_DIR;
const char* kNames[15] = {"vehicle/x",  "vehicle/y",  "vehicle/z",  "vehicle/roll", "vehicle/pitch",
                          "vehicle/yaw", "vehicle/vx", "vehicle/vy", "vehicle/vz",   "vehicle/fx",
                          "vehicle/fy",  "vehicle/fz", "vehicle/p",  "vehicle/q",    "vehicle/r"};

std::uint32_t le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 | static_cast<std::uint32_t>(p[2]) << 16 |
         static_cast<std::uint32_t>(p[3]) << 24;
}
float f32(const std::uint8_t* p) { return std::bit_cast<float>(le32(p)); }

struct Decoded {
  std::uint32_t time_ms;
  double ang_vel[3], heading, pitch, roll, accel[3], vel[3], pos[3];
};
Decoded decode(const std::uint8_t* d) {
  Decoded o{};
  o.time_ms = le32(d);
  for (int i = 0; i < 3; ++i) o.ang_vel[i] = f32(d + 4 + 4 * i);
  o.heading = f32(d + 16);
  o.pitch = f32(d + 20);
  o.roll = f32(d + 24);
  for (int i = 0; i < 3; ++i) o.accel[i] = f32(d + 28 + 4 * i);
  for (int i = 0; i < 3; ++i) o.vel[i] = f32(d + 40 + 4 * i);
  for (int i = 0; i < 3; ++i) o.pos[i] = static_cast<std::int32_t>(le32(d + 52 + 4 * i)) / 65536.0;
  return o;
}

// What the packet must say for these 15 signal values, written out independently of the
// component: R = Rz(yaw) Ry(pitch) Rx(roll) by its matrix, a = R f + (0, 0, -9.81), w = R (p, q, r).
void expect_matches(const Decoded& d, const std::array<double, 15>& v) {
  const double cr = std::cos(v[3]), sr = std::sin(v[3]), cp = std::cos(v[4]), sp = std::sin(v[4]), cy = std::cos(v[5]),
               sy = std::sin(v[5]);
  const double R[3][3] = {{cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr},
                          {sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr},
                          {-sp, cp * sr, cp * cr}};
  for (int i = 0; i < 3; ++i) {
    const double a = R[i][0] * v[9] + R[i][1] * v[10] + R[i][2] * v[11] - (i == 2 ? 9.81 : 0.0);
    const double w = R[i][0] * v[12] + R[i][1] * v[13] + R[i][2] * v[14];
    EXPECT_NEAR(d.accel[i], a, 1e-4 * (1.0 + std::abs(a))) << "accel " << i;
    EXPECT_NEAR(d.ang_vel[i], w, 1e-5 * (1.0 + std::abs(w))) << "angular velocity " << i;
    EXPECT_NEAR(d.vel[i], v[6 + i], 1e-5 * (1.0 + std::abs(v[6 + i]))) << "velocity " << i;
    EXPECT_NEAR(d.pos[i], v[static_cast<std::size_t>(i)], 1.0 / 65536.0) << "position " << i;
  }
  EXPECT_NEAR(d.heading, std::remainder(v[5] - std::numbers::pi / 2, 2 * std::numbers::pi), 1e-5);
  EXPECT_NEAR(d.pitch, -v[4], 1e-6);  // LFS: nose up positive; cabsim (ISO): nose down
  EXPECT_NEAR(d.roll, v[3], 1e-6);
}

struct Listener {
  asio::io_context ctx;
  asio::ip::udp::socket socket{ctx, asio::ip::udp::endpoint(asio::ip::make_address("127.0.0.1"), 0)};
  std::string uri() const { return "udp:127.0.0.1:" + std::to_string(socket.local_endpoint().port()); }
  // Every packet that is there within `wait` (and after it, until none is left).
  std::vector<std::vector<std::uint8_t>> drain(std::chrono::milliseconds wait) {
    std::vector<std::vector<std::uint8_t>> out;
    const auto until = std::chrono::steady_clock::now() + wait;
    while (std::chrono::steady_clock::now() < until || socket.available() > 0) {
      if (socket.available() == 0) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        continue;
      }
      std::vector<std::uint8_t> b(256);
      b.resize(socket.receive(asio::buffer(b)));
      out.push_back(std::move(b));
    }
    return out;
  }
};

// Keeps every step's values of the 15 signals, by time in ms (the packet's clock).
class Snapshots : public Component {
public:
  explicit Snapshots(const SignalTable& s) : signals_(s) {
    for (std::size_t i = 0; i < 15; ++i) id_[i] = s.resolve(kNames[i]);
  }
  void on_external_step(const StepContext& ctx) override {
    std::array<double, 15> v{};
    for (std::size_t i = 0; i < 15; ++i) v[i] = signals_.value(id_[i]);
    by_ms[static_cast<std::uint32_t>(std::llround(ctx.time_s * 1000.0))] = v;
  }
  std::map<std::uint32_t, std::array<double, 15>> by_ms;

private:
  const SignalTable& signals_;
  std::array<SignalId, 15> id_{};
};
}  // namespace

TEST(OutSim, PacketsCarryTheTablesMotionInLfsAxes) {
  SignalTable t;
  std::array<Signal, 15> s;
  for (std::size_t i = 0; i < 15; ++i) s[i] = t.add_real(kNames[i], "");
  // Parked on a slope (pitched and rolled, facing north-east): the specific force is gravity's
  // reaction seen in the vehicle frame, so the acceleration the packet carries is zero.
  const std::array<double, 15> v{12.5, -40.25, 3.0, -0.1, 0.2, 0.7, 1.5, -0.5, 0.1, 0, 0, 0, 0.02, -0.03, 0.5};
  for (std::size_t i = 0; i < 15; ++i) s[i].set(v[i]);
  const double cr = std::cos(v[3]), sr = std::sin(v[3]), cp = std::cos(v[4]), sp = std::sin(v[4]);
  s[9].set(-sp * 9.81);  // R^T (0, 0, 9.81): the third row of R
  s[10].set(cp * sr * 9.81);
  s[11].set(cp * cr * 9.81);
  std::array<double, 15> now{};
  for (std::size_t i = 0; i < 15; ++i) now[i] = s[i].get();

  Listener rx;
  OutSimComponent out(t, rx.uri(), 0.01);
  out.on_external_step(StepContext{1, 2.5, 0.01});
  const auto packets = rx.drain(std::chrono::milliseconds(500));
  ASSERT_EQ(packets.size(), 1u);  // one step, one packet: nothing resent without a new step
  ASSERT_EQ(packets[0].size(), 64u);
  const Decoded d = decode(packets[0].data());
  EXPECT_EQ(d.time_ms, 2500u);
  expect_matches(d, now);
  for (double a : d.accel) EXPECT_NEAR(a, 0.0, 1e-5);
  EXPECT_GT(d.ang_vel[2], 0.4);  // turning left seen from above: +Z
}

TEST(OutSim, RefusesWhatIsNotUdp) {
  SignalTable t;
  for (const char* n : kNames) t.add_real(n, "");
  EXPECT_THROW(OutSimComponent(t, "serial:/dev/ttyS0", 0.01), InputError);
  EXPECT_THROW(OutSimComponent(t, "udp:127.0.0.1", 0.01), InputError);
  SignalTable bare;  // a table without the vehicle: one clear error naming what is missing
  EXPECT_THROW(OutSimComponent(bare, "udp:127.0.0.1:4123", 0.01), InputError);
}

TEST(OutSim, ASessionsPacketsMatchItsSignalsStepByStep) {
  session::SessionOptions o;
  o.scenario_file = kSource / "content/scenarios/default.toml";
  o.duration_s = 1.0;
  o.quiet = true;  // real time: one packet an external step
  session::Session s(o);
  Listener rx;
  s.manager().add_component<OutSimComponent>(s.signals(), rx.uri(), s.manager().clock().external_step_s());
  auto& snap = s.manager().add_component<Snapshots>(s.signals());
  s.run();
  const auto packets = rx.drain(std::chrono::milliseconds(100));
  // 100 steps in 1 s; the sender on a loaded machine may skip some, never most.
  ASSERT_GE(packets.size(), 30u);
  std::uint32_t last_ms = 0;
  double max_speed = 0;
  for (const auto& p : packets) {
    ASSERT_EQ(p.size(), 64u);
    const Decoded d = decode(p.data());
    EXPECT_GT(d.time_ms, last_ms);  // in order, each step at most once
    last_ms = d.time_ms;
    const auto it = snap.by_ms.find(d.time_ms);
    ASSERT_NE(it, snap.by_ms.end()) << "no step at " << d.time_ms << " ms";
    expect_matches(d, it->second);
    max_speed = std::max(max_speed, std::hypot(d.vel[0], d.vel[1]));
  }
  EXPECT_GT(max_speed, 0.1);  // the virtual driver pulls away: the packets carry a moving vehicle
}
