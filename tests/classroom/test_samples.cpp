#include <gtest/gtest.h>

#include <limits>

#include "classroom/samples.hpp"

using namespace cabsim::classroom;

namespace {
EntityState good() {
  EntityState s;
  s.cab_id = "cab-2";
  s.vehicle_kind = "truck_6x6";
  s.position_m = {120.0, -40.0, 3.0};
  s.wheels = {{0.1, 5.0, 0.05}};
  return s;
}
}  // namespace

TEST(ClassroomSamples, AGoodStatePassesAndRoundTripsThroughTheRecordingsJson) {
  EntityState s = good();
  s.velocity_mps = {1.0 / 3.0, 2.0, 0.0};
  s.sample_number = 42;
  s.sent_unix_ns = 1766000000123456789;
  EXPECT_EQ(check(s), "");
  const EntityState back = entity_state_from_json(nlohmann::json::parse(to_json(s).dump()));
  EXPECT_EQ(back.cab_id, s.cab_id);
  EXPECT_EQ(back.sample_number, 42u);
  EXPECT_EQ(back.position_m.x, s.position_m.x) << "positions round-trip exactly";
  EXPECT_EQ(back.velocity_mps.x, static_cast<double>(static_cast<float>(s.velocity_mps.x))) << "rates to a float's precision";
  const EntityState again = entity_state_from_json(nlohmann::json::from_msgpack(nlohmann::json::to_msgpack(to_json(back))));
  EXPECT_EQ(again.velocity_mps.x, back.velocity_mps.x) << "and then exactly, through MessagePack too";
  ASSERT_EQ(back.wheels.size(), 1u);
  EXPECT_EQ(back.wheels[0].spin_rad_s, 5.0);
}

TEST(ClassroomSamples, BadStatesAreNamedNotUsed) {
  EntityState s = good();
  s.type_version = 7;
  EXPECT_EQ(check(s), "type version 7 (this build reads version 3)");
  s = good();
  s.position_m.x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(check(s), "a non-finite number in the pose or its rates");
  s = good();
  s.position_m.y = 2.0e6;
  EXPECT_EQ(check(s), "a pose out of the world (|x|, |y|, |z| up to 1e6 m)");
  s = good();
  s.wheels[0].travel_m = std::numeric_limits<double>::infinity();
  EXPECT_EQ(check(s), "a non-finite wheel pose");
  s = good();
  s.cab_id = "../etc";
  EXPECT_NE(check(s).find("letters, digits"), std::string::npos);
  s = good();
  s.velocity_mps.x = 1e4;
  EXPECT_EQ(check(s), "a velocity over 200 m/s");
  s = good();
  s.visibility_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(check(s), "a visibility out of 1 to 100000 m");
  s = good();
  s.time_of_day_h = 25.0;
  EXPECT_EQ(check(s), "a time of day out of 0 to 24 h");
  s = good();
  s.objects = {{{1.0, 2.0, 0.3}, {0.0, 0.0, std::numeric_limits<double>::infinity()}, true}};
  EXPECT_EQ(check(s), "a non-finite object pose");
  s.objects[0].attitude_rad.z = 0.0;
  s.objects[0].position_m.x = -3e6;
  EXPECT_EQ(check(s), "an object out of the world (|x|, |y|, |z| up to 1e6 m)");
}

TEST(ClassroomSamples, CabIdsAndCommands) {
  EXPECT_EQ(check_cab_id("cab_01-b"), "");
  EXPECT_NE(check_cab_id(""), "");
  EXPECT_NE(check_cab_id(std::string(33, 'a')), "");
  EXPECT_NE(check_cab_id("a/b"), "");
  Command c{"*", kTypeVersion, 1, "pause"};
  EXPECT_EQ(check(c), "");
  c.action = "self-destruct";
  EXPECT_EQ(check(c), "an unknown action \"self-destruct\" (pause, resume, estop)");
}
