#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <BulletDynamics/Dynamics/btRigidBody.h>

#include "sim/core/output_file.hpp"
#include "sim/session/recording.hpp"
#include "sim/session/session.hpp"
#include "tests/session/session_fixtures.hpp"

using namespace cabsim;
using namespace cabsim::session;
namespace fs = std::filesystem;

namespace {
fs::path temp(const std::string& name) { return fs::temp_directory_path() / ("cabsim_session_test_" + name); }

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

using cabsim::test::fast_options;

SessionOptions realtime_options(double duration) {
  SessionOptions o = fast_options(duration, {});
  o.fast = false;
  return o;
}

nlohmann::json run_default(double duration, const fs::path& log, const fs::path& record = {}) {
  Session s(fast_options(duration, log, record));
  return s.run();
}

// Replays `rec` as fast as it goes and returns the replay's log.
std::string replayed_log(const Recording& rec, const fs::path& log) {
  SessionOptions o;
  o.fast = true;
  o.quiet = true;
  o.log_csv = log;
  Session replay(rec, o);
  replay.run();
  return slurp(log);
}
}  // namespace

TEST(Session, DefaultScenarioDrivesTheCourse) {
  const nlohmann::json summary = run_default(20.0, temp("drive.csv"));
  EXPECT_TRUE(summary["physics_ok"].get<bool>());
  EXPECT_GT(summary["distance_m"].get<double>(), 150.0) << "the virtual driver should get going";
  EXPECT_GT(summary["max_speed_mps"].get<double>(), 10.0);
  EXPECT_LT(summary["max_speed_mps"].get<double>(), 20.0) << "and keep near the target speed (14 m/s)";
  // Still on the road loop's south straight or its east bend: |y + 80| small or on the bend.
  const double y = summary["final_pose"]["y"].get<double>();
  const double x = summary["final_pose"]["x"].get<double>();
  const double cx = std::clamp(x, -120.0, 120.0);
  EXPECT_NEAR(std::hypot(x - cx, y), 80.0, 4.0) << "the vehicle left the road at " << x << ", " << y;
  EXPECT_EQ(summary["steps"].get<int>(), 2000);
  EXPECT_DOUBLE_EQ(summary["sim_time_s"].get<double>(), 20.0);
}

TEST(Session, SameScenarioGivesBitIdenticalLogs) {
  run_default(8.0, temp("det_a.csv"));
  run_default(8.0, temp("det_b.csv"));
  const std::string a = slurp(temp("det_a.csv")), b = slurp(temp("det_b.csv"));
  ASSERT_GT(a.size(), 10000u);
  EXPECT_TRUE(a == b) << "two runs of the same scenario differ";
}

TEST(Session, ReplayLogIsByteIdentical) {
  run_default(8.0, temp("rec.csv"), temp("rec.cbrec"));
  const Recording rec = read_recording(temp("rec.cbrec"));
  EXPECT_TRUE(rec.complete) << rec.damage;
  EXPECT_EQ(rec.inputs.size(), 800u);
  EXPECT_TRUE(slurp(temp("rec.csv")) == replayed_log(rec, temp("replay.csv"))) << "replay log differs from the recorded session's";
}

TEST(Session, TruncatedRecordingReplaysUpToTheBreak) {
  run_default(6.0, temp("trunc_full.csv"), temp("trunc.cbrec"));
  std::string bytes = slurp(temp("trunc.cbrec"));
  // Cut in the middle of a chunk, as a killed process leaves it: seven tenths of the file is past
  // the header and the first input chunks (the inputs go in chunks of 50 steps), short of the end.
  bytes.resize(bytes.size() * 7 / 10);
  { std::ofstream(temp("trunc_cut.cbrec"), std::ios::binary) << bytes; }
  const Recording rec = read_recording(temp("trunc_cut.cbrec"));
  EXPECT_FALSE(rec.complete);
  EXPECT_NE(rec.damage.find("truncated"), std::string::npos) << rec.damage;
  ASSERT_GT(rec.inputs.size(), 200u);
  ASSERT_LT(rec.inputs.size(), 600u);
  SessionOptions o;
  o.fast = true;
  o.quiet = true;
  o.log_csv = temp("trunc_replay.csv");
  Session replay(rec, o);
  replay.run();
  const std::string full = slurp(temp("trunc_full.csv")), part = slurp(temp("trunc_replay.csv"));
  ASSERT_GT(part.size(), 1000u);
  EXPECT_EQ(full.compare(0, part.size(), part), 0) << "the replayed part must equal the recorded session's beginning";
}

