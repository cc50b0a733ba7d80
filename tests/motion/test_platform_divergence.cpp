// A session whose vehicle diverges leaves the platform at rest (issue 22): the default scenario
// drives with the platform engaged on a live UDP link; NaN forced into the chassis ends the
// session, and before the link closes the platform is e-stopped to park frame by frame, every
// datagram inside the envelope (lengths, speeds, no jump the speed limit cannot explain).
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>
#include <utility>  // Boost 1.74 Asio uses std::exchange without including it (C++20)

#include <boost/asio.hpp>
#include <gtest/gtest.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>

#include "motion/link_protocol.hpp"
#include "motion/motion_component.hpp"
#include "sim/core/paths.hpp"
#include "sim/session/session.hpp"

using namespace cabsim;
using namespace cabsim::motion;
namespace asio = boost::asio;

namespace {
// Puts NaN into the chassis' velocity after external step `at_step`, as a diverging solver would.
class ForceNan final : public Component {
public:
  ForceNan(vehicle::Vehicle& v, std::int64_t at_step) : vehicle_(v), at_(at_step) {}
  void on_external_step(const StepContext& ctx) override {
    if (ctx.step == at_) vehicle_.chassis().setLinearVelocity(btVector3(std::numeric_limits<btScalar>::quiet_NaN(), 0, 0));
  }

private:
  vehicle::Vehicle& vehicle_;
  std::int64_t at_;
};

std::vector<LinkRecord> drain(asio::ip::udp::socket& socket, std::chrono::milliseconds quiet) {
  std::vector<LinkRecord> out;
  auto until = std::chrono::steady_clock::now() + quiet;
  while (std::chrono::steady_clock::now() < until) {
    if (socket.available() == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    std::array<std::uint8_t, 256> b{};
    const std::size_t n = socket.receive(asio::buffer(b));
    DecodeError error;
    const auto r = decode(std::span<const std::uint8_t>(b.data(), n), error);
    EXPECT_TRUE(r) << "an undecodable datagram: " << decode_error_name(error);
    if (r) out.push_back(*r);
    until = std::chrono::steady_clock::now() + quiet;
  }
  return out;
}
}  // namespace

TEST(PlatformDivergence, ADivergingVehicleLeavesThePlatformEStoppedAtPark) {
  asio::io_context io;
  asio::ip::udp::socket socket(io, asio::ip::udp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
  const std::string uri = "udp:127.0.0.1:" + std::to_string(socket.local_endpoint().port());
  const MotionSettings settings = load_motion_settings(resolve_content_path("calibration/platform.toml"),
                                                       resolve_content_path("calibration/washout.toml"));
  session::SessionOptions o;
  o.duration_s = 30.0;
  o.fast = true;
  o.quiet = true;
  session::Session s(o);
  auto& motion = s.manager().add_component<MotionComponent>(s.signals(), settings, uri.c_str(), 0.01);
  // 16 s in: engaged since about 12 s (the slow ramp from park), the cue faded in.
  s.manager().add_component<ForceNan>(s.vehicle(), 1600);
  const nlohmann::json summary = s.run();
  const auto frames = drain(socket, std::chrono::milliseconds(300));

  ASSERT_FALSE(summary["physics_ok"].get<bool>());
  ASSERT_DOUBLE_EQ(summary["sim_time_s"].get<double>(), 16.02);
  EXPECT_EQ(motion.envelope().state(), PlatformState::estop);
  EXPECT_TRUE(motion.envelope().resting_at_park());

  const PlatformGeometry& g = settings.geometry;
  const double park = settings.safety.park_length > 0 ? settings.safety.park_length : g.min_length + settings.safety.end_margin;
  const double tol = 1e-4;  // float32 on the wire
  ASSERT_FALSE(frames.empty());
  bool engaged = false;
  std::size_t after_stop = 0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const LinkRecord& f = frames[k];
    engaged = engaged || f.state == static_cast<std::uint16_t>(PlatformState::engaged);
    if (f.time_s > 16.02 + 1e-9) ++after_stop;
    for (std::size_t i = 0; i < 6; ++i) {
      ASSERT_GE(f.lengths[i], g.min_length - tol) << "frame " << k;
      ASSERT_LE(f.lengths[i], g.max_length + tol) << "frame " << k;
      ASSERT_LE(std::abs(f.velocities[i]), g.max_speed + tol) << "frame " << k;
      if (k > 0) {
        const double dt = f.time_s - frames[k - 1].time_s;
        ASSERT_GT(dt, 0.0) << "frame " << k << ": time must go on after the stop too";
        ASSERT_LE(std::abs(f.lengths[i] - frames[k - 1].lengths[i]), g.max_speed * dt + tol) << "a jump at frame " << k;
      }
    }
  }
  EXPECT_TRUE(engaged) << "the platform should have been engaged when the vehicle diverged";
  const LinkRecord& last = frames.back();
  EXPECT_EQ(last.state, static_cast<std::uint16_t>(PlatformState::estop));
  for (float l : last.lengths) EXPECT_NEAR(l, park, tol) << "the last frame must leave the platform at park";
  // From near neutral to park at the e-stop's speed takes a few tenths of a second: many frames.
  EXPECT_GE(after_stop, 10u) << "the ramp to park went out frame by frame";
}
