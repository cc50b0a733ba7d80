// Scenario objects, weather conditions, routes and the training exercises that use them, each
// driven by a scripted driver that passes and one that fails; scoring events in the recording;
// the report as HTML and PDF.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sim/core/error.hpp"
#include "sim/session/exercise.hpp"
#include "sim/session/recording.hpp"
#include "sim/session/report_files.hpp"
#include "sim/session/scenario_objects.hpp"
#include "sim/session/session.hpp"

using namespace cabsim;
using namespace cabsim::session;
namespace fs = std::filesystem;

namespace {

const fs::path kSource = CABSIM_SOURCE_DIR;

fs::path exercise_file(const std::string& name) { return kSource / "content/exercises" / (name + ".toml"); }
fs::path driver_csv(const std::string& name) { return kSource / "tests/session/drivers" / (name + ".csv"); }

struct ExerciseRun {
  nlohmann::json summary;
  nlohmann::json result;  // the exercise's
  std::string printed;
  std::vector<double> final_signals;  // object/N/* and weather/* at the end
};

std::vector<std::string> watched(const SignalTable& t) {
  std::vector<std::string> names;
  for (const auto& n : t.names())
    if (n.rfind("object/", 0) == 0 || n.rfind("weather/", 0) == 0) names.push_back(n);
  return names;
}

// The exercise as `cabsim run --exercise` runs it: the virtual driver, or `csv`.
ExerciseRun run_exercise(const std::string& name, const std::string& csv = "", const fs::path& record = {}) {
  const TomlDocument doc = read_toml_file(exercise_file(name));
  SessionOptions o;
  o.scenario_file = load_exercise_def(doc).scenario_file;
  o.fast = true;
  o.quiet = true;
  if (!csv.empty()) o.inputs_csv = driver_csv(csv);
  o.record_file = record;
  Session s(o);
  std::ostringstream out;
  s.add_exercise(document_json(doc), &out);
  ExerciseRun r;
  r.summary = s.run();
  r.result = r.summary.at("exercise");
  r.printed = out.str();
  for (const auto& n : watched(s.signals())) r.final_signals.push_back(s.signals().value(s.signals().resolve(n)));
  std::cout << name << (csv.empty() ? " (virtual driver)" : " (" + csv + ")") << ":\n"
            << r.printed << "  score " << r.result["score"] << (r.result["passed"].get<bool>() ? " passed" : " failed")
            << ", final pose " << r.summary["final_pose"].dump() << "\n";
  return r;
}

int count_criterion(const nlohmann::json& result, const std::string& criterion) {
  int n = 0;
  for (const auto& e : result["events"]) n += e["criterion"] == criterion ? 1 : 0;
  return n;
}

InputError scenario_error(const std::string& text) {
  try {
    load_scenario_def(parse_toml_text(text, "sc.toml"));
  } catch (const InputError& e) {
    return e;
  }
  return InputError("<no error>");
}

const char* kScenarioHead =
    "title = \"t\"\nterrain = \"../terrains/training_ground.toml\"\nvehicle = \"v.toml\"\n[start]\nx_m = 0\ny_m = 0\n";

}  // namespace

