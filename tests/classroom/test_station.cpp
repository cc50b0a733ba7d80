// The instructor station's roster (classroom/station.hpp), fed samples and a wall-clock time by
// hand: no network. And one Station over a real DDS link on loopback (a cab's record and state in,
// a command out).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <thread>

#include "classroom/station.hpp"

using namespace cabsim::classroom;
using nlohmann::json;

namespace {
Received<SessionRecord> record(const std::string& id, std::uint64_t writer, const std::string& state = "running") {
  SessionRecord r;
  r.cab_id = id;
  r.trainee = "Trainee " + id;
  r.vehicle_kind = "light_utility_4x4";
  r.exercise = "slalom";
  r.state = state;
  r.time_s = 3.0;
  r.x_m = 10.0;
  r.y_m = 20.0;
  r.yaw_rad = 0.5;
  r.speed_mps = 1.0;
  r.score = 95.0;
  r.alarms = {"speeding"};
  r.console_url = "http://127.0.0.1:8081/";
  return {r, writer, 0};
}

Received<EntityState> state(const std::string& id, std::uint64_t writer, double t, double x) {
  EntityState s;
  s.cab_id = id;
  s.vehicle_kind = "light_utility_4x4";
  s.time_s = t;
  s.position_m = {x, 5.0, 1.0};
  s.attitude_rad = {0.0, 0.0, M_PI / 2};
  s.velocity_mps = {0.0, 4.0, 0.0};  // north, along the heading
  return {s, writer, 0};
}

const json* cab(const json& roster, const std::string& id) {
  for (const json& c : roster["cabs"])
    if (c["id"] == id) return &c;
  return nullptr;
}
}  // namespace

TEST(Roster, ListsEachCabFromItsRecordAndNewestState) {
  Roster roster;
  roster.add(record("a", 1), 100.0);
  json j = roster.to_json(100.1);
  ASSERT_EQ(j["cabs"].size(), 1u);
  const json& a = j["cabs"][0];
  for (const char* key : {"id", "trainee", "vehicle", "exercise", "state", "time_s", "x", "y", "yaw", "speed", "score", "alarms", "stale"})
    EXPECT_TRUE(a.contains(key)) << key;
  EXPECT_EQ(a["trainee"], "Trainee a");
  EXPECT_EQ(a["x"], 10.0) << "no entity state yet: the record's pose";
  EXPECT_EQ(a["time_s"], 3.0);
  EXPECT_EQ(a["alarms"], json::array({"speeding"}));
  EXPECT_EQ(a["stale"], false);
  EXPECT_EQ(a["link"], "ok");
  EXPECT_EQ(a["console_url"], "http://127.0.0.1:8081/");

  roster.add(state("a", 7, 4.5, 33.0), 100.2);
  roster.add(state("a", 7, 4.6, 34.0), 100.3);
  j = roster.to_json(100.3);
  const json& b = j["cabs"][0];
  EXPECT_EQ(b["x"], 34.0) << "the newest entity state's pose";
  EXPECT_EQ(b["time_s"], 4.6) << "the simulation time of that pose";
  EXPECT_NEAR(b["yaw"].get<double>(), M_PI / 2, 1e-12);
  EXPECT_NEAR(b["speed"].get<double>(), 4.0, 1e-9) << "along the heading";
  EXPECT_EQ(b["trainee"], "Trainee a") << "the record's fields stay";
}

TEST(Roster, StaleAfterOneSecondGoneAfterFive) {
  Roster roster;
  roster.add(record("a", 1), 0.0);
  roster.add(state("a", 2, 0.1, 1.0), 0.5);
  roster.add(record("b", 3), 0.5);
  roster.expire(1.4);
  json j = roster.to_json(1.4);
  EXPECT_EQ((*cab(j, "a"))["stale"], false) << "0.9 s since its last state";
  roster.expire(1.6);
  j = roster.to_json(1.6);
  EXPECT_EQ((*cab(j, "a"))["stale"], true) << "1.1 s without a state or record";
  EXPECT_EQ((*cab(j, "a"))["link"], "stale");
  EXPECT_EQ((*cab(j, "a"))["alarms"], json::array({"speeding", "link_lost"})) << "the station's own alarm is added";
  roster.add(record("b", 3), 4.0);  // b keeps talking
  roster.expire(5.4);
  ASSERT_NE(cab(roster.to_json(5.4), "a"), nullptr) << "4.9 s silent: still listed";
  roster.expire(5.6);
  j = roster.to_json(5.6);
  EXPECT_EQ(cab(j, "a"), nullptr) << "5.1 s silent: gone";
  ASSERT_NE(cab(j, "b"), nullptr);
  EXPECT_EQ((*cab(j, "b"))["stale"], true);
  EXPECT_EQ(roster.ids(), std::vector<std::string>{"b"});
  roster.add(state("a", 99, 0.0, 0.0), 6.0);  // back (a new process: another writer) after it left
  EXPECT_TRUE(roster.has("a"));
  EXPECT_EQ(roster.duplicates(), 0u);
}

TEST(Roster, AnEndedCabIsShownEndedForFiveSecondsThenLeaves) {
  Roster roster;
  roster.add(record("a", 1), 0.0);
  roster.add(record("a", 1, "ended"), 2.0);
  roster.expire(2.5);
  json j = roster.to_json(2.5);
  ASSERT_NE(cab(j, "a"), nullptr);
  EXPECT_EQ((*cab(j, "a"))["state"], "ended");
  roster.add(record("a", 1, "ended"), 3.0);  // re-sent: the first "ended" counts
  roster.expire(6.9);
  EXPECT_TRUE(roster.has("a"));
  roster.expire(7.1);
  EXPECT_FALSE(roster.has("a"));
}