TEST(Session, CorruptChunkStopsTheReplayThere) {
  run_default(3.0, temp("crc.csv"), temp("crc.cbrec"));
  std::string bytes = slurp(temp("crc.cbrec"));
  bytes[bytes.size() / 2] ^= 0x5A;  // a flipped byte inside an input chunk
  { std::ofstream(temp("crc_bad.cbrec"), std::ios::binary) << bytes; }
  const Recording rec = read_recording(temp("crc_bad.cbrec"));
  EXPECT_NE(rec.damage.find("CRC"), std::string::npos) << rec.damage;
  EXPECT_LT(rec.inputs.size(), 300u);
}

TEST(Session, RefusedReloadKeepsThePreviousVehicle) {
  // A reload of a vehicle file that is now broken must leave the running vehicle in force.
  const fs::path dir = temp("reload");
  fs::create_directories(dir);
  const fs::path src = fs::path(CABSIM_SOURCE_DIR) / "content";
  fs::copy_file(src / "vehicles/light_utility_4x4.toml", dir / "car.toml", fs::copy_options::overwrite_existing);
  std::string scenario = slurp(src / "scenarios/default.toml");
  const auto replace = [&](const std::string& from, const std::string& to) { scenario.replace(scenario.find(from), from.size(), to); };
  replace("\"../terrains/training_ground.toml\"", "\"" + (src / "terrains/training_ground.toml").string() + "\"");
  replace("\"../surfaces.toml\"", "\"" + (src / "surfaces.toml").string() + "\"");
  replace("\"../vehicles/light_utility_4x4.toml\"", "\"car.toml\"");
  { std::ofstream(dir / "scenario.toml") << scenario; }
  std::string car = slurp(dir / "car.toml");
  car.replace(car.find("tir_file = \"../tyres/"), 20, "tir_file = \"" + (src / "tyres").string() + "/");
  { std::ofstream(dir / "car.toml") << car; }

  SessionOptions o;
  o.scenario_file = dir / "scenario.toml";
  o.duration_s = 2.0;
  o.fast = true;
  o.quiet = true;
  Session s(o);
  const double mass = s.vehicle().def().chassis.mass_kg;
  { std::ofstream(dir / "car.toml") << car.substr(0, car.size() / 2) << "\nmass_kg = -1\n"; }
  s.request_reload();
  const nlohmann::json summary = s.run();
  EXPECT_EQ(s.vehicle().def().chassis.mass_kg, mass);
  EXPECT_TRUE(summary["physics_ok"].get<bool>());
}

TEST(Session, OutsideSetsAreAppliedValidatedAndReplayed) {
  Session s(fast_options(4.0, temp("set.csv"), temp("set.cbrec")));
  s.request_set("surface/asphalt_dry/mu_scale", 0.5);
  s.request_set("surface/asphalt_dry/mu_scale", 7.0);  // out of range: refused, not applied
  s.request_set("vehicle/speed", 3.0);                 // read-only: refused
  s.run();
  const SignalTable& t = s.signals();
  EXPECT_EQ(t.value(t.resolve("surface/asphalt_dry/mu_scale")), 0.5);
  const Recording rec = read_recording(temp("set.cbrec"));
  ASSERT_EQ(rec.events.size(), 1u) << "only the accepted write is recorded";
  EXPECT_TRUE(slurp(temp("set.csv")) == replayed_log(rec, temp("set_replay.csv")));
}

TEST(Session, RealTimePacingNeverRunsAheadOfTheClock) {
  Session s(realtime_options(1.0));
  const auto start = std::chrono::steady_clock::now();
  const nlohmann::json summary = s.run();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_GE(wall, 0.99) << "a real-time session must not finish before its simulated time";
  EXPECT_LT(wall, 2.5) << "and must keep up on this machine";
  EXPECT_NEAR(summary["realtime_factor"].get<double>(), 1.0, 0.05);
  EXPECT_EQ(summary["pacing"]["unit"], "step") << "the virtual driver is sampled once a step";
  EXPECT_EQ(summary["pacing"]["waits"].get<int>(), 100);
}

