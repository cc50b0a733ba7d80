#include <gtest/gtest.h>

#include <BulletDynamics/Dynamics/btRigidBody.h>

#include "classroom/peers.hpp"
#include "sim/session/session.hpp"

using namespace cabsim;
using namespace cabsim::classroom;

namespace {
session::SessionOptions fast(double duration_s) {
  session::SessionOptions o;
  o.duration_s = duration_s;
  o.fast = true;
  o.quiet = true;
  return o;
}

nlohmann::json announce(const std::string& id) {
  return {{"id", id}, {"vehicle", "truck_6x6"}, {"size", {6.0, 2.4, 1.5}}, {"offset", {0.0, 0.0, 0.5}}, {"wheels", 6}, {"known", true}};
}

nlohmann::json state_at(const std::string& id, double x, double y, double z, double yaw) {
  EntityState s;
  s.cab_id = id;
  s.vehicle_kind = "truck_6x6";
  s.position_m = {x, y, z};
  s.attitude_rad = {0.0, 0.0, yaw};
  s.wheels.resize(6);
  nlohmann::json j = to_json(s);
  j["age_s"] = 0.0;
  return j;
}
}  // namespace

// A remote cab parked across this cab's path: the body hits it (the contact is in Bullet, so it
// is felt: an impact on the body), the collision is counted once, and a cab that stops sending
// turns stale after 1 s and leaves the world after 5 s.
TEST(PeerTable, ACabInThePathIsHitThenGoesStaleAndLeaves) {
  session::Session s(fast(12.0));
  auto& peers = s.manager().add_game_actor<PeerTable>(PeerTableDef{}, s.physics(), s.vehicle().chassis(), s.signals(),
                                                             s.manager().remote_vehicles());
  const btVector3 at = s.vehicle().chassis().getWorldTransform().getOrigin();
  const double yaw = s.signals().value(s.signals().resolve("vehicle/yaw"));
  const double ahead = 6.0;
  peers.apply({{"new", {announce("t1")}},
               {"states", {state_at("t1", at.x() + ahead * std::cos(yaw), at.y() + ahead * std::sin(yaw), at.z(), yaw + M_PI / 2)}}},
              0.0);
  SignalTable& t = s.signals();
  ASSERT_EQ(s.manager().remote_vehicles().size(), 1u) << "the render finds it there";
  EXPECT_EQ(s.manager().remote_vehicles()[0].signal_prefix, "peer/t1");
  EXPECT_EQ(s.manager().remote_vehicles()[0].wheels, 6u);
  EXPECT_EQ(t.value(t.resolve("peer/t1/length_m")), 6.0);
  const SignalId collision = t.resolve("classroom/collision"), live = t.resolve("classroom/peers"),
                 stale = t.resolve("peer/t1/stale"), impact = t.resolve("vehicle/impact_impulse_ns");
  bool hit = false;
  double max_impact = 0.0;
  double stale_at = -1.0, gone_at = -1.0;
  for (int step = 0; step < 1000; ++step) {
    const StepContext ctx = s.manager().step_external();
    hit = hit || t.value(collision) != 0.0;
    if (t.value(collision) != 0.0) max_impact = std::max(max_impact, t.value(impact));
    if (stale_at < 0 && t.value(stale) != 0.0) stale_at = ctx.time_s;
    if (gone_at < 0 && !peers.in_world("t1")) gone_at = ctx.time_s;
    if (step == 0) EXPECT_EQ(t.value(live), 1.0);
  }
  EXPECT_TRUE(hit) << "the virtual driver drives into the parked cab";
  EXPECT_GE(peers.collisions(), 1u);
  EXPECT_GT(max_impact, 0.0) << "the impact is felt on the body";
  EXPECT_NEAR(stale_at, 1.0, 0.011);
  EXPECT_NEAR(gone_at, 5.0, 0.011);
  EXPECT_EQ(t.value(live), 0.0);
  EXPECT_NEAR(t.value(t.resolve("peer/t1/age_s")), 10.0, 0.011);
}

TEST(PeerTable, MalformedBodiesThrowJsonErrorsAndChangeNothing) {
  session::Session s(fast(1.0));
  auto& peers = s.manager().add_game_actor<PeerTable>(PeerTableDef{}, s.physics(), s.vehicle().chassis(), s.signals(),
                                                             s.manager().remote_vehicles());
  EXPECT_THROW(peers.apply({{"new", {{{"id", "x"}}}}}, 0.0), nlohmann::json::exception);
  EXPECT_FALSE(peers.knows("x"));
  EXPECT_NO_THROW(peers.apply({{"states", {state_at("unknown", 0, 0, 0, 0)}}}, 0.0)) << "never announced: ignored";
  EXPECT_EQ(peers.samples_applied(), 0u);
}

// What another cab shows and sounds like reaches its signals: the lamps (brake, indicators,
// headlights), the engine's speed and load, so the render and the sound can find them.
TEST(PeerTable, ACabsLampsAndEngineReachItsSignals) {
  session::Session s(fast(1.0));
  auto& peers = s.manager().add_game_actor<PeerTable>(PeerTableDef{}, s.physics(), s.vehicle().chassis(), s.signals(),
                                                             s.manager().remote_vehicles());
  nlohmann::json st = state_at("t2", 50.0, 50.0, 0.0, 0.0);
  st["lamps"] = kLampBrake | kLampHeadlights;
  st["rpm"] = 1800.0;
  st["throttle"] = 0.4;
  peers.apply({{"new", {announce("t2")}}, {"states", {st}}}, 0.0);
  s.manager().step_external();
  const SignalTable& t = s.signals();
  EXPECT_EQ(t.value(t.resolve("peer/t2/lamp/brake")), 1.0);
  EXPECT_EQ(t.value(t.resolve("peer/t2/lamp/headlights")), 1.0);
  EXPECT_EQ(t.value(t.resolve("peer/t2/lamp/indicator_left")), 0.0);
  EXPECT_EQ(t.value(t.resolve("peer/t2/lamp/indicator_right")), 0.0);
  EXPECT_EQ(t.value(t.resolve("peer/t2/engine_rpm")), 1800.0);
  EXPECT_NEAR(t.value(t.resolve("peer/t2/throttle")), 0.4, 1e-6);
}