TEST(Roster, BadSamplesAreDroppedAndCounted) {
  Roster roster;
  auto nan_state = state("a", 1, 1.0, std::numeric_limits<double>::quiet_NaN());
  roster.add(nan_state, 0.0);
  EXPECT_FALSE(roster.last_drop().empty());
  auto far = state("a", 1, 1.0, 5.0e6);
  roster.add(far, 0.0);
  auto foreign = record("a", 1);
  foreign.sample.type_version = kTypeVersion + 1;
  roster.add(foreign, 0.0);
  auto bad_id = record("no spaces allowed", 1);
  roster.add(bad_id, 0.0);
  Received<ScoringEvent> e{{}, 1, 0};
  e.sample.cab_id = "a";
  e.sample.penalty = std::numeric_limits<double>::infinity();
  roster.add(e, 0.0);
  EXPECT_EQ(roster.dropped(), 5u);
  EXPECT_TRUE(roster.to_json(0.0)["cabs"].empty()) << "nothing of them is listed";
  EXPECT_EQ(roster.to_json(0.0)["dropped"], 5);
}

TEST(Roster, TwoWritersClaimingOneIdTheFirstIsKept) {
  Roster roster;
  roster.add(record("a", 1), 0.0);
  auto other = record("a", 2);
  other.sample.trainee = "Impostor";
  roster.add(other, 0.1);
  EXPECT_FALSE(roster.last_drop().empty());
  roster.add(state("a", 10, 1.0, 1.0), 0.2);
  roster.add(state("a", 11, 1.0, 999.0), 0.3);  // another cab's state writer
  const json j = roster.to_json(0.3);
  ASSERT_EQ(j["cabs"].size(), 1u);
  EXPECT_EQ(j["cabs"][0]["trainee"], "Trainee a");
  EXPECT_EQ(j["cabs"][0]["x"], 1.0);
  EXPECT_EQ(roster.duplicates(), 2u);
  EXPECT_EQ(j["duplicates"], 2);
}

TEST(Roster, AFloodOfIdsIsCappedAndCounted) {
  Roster roster;
  for (std::size_t i = 0; i < kMaxRosterCabs + 10; ++i) roster.add(record("cab" + std::to_string(i), i), 0.0);
  EXPECT_EQ(roster.ids().size(), kMaxRosterCabs);
  EXPECT_EQ(roster.dropped(), 10u);
  roster.add(record("cab0", 0), 0.5);  // a cab on the roster is still heard
  EXPECT_EQ(roster.dropped(), 10u);
  roster.expire(5.2);
  roster.add(record("late", 999), 5.2);
  EXPECT_TRUE(roster.has("late")) << "room again once the silent ones left";
}

TEST(Roster, KeepsEachCabsLastFiftyScoringEvents) {
  Roster roster;
  roster.add(record("a", 1), 0.0);
  for (int i = 0; i < 60; ++i) {
    Received<ScoringEvent> e{{}, 5, 0};
    e.sample.cab_id = "a";
    e.sample.time_s = i;
    e.sample.criterion = "speeding";
    e.sample.what = "over 30 km/h";
    e.sample.penalty = 1.0;
    roster.add(e, 0.1);
  }
  const json events = roster.to_json(0.2)["cabs"][0]["events"];
  ASSERT_EQ(events.size(), kMaxEventsPerCab);
  EXPECT_EQ(events.front()["time_s"], 10.0);
  EXPECT_EQ(events.back()["time_s"], 59.0);
  EXPECT_EQ(events.back()["criterion"], "speeding");
}

// A Station and a "cab" (a bare link) in one classroom on loopback: the cab's record and states
// reach the roster, the station's command reaches the cab with increasing numbers.
TEST(Station, HearsACabAndCommandsIt) {
  setenv("CYCLONEDDS_URI",
         "<CycloneDDS><Domain><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces></General></Domain></CycloneDDS>",
         1);
  Station station(LinkOptions{"test-station", 43});
  ClassroomLink cab(LinkOptions{"test-station", 43});
  cab.publish(record("a", 0).sample);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (station.cab_ids().empty() && std::chrono::steady_clock::now() < until) {
    cab.publish(state("a", 0, 1.0, 2.0).sample);
    station.poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_EQ(station.cab_ids(), std::vector<std::string>{"a"});
  const json j = station.roster_json();
  EXPECT_EQ(j["classroom"], "test-station");
  EXPECT_EQ(j["cabs"][0]["trainee"], "Trainee a");

  std::vector<Received<Command>> got;
  std::uint64_t first = 0;
  while (got.size() < 2 && std::chrono::steady_clock::now() < until + std::chrono::seconds(5)) {
    if (first == 0) {
      first = station.command("pause", "a");
      station.command("estop", "*");
    }
    for (auto& c : cab.take_commands()) got.push_back(c);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].sample.action, "pause");
  EXPECT_EQ(got[0].sample.target, "a");
  EXPECT_EQ(got[1].sample.action, "estop");
  EXPECT_EQ(got[1].sample.target, "*");
  EXPECT_GT(got[1].sample.command_number, got[0].sample.command_number);
}