TEST(ScenarioObjectsDef, KindsHaveDefaultsAndBadObjectsAreRefusedWithTheirLine) {
  const ScenarioDef s = load_scenario_def(parse_toml_text(
      std::string(kScenarioHead) +
          "[[object]]\nkind = \"cone\"\nposition_m = [1, 2]\n"
          "[[object]]\nkind = \"barrier\"\nname = \"gate\"\nposition_m = [3, 4]\nyaw_deg = 90\njoint = \"hinge\"\n"
          "[[object]]\nkind = \"post\"\nposition_m = [5, 6]\nsize_m = [0.2, 0.2, 2.0]\nenabled = false\n"
          "[conditions]\nvisibility_m = 50\ntime_of_day_h = 22\nfriction_scale = { asphalt_dry = 0.7 }\n",
      "sc.toml"));
  ASSERT_EQ(s.objects.size(), 3u);
  EXPECT_EQ(s.objects[0].name, "cone_0");
  EXPECT_EQ(s.objects[0].size_m[2], 0.75);
  EXPECT_GT(s.objects[0].mass_kg, 0.0);
  EXPECT_EQ(s.objects[1].name, "gate");
  EXPECT_TRUE(s.objects[1].hinge);
  EXPECT_NEAR(s.objects[1].yaw_rad, M_PI / 2, 1e-12);
  EXPECT_EQ(s.objects[2].mass_kg, 0.0) << "a post is static by default";
  EXPECT_FALSE(s.objects[2].enabled);
  EXPECT_EQ(s.objects[2].size_m[2], 2.0);
  EXPECT_EQ(s.conditions.visibility_m, 50.0);
  EXPECT_EQ(s.conditions.time_of_day_h, 22.0);
  ASSERT_EQ(s.conditions.friction_scale.size(), 1u);
  EXPECT_EQ(s.conditions.friction_scale[0].second, 0.7);

  const std::string head = kScenarioHead;
  const InputError kind = scenario_error(head + "[[object]]\nkind = \"cnoe\"\nposition_m = [1, 2]\n");
  EXPECT_EQ(kind.line(), 8) << kind.what();
  EXPECT_NE(std::string(kind.what()).find("cone"), std::string::npos) << kind.what();
  const InputError pos = scenario_error(head + "[[object]]\nkind = \"cone\"\nposition_m = [1]\n");
  EXPECT_EQ(pos.line(), 9) << pos.what();
  const InputError mass = scenario_error(head + "[[object]]\nkind = \"box\"\nposition_m = [1, 2]\nmass_kg = -1\n");
  EXPECT_EQ(mass.line(), 10) << mass.what();
  const InputError hinge = scenario_error(head + "[[object]]\nkind = \"post\"\nposition_m = [1, 2]\njoint = \"hinge\"\n");
  EXPECT_NE(std::string(hinge.what()).find("mass_kg > 0"), std::string::npos) << hinge.what();
  const InputError twice = scenario_error(head + "[[object]]\nkind = \"box\"\nname = \"a\"\nposition_m = [1, 2]\n"
                                                 "[[object]]\nkind = \"box\"\nname = \"a\"\nposition_m = [1, 2]\n");
  EXPECT_NE(std::string(twice.what()).find("defined twice"), std::string::npos) << twice.what();
  const InputError fog = scenario_error(head + "[conditions]\nvisibility_m = 0\n");
  EXPECT_EQ(fog.line(), 8) << fog.what();
  const InputError night = scenario_error(head + "[conditions]\ntime_of_day_h = 25\n");
  EXPECT_NE(std::string(night.what()).find("time_of_day_h"), std::string::npos) << night.what();
  const InputError unknown = scenario_error(head + "[conditions]\nrain = 1\n");
  EXPECT_NE(std::string(unknown.what()).find("rain"), std::string::npos) << unknown.what();
}

TEST(ScenarioObjectsSession, ConesStandOnTheGroundAndAreSignals) {
  SessionOptions o;
  o.scenario_file = kSource / "content/scenarios/slalom.toml";
  o.duration_s = 1.0;
  o.fast = true;
  o.quiet = true;
  Session s(o);
  ASSERT_EQ(s.objects().size(), 6u);
  EXPECT_EQ(s.objects().names()[2], "cone_3");
  s.run();
  const SignalTable& t = s.signals();
  auto v = [&](const std::string& n) { return t.value(t.resolve(n)); };
  EXPECT_EQ(v("objects/count"), 6.0);
  EXPECT_EQ(v("objects/hit_count"), 0.0);
  for (int i = 0; i < 6; ++i) {
    const std::string p = "object/" + std::to_string(i) + "/";
    const double ground = s.terrain().height(v(p + "x"), v(p + "y"));
    // A 750 mm cone's centre of mass is a quarter of its height above its base: it rests there.
    EXPECT_NEAR(v(p + "z") - ground, 0.75 / 4, 0.03) << p;
    EXPECT_NEAR(v(p + "x"), -60.0 + 20.0 * i, 0.01) << p;
    EXPECT_NEAR(v(p + "y"), -80.0, 0.01) << p;
    EXPECT_LT(std::fabs(v(p + "roll")) + std::fabs(v(p + "pitch")), 0.02) << p << " stands upright";
    EXPECT_EQ(v(p + "hit"), 0.0);
    EXPECT_EQ(v(p + "enabled"), 1.0);
  }
}