namespace {
// A live-like source: sampled before every tick, its steering steps at a tick inside a step
// (t = 0.503 s) and its throttle at another (t = 0.8 s), as a cab's line lands between steps.
class TickSampledSteps final : public InputSource {
public:
  DriverInput sample(double time_s) override {
    ++samples;
    DriverInput in;
    in.steer = time_s >= 0.5025 ? 0.2 : 0.0;
    in.throttle = time_s >= 0.7995 ? 0.3 : 0.0;
    return in;
  }
  bool sampled_every_tick() const override { return true; }
  int samples = 0;
};
}  // namespace

TEST(Session, LiveSourceIsAppliedAtTheTickAndReplaysExactly) {
  const SessionOptions o = fast_options(1.0, temp("tick_rec.csv"), temp("tick_rec.cbrec"));
  auto source = std::make_unique<TickSampledSteps>();
  const TickSampledSteps* seen = source.get();
  {
    Session s(o);
    s.set_input_source(std::move(source));
    s.run();
    EXPECT_EQ(seen->samples, 1000) << "sampled before every one of the 1000 ticks";
  }
  const Recording rec = read_recording(temp("tick_rec.cbrec"));
  ASSERT_TRUE(rec.complete) << rec.damage;
  EXPECT_EQ(rec.header["input_sampling"], "tick");
  ASSERT_EQ(rec.inputs.size(), 100u);
  ASSERT_EQ(rec.inputs[50].changes.size(), 1u) << "the steering step lands inside step 50";
  EXPECT_EQ(rec.inputs[50].changes[0].tick_in_step, 3);
  EXPECT_DOUBLE_EQ(rec.inputs[50].changes[0].input.steer, 0.2);
  EXPECT_DOUBLE_EQ(rec.inputs[50].input.steer, 0.0);
  EXPECT_DOUBLE_EQ(rec.inputs[51].input.steer, 0.2);
  EXPECT_TRUE(rec.inputs[80].changes.empty()) << "a change at a step's first tick is the step's input";
  EXPECT_DOUBLE_EQ(rec.inputs[80].input.throttle, 0.3);
  std::size_t steps_with_changes = 0;
  for (const InputRecord& r : rec.inputs) steps_with_changes += r.changes.empty() ? 0 : 1;
  EXPECT_EQ(steps_with_changes, 1u) << "only changes are stored, not every tick";

  EXPECT_TRUE(slurp(temp("tick_rec.csv")) == replayed_log(rec, temp("tick_replay.csv")))
      << "the replay must apply the change at the same tick";
}

TEST(Session, LiveSourcePacesTickByTick) {
  Session s(realtime_options(0.5));
  s.set_input_source(std::make_unique<TickSampledSteps>());
  const nlohmann::json summary = s.run();
  EXPECT_EQ(summary["pacing"]["unit"], "tick");
  EXPECT_EQ(summary["pacing"]["waits"].get<int>(), 500);
  // The figures are order statistics of the same 500 wake-ups.
  const nlohmann::json& p = summary["pacing"];
  EXPECT_LE(p["lateness_median_ms"].get<double>(), p["lateness_p99_ms"].get<double>());
  EXPECT_LE(p["lateness_p99_ms"].get<double>(), p["lateness_max_ms"].get<double>());
  EXPECT_LE(p["late_over_10ms"].get<int>(), p["late_over_1ms"].get<int>());
  // The worst wake-up was for one of the ticks: a multiple of the tick, from the first (t = 0,
  // often the latest, as the loop starts) to the last.
  const double worst_at_s = p["lateness_max_at_s"].get<double>();
  EXPECT_GE(worst_at_s, 0.0);
  EXPECT_LE(worst_at_s, summary["sim_time_s"].get<double>());
  EXPECT_NEAR(worst_at_s * 1000.0, std::round(worst_at_s * 1000.0), 1e-6) << worst_at_s << " s is not a tick's time";
}

