// The console's review of recordings (a real recorded session of the default scenario,
// re-simulated), scenario choice, the configuration forms, and the thumbnails, over the real
// server: auth, traversal, validation, and what each answer holds.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "sim/console/console_component.hpp"
#include "sim/console/console_files.hpp"
#include "sim/console/console_map.hpp"
#include "sim/console/console_review.hpp"
#include "sim/console/console_server.hpp"
#include "sim/core/config.hpp"
#include "sim/session/exercise_def.hpp"
#include "sim/session/recording.hpp"
#include "sim/session/session.hpp"

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using nlohmann::json;
using namespace std::chrono_literals;
using namespace cabsim;
using namespace cabsim::console;
namespace fs = std::filesystem;

namespace {

const fs::path kSource = CABSIM_SOURCE_TREE;
constexpr double kRecordedS = 8.0;
constexpr double kEstopOnS = 3.0, kEstopOffS = 5.0;

std::string slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("cabsim_console_review_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Presses the e-stop from outside, as the console does, at kEstopOnS and releases it at
// kEstopOffS (requests are applied, and recorded, at the next step).
class EstopPresser final : public Component {
public:
  explicit EstopPresser(session::Session& s) : s_(s) {}
  void on_external_step(const StepContext& ctx) override {
    if (!on_ && ctx.time_s >= kEstopOnS - 0.011) on_ = true, s_.request_set("session/estop", 1.0);
    if (!off_ && ctx.time_s >= kEstopOffS - 0.011) off_ = true, s_.request_set("session/estop", 0.0);
  }

private:
  session::Session& s_;
  bool on_ = false, off_ = false;
};

// One recorded session of the default scenario, made once for the whole file.
struct Recorded {
  fs::path dir, file;
  json summary;
};
const Recorded& recorded() {
  static const Recorded r = [] {
    Recorded out;
    out.dir = temp_dir("recordings");
    out.file = out.dir / "session.cbrec";
    session::SessionOptions o;
    o.scenario_file = kSource / "content/scenarios/default.toml";
    o.duration_s = kRecordedS;
    o.fast = true;
    o.quiet = true;
    o.record_file = out.file;
    session::Session s(o);
    s.manager().add_component<EstopPresser>(s);
    out.summary = s.run();
    return out;
  }();
  return r;
}

const json& review() {
  static const json r = review_recording(recorded().file, ReviewOptions{});
  return r;
}

}  // namespace

TEST(ConsoleReview, RecordingNamesArePlainNamesOnly) {
  const fs::path dir = "/srv/recordings";
  for (const char* bad : {"", "../session.cbrec", "a/b.cbrec", "a\\b.cbrec", ".hidden.cbrec", "session.toml", ".cbrec",
                          "/etc/passwd.cbrec", "..", "x.cbrec/"})
    EXPECT_FALSE(recording_path(dir, bad)) << bad;
  EXPECT_FALSE(recording_path(dir, std::string("a\0b.cbrec", 9)));
  EXPECT_EQ(*recording_path(dir, "session-reset1.cbrec"), dir / "session-reset1.cbrec");
}

TEST(ConsoleReview, RoadSurfacesAreThePavedOnes) {
  // The review's off-road is the surface table's `paved`, not a guess from the names.
  const auto table = terrain::SurfaceTable::load_file(std::string(CABSIM_SOURCE_TREE) + "/content/surfaces.toml");
  std::vector<std::string> paved;
  for (const auto& s : table.all())
    if (s.paved) paved.push_back(s.name);
  EXPECT_EQ(paved, (std::vector<std::string>{"asphalt_dry", "asphalt_wet"}));
}

TEST(ConsoleReview, ReplayGivesTheSessionsPathAndSignalsAtTenHertz) {
  const json& r = review();
  EXPECT_TRUE(r["complete"].get<bool>());
  EXPECT_NEAR(r["duration_s"].get<double>(), kRecordedS, 1e-6);
  EXPECT_EQ(r["columns"][0], "t");
  EXPECT_EQ(r["columns"][1], "x");
  EXPECT_EQ(r["columns"][4], "speed");
  const auto& samples = r["samples"];
  ASSERT_NEAR(static_cast<double>(samples.size()), kRecordedS / 0.1, 1.5);
  // Times step by 0.1 s; the last sample is within 0.1 s of the end, where the replay ends on
  // the recorded session's final pose (the replay is exact).
  for (std::size_t i = 1; i < samples.size(); ++i)
    EXPECT_NEAR(samples[i][0].get<double>() - samples[i - 1][0].get<double>(), 0.1, 0.011);
  const auto& last = samples.back();
  const double speed = recorded().summary["max_speed_mps"].get<double>();
  EXPECT_NEAR(last[1].get<double>(), recorded().summary["final_pose"]["x"].get<double>(), speed * 0.1 + 1e-6);
  EXPECT_NEAR(last[2].get<double>(), recorded().summary["final_pose"]["y"].get<double>(), speed * 0.1 + 1e-6);
  double max_speed = 0.0;
  for (const auto& s : samples) max_speed = std::max(max_speed, s[4].get<double>());
  EXPECT_GT(max_speed, 2.0);  // the virtual driver drove off
  EXPECT_LE(max_speed, speed + 1e-9);
}

TEST(ConsoleReview, TheMapIsTheRecordingsOwnTerrain) {
  // A session on another ground (the training ground's maps at half the cell size) reviewed
  // here: the review's map is that ground's, not the default terrain's.
  const fs::path dir = temp_dir("other_ground");
  const std::string terrains = (kSource / "content/terrains").string();
  std::ofstream(dir / "ground.toml") << "heightmap = \"" << terrains << "/training_ground_height.png\"\n"
                                     << "mask = \"" << terrains << "/training_ground_mask.png\"\n"
                                     << "cell_m = 0.5\nheight_scale_m = 20.0\norigin_m = [-128.0, -128.0]\n"
                                     << "default_surface = \"grass\"\n";
  std::string scenario = slurp(kSource / "content/scenarios/default.toml");
  auto replace = [&](const std::string& from, const std::string& to) { scenario.replace(scenario.find(from), from.size(), to); };
  replace("\"../terrains/training_ground.toml\"", "\"" + (dir / "ground.toml").string() + "\"");
  replace("\"../surfaces.toml\"", "\"" + (kSource / "content/surfaces.toml").string() + "\"");
  replace("\"../vehicles/light_utility_4x4.toml\"", "\"" + (kSource / "content/vehicles/light_utility_4x4.toml").string() + "\"");
  replace("x_m = -100.0\ny_m = -80.0", "x_m = -50.0\ny_m = -40.0");
  std::ofstream(dir / "other.toml") << scenario;
  session::SessionOptions o;
  o.scenario_file = dir / "other.toml";
  o.duration_s = 1.0;
  o.fast = true;
  o.quiet = true;
  o.record_file = dir / "other.cbrec";
  session::Session(o).run();

  const json r = review_recording(o.record_file, ReviewOptions{});
  ASSERT_TRUE(r.contains("map"));
  EXPECT_NEAR(r["map"]["origin_x"].get<double>(), -128.0, 1.0) << "the other ground's south-west corner";
  EXPECT_NEAR(review()["map"]["origin_x"].get<double>(), -256.0, 2.0) << "the default ground's";
  EXPECT_NE(r["map"]["cell_m"], review()["map"]["cell_m"]);
  session::Session replayed(session::read_recording(o.record_file), session::SessionOptions{});
  EXPECT_TRUE(r["map"] == terrain_map_json(replayed.terrain()));
}

TEST(ConsoleReview, EstopIsMarkedWhereItWasPressedAndNothingElseOnTheRoadLoop) {
  const json& events = review()["events"];
  int estops = 0;
  for (const auto& e : events) {
    const std::string kind = e["kind"];
    if (kind == "estop") {
      ++estops;
      EXPECT_NEAR(e["t_start"].get<double>(), kEstopOnS, 0.021);
      EXPECT_NEAR(e["t_end"].get<double>(), kEstopOffS, 0.021);
    } else {
      ADD_FAILURE() << "unexpected event on the road loop: " << e.dump();
    }
  }
  EXPECT_EQ(estops, 1);
}

// What the instructor does from outside during a scored run: the weather at kWeatherS, the
// engine failed at kFailS (both as the console does it: requests, recorded at the next step).
constexpr double kWeatherS = 1.0, kFailS = 6.0;
class Instructor final : public Component {
public:
  explicit Instructor(session::Session& s) : s_(s) {}
  void on_external_step(const StepContext& ctx) override {
    if (!weather_ && ctx.time_s >= kWeatherS - 0.011) weather_ = true, s_.request_set("weather/visibility_m", 200.0);
    if (!fail_ && ctx.time_s >= kFailS - 0.011) fail_ = true, s_.request_set("fault/engine_failure", 1.0);
  }

private:
  session::Session& s_;
  bool weather_ = false, fail_ = false;
};

// The obstacle exercise (the virtual driver hits the barrier: a penalty), with the instructor's
// weather and an engine failure: the review gives the score of a run with penalties, the failure
// as the fault it is (no "stall"), and the weather on the timeline.
TEST(ConsoleReview, AScoredRunWithPenaltiesHasItsScoreFaultsAndTheInstructorsActions) {
  const fs::path dir = temp_dir("scored");
  const TomlDocument doc = read_toml_file(kSource / "content/exercises/obstacle.toml");
  session::SessionOptions o;
  o.scenario_file = session::load_exercise_def(doc).scenario_file;
  o.duration_s = 12.0;
  o.fast = true;
  o.quiet = true;
  o.record_file = dir / "scored.cbrec";
  json run_exercise;
  {
    session::Session s(o);
    s.add_exercise(session::document_json(doc));
    s.manager().add_component<Instructor>(s);
    run_exercise = s.run().at("exercise");
  }
  const json r = review_recording(o.record_file, ReviewOptions{});
  ASSERT_TRUE(r.contains("exercise")) << "the score of a run with penalties is shown";
  const json& ex = r["exercise"];
  EXPECT_GT(ex["penalties"].get<int>(), 0) << r["events"].dump();
  EXPECT_EQ(ex["score"], run_exercise["score"]);
  EXPECT_LT(ex["score"].get<double>(), 100.0);
  EXPECT_EQ(ex["passed"], run_exercise["passed"]);
  EXPECT_EQ(ex["pass_mark"], 70.0);
  EXPECT_EQ(ex["title"], "Obstacle on the road");
  int faults = 0, weather = 0, scoring = 0;
  for (const auto& e : r["events"]) {
    const std::string kind = e["kind"], what = e["what"];
    EXPECT_NE(kind, "stall") << "an injected engine failure is no stall: " << e.dump();
    if (kind == "fault") {
      ++faults;
      EXPECT_NE(what.find("engine failure"), std::string::npos) << what;
      EXPECT_NEAR(e["t_start"].get<double>(), kFailS, 0.021);
    }
    if (kind == "action" && what == "weather: visibility 200 m") {
      ++weather;
      EXPECT_NEAR(e["t_start"].get<double>(), kWeatherS, 0.021);
      EXPECT_NE(e["x"].get<double>(), 0.0) << "marked where the vehicle was";
    }
    if (kind == "scoring") ++scoring;
  }
  EXPECT_EQ(faults, 1) << r["events"].dump();
  EXPECT_EQ(weather, 1) << r["events"].dump();
  EXPECT_EQ(scoring, ex["penalties"].get<int>());
  fs::remove_all(dir);
}

TEST(ConsoleReview, SpeedingFollowsTheLimit) {
  const json low = speeding_events(review(), 1.0, 0.3);
  ASSERT_GE(low.size(), 1u);
  EXPECT_EQ(low[0]["kind"], "speeding");
  EXPECT_LT(low[0]["t_start"].get<double>(), kEstopOnS);
  EXPECT_NE(low[0]["what"].get<std::string>().find("over 4 km/h"), std::string::npos);
  EXPECT_TRUE(speeding_events(review(), 100.0, 0.3).empty());
}

TEST(ConsoleReview, ANonRecordingIsAnInputError) {
  const fs::path dir = temp_dir("bad");
  std::ofstream(dir / "junk.cbrec") << "not a recording at all";
  EXPECT_THROW(review_recording(dir / "junk.cbrec", ReviewOptions{}), InputError);
  ReviewOptions tiny;
  tiny.max_file_bytes = 100;
  EXPECT_THROW(review_recording(recorded().file, tiny), InputError);
}

namespace {
ReviewService::Answer finished_review(ReviewService& service, const std::string& name, double limit_mps = -1.0) {
  ReviewService::Answer a = service.request(name, limit_mps);
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (a.status == 202 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
    a = service.request(name, limit_mps);
  }
  return a;
}
}  // namespace

// A finished review is kept: asking for it again, as often as a client likes, runs no replay
// and serializes nothing (the very same text); another speed limit is a new text, no replay.
TEST(ConsoleReviewService, ASecondReviewOfTheSameRecordingIsNotRecomputed) {
  ReviewService service(recorded().dir);
  EXPECT_EQ(service.request("session.cbrec").status, 202);
  const ReviewService::Answer first = finished_review(service, "session.cbrec");
  ASSERT_EQ(first.status, 200);
  ASSERT_TRUE(first.text);
  EXPECT_EQ(json::parse(*first.text)["status"], "done");
  EXPECT_EQ(service.replays(), 1u);
  for (int i = 0; i < 200; ++i) ASSERT_EQ(service.request("session.cbrec").text.get(), first.text.get()) << i;
  const ReviewService::Answer slow = service.request("session.cbrec", 1.0);
  ASSERT_EQ(slow.status, 200);
  EXPECT_NE(slow.text.get(), first.text.get());
  EXPECT_NEAR(json::parse(*slow.text)["speed_limit_used_mps"].get<double>(), 1.0, 1e-12);
  EXPECT_EQ(service.request("session.cbrec", 1.0).text.get(), slow.text.get());
  EXPECT_EQ(service.replays(), 1u) << "no recording was replayed twice";
}

// Review work is bounded: at most kMaxPendingPerClient recordings waiting for one client and
// kMaxPending for all; asking for more is answered 503 and queues nothing, while asking again
// for one that waits adds nothing.
TEST(ConsoleReviewService, TheQueueOfReviewsIsBoundedPerClientAndInAll) {
  static_assert(ReviewService::kMaxPendingPerClient == 2 && ReviewService::kMaxPending == 4);
  const fs::path dir = temp_dir("queue");
  for (int i = 0; i < 6; ++i) fs::copy_file(recorded().file, dir / ("r" + std::to_string(i) + ".cbrec"));
  ReviewService service(dir);
  const auto ask = [&](int i, const std::string& client) { return service.request("r" + std::to_string(i) + ".cbrec", -1.0, client); };
  EXPECT_EQ(ask(0, "10.0.0.1").status, 202);
  EXPECT_EQ(ask(1, "10.0.0.1").status, 202);
  const ReviewService::Answer third = ask(2, "10.0.0.1");
  EXPECT_EQ(third.status, 503);
  EXPECT_EQ(third.body["error"], "you have 2 reviews waiting (at most 2 a client); ask again when one is done");
  EXPECT_EQ(ask(2, "10.0.0.2").status, 202) << "another client is not held up by the first";
  EXPECT_EQ(ask(3, "10.0.0.2").status, 202);
  const ReviewService::Answer full = ask(4, "10.0.0.3");
  EXPECT_EQ(full.status, 503);
  EXPECT_EQ(full.body["error"], "the review queue is full (4 recordings waiting); ask again later");
  EXPECT_EQ(ask(0, "10.0.0.3").status, 202) << "one that waits is asked for again";
  EXPECT_EQ(finished_review(service, "r3.cbrec").status, 200);
  EXPECT_EQ(service.replays(), 4u) << "the refused ones were never replayed";
  EXPECT_EQ(finished_review(service, "r5.cbrec").status, 200) << "once there is room";
  fs::remove_all(dir);
}

// ---- commands ------------------------------------------------------------------------------

TEST(ConsoleCommands, UnknownScenarioIsRefusedAndNothingApplied) {
  int chosen = 0;
  fs::path file;
  CommandSink sink;
  sink.scenario = [&](const fs::path& f) { ++chosen, file = f; };
  sink.scenarios_dir = kSource / "content/scenarios";
  for (const char* bad : {R"({"cmd": "scenario", "name": "nope"})", R"({"cmd": "scenario", "name": "../scenarios/default"})",
                          R"({"cmd": "scenario", "name": "/etc/passwd"})", R"({"cmd": "scenario"})",
                          R"({"cmd": "scenario", "name": 3})", R"({"cmd": "scenario", "name": "default", "x": 1})"}) {
    const json r = handle_command(bad, nullptr, sink);
    EXPECT_EQ(r["type"], "error") << bad;
  }
  const json unknown = handle_command(R"({"cmd": "scenario", "name": "nope"})", nullptr, sink);
  EXPECT_NE(unknown["error"].get<std::string>().find("unknown scenario"), std::string::npos);
  EXPECT_NE(unknown["error"].get<std::string>().find("slalom"), std::string::npos);  // the known ones listed
  EXPECT_EQ(chosen, 0);
  const json ok = handle_command(R"({"cmd": "scenario", "name": "slalom", "id": 7})", nullptr, sink);
  EXPECT_EQ(ok["type"], "ack");
  EXPECT_EQ(ok["id"], 7);
  EXPECT_EQ(chosen, 1);
  EXPECT_EQ(file.filename(), "slalom.toml");
  CommandSink none;
  EXPECT_NE(handle_command(R"({"cmd": "scenario", "name": "slalom"})", nullptr, none)["error"].get<std::string>().find(
                "not available"),
            std::string::npos);
}

// The exercises are chosen like the scenarios: by a plain name, validated with the scenario they
// name; the sink gets both files.
TEST(ConsoleCommands, AnExerciseIsChosenWithItsScenarioAndBadNamesAreRefused) {
  int chosen = 0;
  fs::path exercise, scenario;
  CommandSink sink;
  sink.exercise = [&](const fs::path& e, const fs::path& s) { ++chosen, exercise = e, scenario = s; };
  sink.exercises_dir = kSource / "content/exercises";
  for (const char* bad : {R"({"cmd": "exercise", "name": "nope"})", R"({"cmd": "exercise", "name": "../exercises/slalom"})",
                          R"({"cmd": "exercise"})", R"({"cmd": "exercise", "name": "slalom", "x": 1})"})
    EXPECT_EQ(handle_command(bad, nullptr, sink)["type"], "error") << bad;
  const json unknown = handle_command(R"({"cmd": "exercise", "name": "nope"})", nullptr, sink);
  EXPECT_NE(unknown["error"].get<std::string>().find("unknown exercise (known: brake_to_line"), std::string::npos) << unknown.dump();
  EXPECT_EQ(chosen, 0);
  const json ok = handle_command(R"({"cmd": "exercise", "name": "slalom", "id": 3})", nullptr, sink);
  EXPECT_EQ(ok["type"], "ack") << ok.dump();
  EXPECT_EQ(ok["cmd"], "exercise");
  EXPECT_EQ(chosen, 1);
  EXPECT_EQ(exercise.filename(), "slalom.toml");
  EXPECT_EQ(exercise.parent_path().filename(), "exercises");
  EXPECT_EQ(scenario.filename(), "slalom.toml");
  EXPECT_EQ(scenario.parent_path().filename(), "scenarios");
  CommandSink none;
  EXPECT_NE(handle_command(R"({"cmd": "exercise", "name": "slalom"})", nullptr, none)["error"].get<std::string>().find("not available"),
            std::string::npos);
}

TEST(ConsoleCommands, ExerciseListHasTheShippedExercisesWithTitlesAndScenarios) {
  const json list = exercises_json(kSource / "content/exercises");
  std::vector<std::string> names;
  for (const auto& e : list) {
    names.push_back(e["name"]);
    EXPECT_FALSE(e.contains("error")) << e.dump();
  }
  for (const char* n : {"slalom", "obstacle", "failure", "night_fog_road"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  for (const auto& e : list)
    if (e["name"] == "slalom") {
      EXPECT_EQ(e["title"], "Slalom between cones");
      EXPECT_EQ(e["scenario"], "slalom");
    }
}

TEST(ConsoleCommands, ScenarioListHasTheShippedScenariosWithTitles) {
  const json list = scenarios_json(kSource / "content/scenarios");
  std::vector<std::string> names;
  for (const auto& s : list) {
    names.push_back(s["name"]);
    EXPECT_FALSE(s.contains("error")) << s.dump();
  }
  for (const char* n : {"default", "slalom", "mud_crossing", "brake_to_line", "slope_start"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  for (const auto& s : list)
    if (s["name"] == "default") {
      EXPECT_EQ(s["title"], "Road loop of the training ground");
    }
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
}

class ConsoleConfigTest : public ::testing::Test {
protected:
  void SetUp() override {
    dir_ = temp_dir("config");
    file_ = dir_ / "vehicle.toml";
    fs::copy_file(kSource / "content/vehicles/light_utility_4x4.toml", file_);
    original_ = slurp(file_);
    sink_.configs.push_back(vehicle_config([this] { return file_; }, [this] { ++applied_; }));
  }
  json apply(const std::string& text) {
    return handle_command(json{{"cmd", "config"}, {"name", "vehicle"}, {"text", text}}.dump(), nullptr, sink_);
  }
  // The original text with one line replaced (1-based).
  std::string with_line(int line, const std::string& replacement) const {
    std::string out;
    std::size_t start = 0;
    for (int n = 1; start <= original_.size(); ++n) {
      const std::size_t end = original_.find('\n', start);
      const std::string l = original_.substr(start, end == std::string::npos ? std::string::npos : end - start);
      out += (n == line ? replacement : l) + (end == std::string::npos ? "" : "\n");
      if (end == std::string::npos) break;
      start = end + 1;
    }
    return out;
  }
  int line_of(const std::string& needle) const {
    const std::size_t at = original_.find(needle);
    return static_cast<int>(std::count(original_.begin(), original_.begin() + static_cast<long>(at), '\n')) + 1;
  }
  fs::path dir_, file_;
  std::string original_;
  CommandSink sink_;
  int applied_ = 0;
};

TEST_F(ConsoleConfigTest, BadTomlIsRefusedWithItsLineAndNothingApplied) {
  const int mass_line = line_of("mass_kg = 2449.0");
  const json syntax = apply(with_line(mass_line, "mass_kg = = 2449.0"));
  EXPECT_EQ(syntax["type"], "error");
  EXPECT_EQ(syntax["line"], mass_line);
  EXPECT_EQ(syntax["file"], file_.string());

  const json unknown_key = apply(with_line(mass_line, "mass_kg = 2449.0\nmass_kgg = 2449.0"));
  EXPECT_EQ(unknown_key["type"], "error");
  EXPECT_EQ(unknown_key["line"], mass_line + 1);
  EXPECT_NE(unknown_key["error"].get<std::string>().find("mass_kgg"), std::string::npos) << unknown_key.dump();
  const json missing = apply(with_line(mass_line, "mass_kgg = 2449.0"));
  EXPECT_NE(missing["error"].get<std::string>().find("missing key 'chassis.mass_kg'"), std::string::npos) << missing.dump();

  const json range = apply(with_line(mass_line, "mass_kg = -5.0"));
  EXPECT_EQ(range["type"], "error");
  EXPECT_EQ(range["line"], mass_line);

  const json wheels = apply(slurp(kSource / "content/vehicles/carrier_8x8.toml"));
  EXPECT_EQ(wheels["type"], "error");
  EXPECT_NE(wheels["error"].get<std::string>().find("wheels"), std::string::npos);

  EXPECT_EQ(apply(std::string(kMaxConfigBytes + 1, '#'))["type"], "error");
  EXPECT_EQ(handle_command(R"({"cmd": "config", "name": "gearbox", "text": ""})", nullptr, sink_)["type"], "error");
  EXPECT_EQ(handle_command(R"({"cmd": "config", "name": "vehicle"})", nullptr, sink_)["type"], "error");

  EXPECT_EQ(slurp(file_), original_);
  EXPECT_EQ(applied_, 0);
}

TEST_F(ConsoleConfigTest, AGoodEditReplacesTheFileAndIsApplied) {
  const std::string edited = with_line(line_of("mass_kg = 2449.0"), "mass_kg = 2600.0");
  const json r = apply(edited);
  EXPECT_EQ(r["type"], "ack") << r.dump();
  EXPECT_EQ(r["file"], file_.string());
  EXPECT_EQ(slurp(file_), edited);
  EXPECT_EQ(applied_, 1);
  // No temporary left; the shipped text kept once beside the file, and not replaced by later edits.
  const fs::path before = file_.string() + ".before-console";
  for (const auto& e : fs::directory_iterator(dir_)) EXPECT_TRUE(e.path() == file_ || e.path() == before) << e.path();
  EXPECT_EQ(slurp(before), original_);
  EXPECT_EQ(apply(with_line(line_of("mass_kg = 2449.0"), "mass_kg = 2700.0"))["type"], "ack");
  EXPECT_EQ(slurp(before), original_);
}

// ---- the server --------------------------------------------------------------------------

class ConsoleReviewServerTest : public ::testing::Test {
protected:
  void SetUp() override {
    (void)recorded();
    frames_ = temp_dir("frames");
    // Frame 1 (the second) is complete once step 3 is published with frame_every 2.
    std::ofstream(frames_ / "frame_000001_front.png", std::ios::binary) << "\x89PNG front";
    std::ofstream(frames_ / "frame_000001_left.png", std::ios::binary) << "\x89PNG left";
    config_dir_ = temp_dir("server_config");
    vehicle_file_ = config_dir_ / "vehicle.toml";
    fs::copy_file(kSource / "content/vehicles/light_utility_4x4.toml", vehicle_file_);

    table_.add("session/time", {.unit = "s"});
    ConsoleOptions o;
    o.content_dir = CABSIM_CONSOLE_CONTENT;
    o.token = "review-token";
    o.recordings_dir = recorded().dir;
    o.thumbnails = frame_folder_thumbnails(frames_, {"front", "left"}, 2);
    CommandSink sink;
    sink.scenario = [this](const fs::path& f) { chosen_ = f.filename().string(); };
    sink.scenarios_dir = kSource / "content/scenarios";
    sink.configs.push_back(vehicle_config([this] { return vehicle_file_; }, [this] { ++applied_; }));
    server_ = std::make_unique<ConsoleServer>(o, sink);
    server_->start();
  }
  void TearDown() override { server_->stop(); }

  struct Reply {
    unsigned status = 0;
    std::string body;
    std::string content_type;
    json j() const { return json::parse(body); }
  };
  Reply get(const std::string& target, bool with_token = true) {
    net::io_context ioc;
    tcp::socket socket(ioc);
    socket.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), server_->port()));
    http::request<http::empty_body> req{http::verb::get, target, 11};
    req.set(http::field::host, "127.0.0.1");
    if (with_token) req.set(http::field::authorization, "Bearer review-token");
    http::write(socket, req);
    beast::flat_buffer buffer;
    http::response<http::string_body> res;
    http::read(socket, buffer, res);
    return {res.result_int(), res.body(), std::string(res[http::field::content_type])};
  }
  void publish_step(std::int64_t step) {
    Snapshot s;
    s.step = step;
    s.catalog = SignalCatalog::of(table_, 1);
    s.values = {0.0};
    server_->publish(s);
  }

  SignalTable table_;
  fs::path frames_, config_dir_, vehicle_file_;
  std::string chosen_;
  int applied_ = 0;
  std::unique_ptr<ConsoleServer> server_;
};

TEST_F(ConsoleReviewServerTest, NewEndpointsNeedTheToken) {
  for (const char* t : {"/api/recordings", "/api/recordings/session.cbrec/review", "/api/scenarios", "/api/configs",
                        "/api/configs/vehicle", "/api/thumbnails", "/api/thumbnail/0.png"})
    EXPECT_EQ(get(t, false).status, 401u) << t;
}

TEST_F(ConsoleReviewServerTest, RecordingsAreListedAndReviewedByNameOnly) {
  const json list = get("/api/recordings").j();
  EXPECT_EQ(list["dir"], recorded().dir.string());
  ASSERT_EQ(list["recordings"].size(), 1u);
  EXPECT_EQ(list["recordings"][0]["name"], "session.cbrec");
  EXPECT_EQ(list["recordings"][0]["bytes"], fs::file_size(recorded().file));

  EXPECT_EQ(get("/api/recordings/..%2F..%2Fetc%2Fpasswd.cbrec/review").status, 403u);
  EXPECT_EQ(get("/api/recordings/%2Fetc%2Fx.cbrec/review").status, 403u);
  EXPECT_EQ(get("/api/recordings/summary.json/review").status, 403u);
  EXPECT_EQ(get("/api/recordings/.session.cbrec/review").status, 403u);
  EXPECT_EQ(get("/api/recordings/missing.cbrec/review").status, 404u);
  EXPECT_EQ(get("/api/recordings/session.cbrec").status, 404u);
  EXPECT_EQ(get("/api/recordings/session.cbrec/review?speed_limit_kmh=fast").status, 400u);
  EXPECT_EQ(get("/api/recordings/session.cbrec/review?speed_limit_kmh=-3").status, 400u);

  // The first request starts the replay (202 with progress); it is answered when done.
  Reply r = get("/api/recordings/session.cbrec/review?speed_limit_kmh=3.6");
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (r.status == 202 && std::chrono::steady_clock::now() < deadline) {
    EXPECT_EQ(r.j()["status"], "running");
    std::this_thread::sleep_for(100ms);
    r = get("/api/recordings/session.cbrec/review?speed_limit_kmh=3.6");
  }
  ASSERT_EQ(r.status, 200u) << r.body;
  const json review = r.j();
  EXPECT_NEAR(review["speed_limit_used_mps"].get<double>(), 1.0, 1e-12);
  EXPECT_EQ(review["samples"].size(), ::review()["samples"].size());
  bool estop = false, speeding = false;
  for (const auto& e : review["events"]) {
    estop = estop || e["kind"] == "estop";
    speeding = speeding || e["kind"] == "speeding";
  }
  EXPECT_TRUE(estop);
  EXPECT_TRUE(speeding);
  // Without a limit: the default, 50 km/h.
  EXPECT_NEAR(get("/api/recordings/session.cbrec/review").j()["speed_limit_used_mps"].get<double>(), 50.0 / 3.6, 1e-12);
  // Held in a variable: a range-for over j()["events"] would walk a destroyed temporary.
  json fast_limit = get("/api/recordings/session.cbrec/review?speed_limit_kmh=200").j();
  for (const auto& e : fast_limit["events"]) EXPECT_NE(e["kind"], "speeding");
}

TEST_F(ConsoleReviewServerTest, ScenariosAndConfigsAreServed) {
  const json sc = get("/api/scenarios").j();
  EXPECT_TRUE(sc["available"].get<bool>());
  EXPECT_GE(sc["scenarios"].size(), 5u);
  const json configs = get("/api/configs").j();
  ASSERT_EQ(configs.size(), 1u);
  EXPECT_EQ(configs[0]["name"], "vehicle");
  const json vehicle = get("/api/configs/vehicle").j();
  EXPECT_EQ(vehicle["text"], slurp(vehicle_file_));
  EXPECT_EQ(get("/api/configs/..%2Fvehicle").status, 404u);
  EXPECT_EQ(get("/api/configs/washout").status, 404u);
}

TEST_F(ConsoleReviewServerTest, ThumbnailsAreTheLatestCompleteFrame) {
  EXPECT_EQ(get("/api/thumbnails").j()["channels"], json({"front", "left"}));
  EXPECT_EQ(get("/api/thumbnail/0.png").status, 404u);  // no snapshot yet
  publish_step(3);
  const Reply front = get("/api/thumbnail/0.png");
  EXPECT_EQ(front.status, 200u);
  EXPECT_EQ(front.content_type, "image/png");
  EXPECT_EQ(front.body, "\x89PNG front");
  EXPECT_EQ(get("/api/thumbnail/1.png").body, "\x89PNG left");
  for (const char* bad : {"/api/thumbnail/2.png", "/api/thumbnail/0.jpg", "/api/thumbnail/.png", "/api/thumbnail/../x.png",
                          "/api/thumbnail/0000.png"})
    EXPECT_EQ(get(bad).status, 404u) << bad;
  publish_step(5);  // frame 2 is not there (yet)
  EXPECT_EQ(get("/api/thumbnail/0.png").status, 404u);
}

TEST_F(ConsoleReviewServerTest, ScenarioAndConfigCommandsOverTheWebSocket) {
  net::io_context ioc;
  websocket::stream<tcp::socket> ws(ioc);
  ws.next_layer().connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), server_->port()));
  ws.handshake("127.0.0.1", "/ws?token=review-token");
  auto command = [&](const json& cmd) {
    ws.text(true);
    ws.write(net::buffer(cmd.dump()));
    for (;;) {
      beast::flat_buffer b;
      ws.read(b);
      json j = json::parse(beast::buffers_to_string(b.data()));
      if (j["type"] == "ack" || j["type"] == "error") return j;
    }
  };
  EXPECT_EQ(command({{"cmd", "scenario"}, {"name", "no_such"}})["type"], "error");
  EXPECT_EQ(chosen_, "");
  EXPECT_EQ(command({{"cmd", "scenario"}, {"name", "mud_crossing"}})["type"], "ack");
  EXPECT_EQ(chosen_, "mud_crossing.toml");
  const std::string before = slurp(vehicle_file_);
  const json bad = command({{"cmd", "config"}, {"name", "vehicle"}, {"text", "name = \"x\"\n[chassis\n"}});
  EXPECT_EQ(bad["type"], "error");
  EXPECT_EQ(bad["line"], 2);
  EXPECT_EQ(slurp(vehicle_file_), before);
  EXPECT_EQ(applied_, 0);
}