TEST(ExerciseRoutes, PlaceOnARouteAndConditionFunctions) {
  RouteDef r{"road", {{0, 0}, {100, 0}, {100, 100}}, 8.0, false};
  EXPECT_NEAR(route_place(r, 50, 3).offset_m, 3.0, 1e-12) << "left of the direction of travel is +";
  EXPECT_NEAR(route_place(r, 50, -2).offset_m, -2.0, 1e-12);
  EXPECT_NEAR(route_place(r, 103, 50).offset_m, -3.0, 1e-12);
  EXPECT_NEAR(route_place(r, -5, 0).distance_m, 5.0, 1e-12) << "past an open route's start";
  RouteDef loop{"loop", {{0, 0}, {100, 0}, {100, 100}, {0, 100}}, 8.0, true};
  EXPECT_NEAR(route_place(loop, -2, 50).distance_m, 2.0, 1e-12) << "the closing segment counts";

  SignalTable table;
  Signal x = table.add_real("vehicle/x", "m");
  Signal y = table.add_real("vehicle/y", "m");
  const ExerciseDef def = load_exercise_def(parse_toml_text(R"X(
[[route]]
name = "road"
width_m = 8.0
points = [[0, 0], [100, 0]]
[[event]]
when = "not on_route(\"road\")"
repeat = true
message = "off"
[[event]]
when = "route_offset(\"road\") > 3"
repeat = true
message = "near the left edge"
[[score]]
kind = "lane_departure"
route = "road"
hold_s = 0.5
penalty = 20
)X",
                                                            "ex.toml"),
                                            false);
  ExerciseComponent c(def, table, {});
  int step = 0;
  auto run_to = [&](double t) {
    while ((step + 1) * 0.01 <= t + 1e-9) ++step, c.on_external_step(StepContext{step, step * 0.01, 0.01});
  };
  x.set(50);
  y.set(1);
  run_to(1.0);
  y.set(3.5);  // near the edge, still on
  run_to(2.0);
  y.set(4.5);  // off from 2.01: counts from 2.51
  run_to(3.0);
  y.set(-4.5);  // off on the other side: still one departure
  run_to(4.0);
  y.set(0);
  run_to(5.0);
  ASSERT_EQ(c.messages().size(), 2u);
  EXPECT_EQ(c.messages()[0].text, "near the left edge");
  EXPECT_NEAR(c.messages()[0].t, 1.01, 1e-9);
  EXPECT_EQ(c.messages()[1].text, "off");
  ASSERT_EQ(c.scoring_events().size(), 1u);
  EXPECT_EQ(c.scoring_events()[0].criterion, "lane_departure");
  EXPECT_NEAR(c.scoring_events()[0].t, 2.51, 1e-9);
  EXPECT_EQ(c.scoring_events()[0].what, "left the route 'road'");

  // Unknown routes are refused when the file loads, unknown objects when bound.
  try {
    load_exercise_def(parse_toml_text("[[event]]\nwhen = \"on_route('rood')\"\nmessage = \"m\"\n", "ex.toml"), false);
    ADD_FAILURE() << "an unknown route loads";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown route 'rood'"), std::string::npos) << e.what();
  }
  const ExerciseDef hit = load_exercise_def(
      parse_toml_text("[[event]]\nwhen = \"t > 1 and hit('barier')\"\nmessage = \"m\"\n", "ex.toml"), false);
  try {
    ExerciseComponent bad(hit, table, {}, {}, nullptr, {"barrier"});
    ADD_FAILURE() << "an unknown object binds";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_NE(std::string(e.what()).find("did you mean 'barrier'"), std::string::npos) << e.what();
  }
}