// A log that cannot be written (/dev/full fails every write with ENOSPC) is named at once and,
// by default, ends the session cleanly; with OnWriteError::continue_ the session drives on. In
// both the summary says which output was lost.
TEST(Session, AnOutputThatCannotBeWrittenStopsTheSessionOrNotAsChosen) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this system";
  const std::string lost = "/dev/full: cannot write the log: No space left on device";
  {
    Session s(fast_options(5.0, "/dev/full"));
    const nlohmann::json summary = s.run();
    ASSERT_TRUE(summary.contains("output_lost")) << summary.dump();
    EXPECT_EQ(summary["output_lost"], nlohmann::json::array({lost}));
    EXPECT_EQ(summary["stopped"], "output lost");
    EXPECT_LT(summary["sim_time_s"].get<double>(), 1.0) << "stopped within the few steps a stdio buffer holds";
  }
  SessionOptions o = fast_options(5.0, "/dev/full");
  o.on_write_error = OnWriteError::continue_;
  Session s(o);
  const nlohmann::json summary = s.run();
  EXPECT_EQ(summary["output_lost"], nlohmann::json::array({lost}));
  EXPECT_FALSE(summary.contains("stopped"));
  EXPECT_DOUBLE_EQ(summary["sim_time_s"].get<double>(), 5.0);
  SessionOptions good = fast_options(0.5, temp("good.csv"), temp("good.cbrec"));
  EXPECT_FALSE(Session(good).run().contains("output_lost"));
}

// A summary that cannot be written is an OutputLost error naming the file (it was an unchecked
// stream: an empty summary and exit 0).
TEST(Session, ASummaryThatCannotBeWrittenIsAnError) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this system";
  SessionOptions o = fast_options(0.2, {});
  o.summary_json = "/dev/full";
  Session s(o);
  try {
    s.run();
    FAIL() << "no error";
  } catch (const OutputLost& e) {
    EXPECT_STREQ(e.what(), "/dev/full: cannot write: No space left on device");
  }
}

// The pacing figures cover the whole session, not only what came after the last pause (a 30 s
// session with pauses reported 56 waits).
TEST(Session, PacingCountsEveryStepAcrossAPause) {
  Session s(realtime_options(0.6));
  std::thread pauser([&s] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    s.request_set("session/paused", 1.0);
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    s.request_set("session/paused", 0.0);
  });
  const nlohmann::json summary = s.run();
  pauser.join();
  EXPECT_GE(summary["wall_time_s"].get<double>(), 0.95) << "the pause took place";
  EXPECT_EQ(summary["pacing"]["waits"].get<int>(), 60) << summary.dump();
  // Counted as lateness the pause would be 400 ms or more (a loaded machine wakes late by tens).
  EXPECT_LT(summary["pacing"]["lateness_max_ms"].get<double>(), 300.0) << "the pause itself is not lateness";
}

// The summary says who stopped the session.
TEST(Session, StopSaysWhoStoppedIt) {
  for (const std::string why : {"stopped by signal", "stopped from the console"}) {
    Session s(realtime_options(5.0));
    std::thread stopper([&s, why] {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      if (why == "stopped by signal") s.request_stop();
      else s.request_stop(why);
      s.request_stop("a later request does not overwrite the first");
    });
    const nlohmann::json summary = s.run();
    stopper.join();
    EXPECT_EQ(summary["stopped"], why);
    EXPECT_LT(summary["sim_time_s"].get<double>(), 4.0);
  }
}

