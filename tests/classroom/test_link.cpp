#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <thread>

#include "classroom/dds_link.hpp"

using namespace cabsim::classroom;

namespace {
// Loopback only, so the test neither needs nor disturbs a network; its own domain, so tests
// running beside it (other classroom tests) do not see its samples.
void loopback_only() {
  setenv("CYCLONEDDS_URI",
         "<CycloneDDS><Domain><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces></General></Domain></CycloneDDS>",
         1);
}

template <class Take>
auto wait_for(Take take, double limit_s = 10.0) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit_s);
  auto got = take();
  while (got.empty() && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    got = take();
  }
  return got;
}
}  // namespace

// Two participants (two cabs, or a cab and the station) in one classroom: the session record
// reaches one that joins after it was written (transient local), entity states flow while both
// are there, a command goes back, and a participant never reads its own samples.
TEST(ClassroomLink, TwoParticipantsExchangeEveryTopic) {
  loopback_only();
  ClassroomLink a(LinkOptions{"test-exchange", 41});
  SessionRecord record;
  record.cab_id = "a";
  record.trainee = "Pte. Jan Novák";
  record.scenario = "content/scenarios/road_loop.toml";
  record.alarms = {"stuck", "collision"};
  a.publish(record);

  ClassroomLink b(LinkOptions{"test-exchange", 41});
  const auto records = wait_for([&] { return b.take_session_records(); });
  ASSERT_EQ(records.size(), 1u) << "the late joiner gets the record written before it joined";
  EXPECT_EQ(records[0].sample.trainee, "Pte. Jan Novák");
  EXPECT_EQ(records[0].sample.scenario, "content/scenarios/road_loop.toml") << "an image generator loads its terrain";
  EXPECT_EQ(records[0].sample.alarms, (std::vector<std::string>{"stuck", "collision"}));

  EntityState s;
  s.cab_id = "a";
  s.position_m = {1.0, 2.0, 3.0};
  s.wheels = {{0.25, 10.0, 0.1}, {0.0, 10.0, 0.1}};
  s.visibility_m = 150.0;
  s.time_of_day_h = 21.5;
  s.objects = {{{20.0, -80.0, 0.5}, {0.0, 0.1, 1.5}, false}, {{-40.0, -80.0, 0.4}, {0.0, 0.0, 0.0}, true}};
  auto states = wait_for([&] {
    s.sent_unix_ns = unix_now_ns();
    a.publish(s);  // best effort: sent until one arrives (discovery takes a moment)
    return b.take_entity_states();
  });
  ASSERT_FALSE(states.empty());
  EXPECT_EQ(states.back().sample.position_m.y, 2.0);
  ASSERT_EQ(states.back().sample.wheels.size(), 2u);
  EXPECT_FLOAT_EQ(static_cast<float>(states.back().sample.wheels[0].steer_rad), 0.25f);
  EXPECT_GE(states.back().received_unix_ns, states.back().sample.sent_unix_ns);
  EXPECT_EQ(states.back().sample.visibility_m, 150.0) << "the weather an image generator draws";
  EXPECT_EQ(states.back().sample.time_of_day_h, 21.5);
  ASSERT_EQ(states.back().sample.objects.size(), 2u) << "the scenario's objects, for the image generators";
  EXPECT_EQ(states.back().sample.objects[0].position_m.x, 20.0);
  EXPECT_FLOAT_EQ(static_cast<float>(states.back().sample.objects[0].attitude_rad.z), 1.5f);
  EXPECT_FALSE(states.back().sample.objects[0].enabled);
  EXPECT_TRUE(states.back().sample.objects[1].enabled);
  EXPECT_TRUE(a.take_entity_states().empty()) << "a does not read its own samples";

  b.publish(Command{"a", kTypeVersion, 1, "pause"});
  const auto commands = wait_for([&] { return a.take_commands(); });
  ASSERT_EQ(commands.size(), 1u);
  EXPECT_EQ(commands[0].sample.action, "pause");
}

TEST(ClassroomLink, ADomainOutOfRangeIsRefusedWithTheRange) {
  try {
    ClassroomLink link(LinkOptions{"x", 233});
    FAIL() << "domain 233 accepted";
  } catch (const LinkError& e) {
    EXPECT_STREQ(e.what(), "classroom: DDS domain 233 is out of range (0 to 232)");
  }
}