TEST(TrainingExercises, AllShippedExercisesLoadAndBind) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(kSource / "content/exercises")) {
    if (entry.path().extension() != ".toml") continue;
    ++count;
    const TomlDocument doc = read_toml_file(entry.path());
    SessionOptions o;
    o.scenario_file = load_exercise_def(doc).scenario_file;
    o.duration_s = 0.02;
    o.fast = true;
    o.quiet = true;
    Session s(o);
    if (doc.text.find("classroom/") != std::string::npos) {
      // A classroom exercise (the convoy) reads the classroom's signals: refused, naming them,
      // in a session without the classroom; it binds where the classroom declared them.
      Session alone(o);
      EXPECT_THROW(alone.add_exercise(document_json(doc)), InputError) << entry.path();
      for (const char* name : {"classroom/slot", "classroom/peers", "classroom/collision"}) s.signals().add(name);
    }
    EXPECT_NO_THROW(s.add_exercise(document_json(doc))) << entry.path();
  }
  EXPECT_GE(count, 8);
}

TEST(TrainingExercises, SlalomConesAreKnockedOverByAStraightDriver) {
  const ExerciseRun weave = run_exercise("slalom");
  EXPECT_TRUE(weave.result["passed"].get<bool>()) << weave.result.dump(1);
  EXPECT_EQ(count_criterion(weave.result, "collision"), 0);

  const ExerciseRun straight = run_exercise("slalom", "slalom_straight");
  EXPECT_FALSE(straight.result["passed"].get<bool>()) << straight.result.dump(1);
  EXPECT_GE(count_criterion(straight.result, "collision"), 3) << straight.result.dump(1);
  for (const auto& e : straight.result["events"]) {
    if (e["criterion"] != "collision") continue;
    EXPECT_NEAR(e["y"].get<double>(), -80.0, 1.5) << "where the vehicle was when it hit the cone";
    EXPECT_NE(e["what"].get<std::string>().find("knocked over cone_"), std::string::npos);
  }
}

TEST(TrainingExercises, NightFogRoadLaneDeparture) {
  const ExerciseRun follow = run_exercise("night_fog_road");
  EXPECT_TRUE(follow.result["passed"].get<bool>()) << follow.result.dump(1);
  EXPECT_EQ(count_criterion(follow.result, "lane_departure"), 0);
  EXPECT_NE(follow.printed.find("The fog thickens"), std::string::npos);

  const ExerciseRun straight = run_exercise("night_fog_road", "night_fog_straight");
  EXPECT_FALSE(straight.result["passed"].get<bool>()) << straight.result.dump(1);
  EXPECT_GE(count_criterion(straight.result, "lane_departure"), 1) << straight.result.dump(1);
}

TEST(TrainingExercises, ObstacleAppearsByEventAndACollisionFails) {
  const ExerciseRun blind = run_exercise("obstacle");  // the virtual driver does not look
  EXPECT_FALSE(blind.result["passed"].get<bool>()) << blind.result.dump(1);
  ASSERT_EQ(count_criterion(blind.result, "collision"), 1) << blind.result.dump(1);
  EXPECT_NE(blind.printed.find("You hit the barrier."), std::string::npos);

  const ExerciseRun stop = run_exercise("obstacle", "obstacle_brake");
  EXPECT_TRUE(stop.result["passed"].get<bool>()) << stop.result.dump(1);
  EXPECT_EQ(count_criterion(stop.result, "collision"), 0);
  EXPECT_NE(stop.printed.find("Obstacle ahead"), std::string::npos);
  EXPECT_LT(stop.summary["final_pose"]["x"].get<double>(), 18.0) << "stopped short of the barrier";
}