// A diverging vehicle ends the session (issue 22): NaN forced into the chassis through Bullet,
// as a blown-up solver leaves it. The session stops at the step it happens in, says why in the
// summary, keeps every step's log row (none of them NaN) and a complete recording, and gives
// the components their steps to come to rest before it finishes; a healthy one never does.
namespace {
std::vector<std::vector<std::string>> csv_rows(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream cells_in(line);
    for (std::string cell; std::getline(cells_in, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

// After step `at_step`, puts NaN into the chassis' velocity (the next tick's Bullet step carries
// it into the pose); afterwards takes `rest_steps` safe-stop steps to come to rest, noting each.
class NanAndRest final : public Component {
public:
  NanAndRest(vehicle::Vehicle& v, std::int64_t at_step, int rest_steps) : vehicle_(v), at_(at_step), rest_steps_(rest_steps) {}
  void on_external_step(const StepContext& ctx) override {
    if (ctx.step == at_) vehicle_.chassis().setLinearVelocity(btVector3(std::numeric_limits<btScalar>::quiet_NaN(), 0, 0));
  }
  bool on_safe_stop(const StepContext& ctx) override {
    rest_times.push_back(ctx.time_s);
    return static_cast<int>(rest_times.size()) >= rest_steps_;
  }
  std::vector<double> rest_times;

private:
  vehicle::Vehicle& vehicle_;
  std::int64_t at_;
  int rest_steps_;
};
}  // namespace

TEST(Divergence, ForcedNanStopsTheSessionAtThatStep) {
  const fs::path log = temp("nan.csv"), record = temp("nan.cbrec");
  Session s(fast_options(10.0, log, record));
  auto& nan = s.manager().add_component<NanAndRest>(s.vehicle(), 150, 3);
  const auto start = std::chrono::steady_clock::now();
  const nlohmann::json summary = s.run();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  EXPECT_FALSE(summary["physics_ok"].get<bool>());
  const std::string stopped = summary.value("stopped", "");
  EXPECT_NE(stopped.find("vehicle physics diverged at t = 1.51"), std::string::npos) << summary.dump();
  EXPECT_EQ(summary["failure"], stopped);
  EXPECT_EQ(summary["steps"].get<int>(), 152) << "the step the NaN reached the physics in is the last";
  EXPECT_DOUBLE_EQ(summary["sim_time_s"].get<double>(), 1.52);
  for (const char* k : {"x", "y", "z", "roll", "pitch", "yaw"})
    EXPECT_TRUE(std::isfinite(summary["final_pose"][k].get<double>())) << "final_pose." << k << " is the last finite pose";

  const auto rows = csv_rows(log);
  ASSERT_EQ(rows.size(), 153u) << "header and one row per step, up to the stop";
  EXPECT_EQ(std::stod(rows.back()[0]), 1.52);
  for (std::size_t r = 1; r < rows.size(); ++r)
    for (std::size_t c = 0; c < rows[r].size(); ++c)
      ASSERT_TRUE(std::isfinite(std::stod(rows[r][c]))) << rows[0][c] << " at row " << r << ": " << rows[r][c];

  const Recording rec = read_recording(record);
  EXPECT_TRUE(rec.complete) << rec.damage;
  EXPECT_EQ(rec.inputs.size(), 152u);
  EXPECT_EQ(rec.end.value("steps", 0), 152);

  // Brought to rest after the stop, one external step each, time going on, paced in real time
  // (a live link sees each frame), however fast the session itself ran.
  ASSERT_EQ(nan.rest_times.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(nan.rest_times[i], 1.52 + 0.01 * static_cast<double>(i + 1), 1e-9);
  EXPECT_GE(wall_s, 0.03) << "three paced safe-stop steps take at least three steps of wall time";
  EXPECT_DOUBLE_EQ(s.signals().value(s.signals().resolve("session/safe_state")), 1.0);
  EXPECT_DOUBLE_EQ(s.signals().value(s.signals().resolve("vehicle/physics_ok")), 0.0);
}

TEST(Divergence, AHealthySessionIsNeverBroughtToRest) {
  Session s(fast_options(2.0, {}));
  auto& never = s.manager().add_component<NanAndRest>(s.vehicle(), -1, 1);
  const nlohmann::json summary = s.run();
  EXPECT_TRUE(summary["physics_ok"].get<bool>());
  EXPECT_FALSE(summary.contains("stopped"));
  EXPECT_EQ(summary["steps"].get<int>(), 200);
  EXPECT_TRUE(never.rest_times.empty());
}

// Two sessions started in the same second on one machine (a classroom's cabs) each get a default
// output folder of their own, made when it is chosen: they wrote into one and overwrote each other.
TEST(Session, DefaultOutputFoldersAreNeverShared) {
  const fs::path a = default_output_dir("content/scenarios/twins_test.toml");
  const fs::path b = default_output_dir("content/scenarios/twins_test.toml");
  EXPECT_NE(a, b);
  EXPECT_TRUE(fs::is_directory(a)) << a;
  EXPECT_TRUE(fs::is_directory(b)) << b;
  EXPECT_NE(a.filename().string().find("twins_test-"), std::string::npos) << a;
  fs::remove(a);
  fs::remove(b);
}