TEST(TrainingExercises, StuckThrottleFailure) {
  const ExerciseRun react = run_exercise("failure", "failure_neutral_brake");
  EXPECT_TRUE(react.result["passed"].get<bool>()) << react.result.dump(1);
  EXPECT_NE(react.printed.find("Stopped safely."), std::string::npos);

  const ExerciseRun ignore = run_exercise("failure", "failure_no_reaction");
  EXPECT_FALSE(ignore.result["passed"].get<bool>()) << ignore.result.dump(1);
  EXPECT_NE(ignore.printed.find("did not stop before the bend"), std::string::npos);
}

TEST(TrainingRecording, ScoringEventsAndObjectsReplayFromTheRecording) {
  // The straight slalom driver knocks cones about: the recording carries each scoring event as
  // it happened and the result at its end; a replay moves the cones identically.
  const fs::path rec_file = fs::temp_directory_path() / "cabsim_training_slalom.cbrec";
  const ExerciseRun live = run_exercise("slalom", "slalom_straight", rec_file);
  const Recording rec = read_recording(rec_file);
  ASSERT_TRUE(rec.complete) << rec.damage;
  ASSERT_EQ(rec.scoring.size(), live.result["events"].size());
  for (std::size_t i = 0; i < rec.scoring.size(); ++i) EXPECT_EQ(rec.scoring[i], live.result["events"][i]) << i;
  ASSERT_TRUE(rec.end.contains("exercise"));
  EXPECT_EQ(rec.end["exercise"], live.result);

  SessionOptions o;
  o.fast = true;
  o.quiet = true;
  Session replay(rec, o);
  replay.add_exercise(rec.header["exercise"]);
  const nlohmann::json summary = replay.run();
  EXPECT_EQ(summary["exercise"], live.result);
  std::vector<double> final_signals;
  for (const auto& n : watched(replay.signals()))
    final_signals.push_back(replay.signals().value(replay.signals().resolve(n)));
  EXPECT_EQ(final_signals, live.final_signals) << "the cones end where they ended";
  EXPECT_EQ(summary["final_pose"], live.summary["final_pose"]);
}

TEST(TrainingConditions, WeatherSignalsStartFromTheScenarioAndEventsChangeThem) {
  const fs::path rec_file = fs::temp_directory_path() / "cabsim_training_fog.cbrec";
  const TomlDocument doc = read_toml_file(exercise_file("night_fog_road"));
  SessionOptions o;
  o.scenario_file = load_exercise_def(doc).scenario_file;
  o.duration_s = 6.0;
  o.fast = true;
  o.quiet = true;
  o.record_file = rec_file;
  Session s(o);
  const SignalTable& t = s.signals();
  EXPECT_EQ(t.value(t.resolve("weather/visibility_m")), 50.0);
  EXPECT_EQ(t.value(t.resolve("weather/time_of_day_h")), 22.5);
  EXPECT_EQ(t.info(t.resolve("weather/visibility_m")).access, SignalAccess::writable);
  // [conditions] friction_scale: dew on the asphalt.
  const auto& surfaces = s.terrain().surfaces();
  EXPECT_NEAR(surfaces.at(surfaces.index_of("asphalt_dry")).mu_scale, 0.9, 1e-12);
  EXPECT_NEAR(surfaces.at(surfaces.index_of("gravel")).mu_scale, 0.6, 1e-12) << "the others as the file says";
  s.add_exercise(document_json(doc));
  s.run();  // 6 s at 9 m/s from x = 100: into the bend zone (x > 120) at about 2.3 s
  EXPECT_EQ(t.value(t.resolve("weather/visibility_m")), 30.0);
  const Recording rec = read_recording(rec_file);
  bool recorded = false;
  for (const auto& e : rec.events)
    recorded = recorded || (e.type == ChunkType::set && e.body["signal"] == "weather/visibility_m");
  EXPECT_TRUE(recorded) << "the fog's change is a recorded set, replayed at the same step";
}

TEST(TrainingReport, HtmlFromTheRecordedScoreAndAPdfWhenChromiumIsThere) {
  const fs::path dir = fs::temp_directory_path() / "cabsim_training_report";
  fs::create_directories(dir);
  const fs::path rec_file = dir / "obstacle.cbrec";
  const ExerciseRun live = run_exercise("obstacle", "", rec_file);
  // One report: FILE.pdf writes FILE.html beside it and prints it, when Chromium is there.
  const auto chromium = find_chromium();
  const ReportFiles files = write_exercise_report(rec_file, dir / (chromium ? "r.pdf" : "r.html"));
  EXPECT_TRUE(files.scored_from_recording);
  EXPECT_EQ(files.html, dir / "r.html");
  std::ifstream in(files.html);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("as recorded during the session"), std::string::npos);
  EXPECT_NE(text.find("collided with the barrier"), std::string::npos);
  EXPECT_NE(text.find("route road"), std::string::npos) << "the route is drawn on the map";
  EXPECT_EQ(live.result["events"].size(), 2u) << live.result.dump(1);

  if (!chromium) GTEST_SKIP() << "no chromium on this machine: the PDF is not tested";
  ASSERT_EQ(files.pdf, dir / "r.pdf") << files.note;
  std::ifstream p(files.pdf, std::ios::binary);
  char magic[5] = {};
  p.read(magic, 4);
  EXPECT_EQ(std::string(magic), "%PDF");
  EXPECT_GT(fs::file_size(files.pdf), 5000u);
}

TEST(ScenarioObjectsSession, AHingedGateSwingsOpenAboutItsHingeWhenDrivenThrough) {
  // A 3 m barrier hinged at its -x end, across the south straight (yaw 90 degrees: its -x end at
  // the road's right edge, y = -81.5), driven into at its middle by the straight driver.
  const fs::path dir = fs::temp_directory_path() / "cabsim_hinge_gate";
  fs::create_directories(dir);
  std::string text;
  {
    std::ifstream in(kSource / "content/scenarios/slalom.toml");
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str().substr(0, ss.str().find("[[object]]"));
  }
  for (const char* rel : {"../terrains/", "../surfaces.toml", "../vehicles/"})
    for (std::size_t p = text.find(rel); p != std::string::npos; p = text.find(rel, p + 1))
      text.replace(p, 3, (kSource / "content").string() + "/");
  text += "[[object]]\nkind = \"barrier\"\nname = \"gate\"\nposition_m = [-60.0, -80.0]\nyaw_deg = 90.0\n"
          "size_m = [3.0, 0.2, 1.0]\nmass_kg = 40.0\njoint = \"hinge\"\n";
  std::ofstream(dir / "gate.toml") << text;
  SessionOptions o;
  o.scenario_file = dir / "gate.toml";
  o.inputs_csv = driver_csv("slalom_straight");
  o.duration_s = 12.0;
  o.fast = true;
  o.quiet = true;
  Session s(o);
  const SignalTable& t = s.signals();
  auto v = [&](const std::string& n) { return t.value(t.resolve(n)); };
  // Where the hinge is: half a length back along the barrier's own x axis from its centre.
  auto hinge = [&] {
    const double yaw = v("object/0/yaw");
    return std::array<double, 2>{v("object/0/x") - 1.5 * std::cos(yaw), v("object/0/y") - 1.5 * std::sin(yaw)};
  };
  const auto at_start = hinge();
  EXPECT_NEAR(at_start[0], -60.0, 0.01);
  EXPECT_NEAR(at_start[1], -81.5, 0.01);
  s.run();
  EXPECT_EQ(v("object/0/hit"), 1.0) << "the vehicle reached the gate";
  const double swung = std::fabs(std::remainder(v("object/0/yaw") - M_PI / 2, 2 * M_PI));
  std::cout << "gate swung " << swung * 180 / M_PI << " degrees; vehicle at x = " << v("vehicle/x") << "\n";
  EXPECT_GT(swung, 0.5) << "pushed open by at least 30 degrees";
  const auto at_end = hinge();
  EXPECT_NEAR(at_end[0], at_start[0], 0.05) << "the hinge end stays where it is fixed";
  EXPECT_NEAR(at_end[1], at_start[1], 0.05);
  EXPECT_GT(v("vehicle/x"), -55.0) << "and the vehicle got through";
}
