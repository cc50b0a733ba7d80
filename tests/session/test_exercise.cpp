#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sim/core/error.hpp"
#include "sim/session/exercise.hpp"
#include "sim/session/exercise_report.hpp"
#include "sim/session/session.hpp"

using namespace cabsim;
using namespace cabsim::session;
namespace fs = std::filesystem;

namespace {

// The signals an exercise reads, on a bare table.
struct Bench {
  SignalTable table;
  Signal x = table.add_real("vehicle/x", "m");
  Signal y = table.add_real("vehicle/y", "m");
  Signal speed = table.add_real("vehicle/speed", "m/s");
  Signal fx = table.add_real("vehicle/fx", "m/s^2");
  Signal running = table.add("engine/running", {.unit = "bool", .kind = SignalKind::boolean, .initial = 1.0});
  Signal throttle = table.add_real("input/throttle", "");
  Signal fog = table.add("weather/fog_m", {.unit = "m", .access = SignalAccess::writable, .min = 0.0, .max = 10000.0});
  std::vector<std::pair<std::string, double>> sets;
  std::ostringstream out;
  int step = 0;
  static constexpr double dt = 0.01;

  std::unique_ptr<ExerciseComponent> make(const std::string& toml) {
    const ExerciseDef def = load_exercise_def(parse_toml_text(toml, "ex.toml"), false);
    return std::make_unique<ExerciseComponent>(
        def, table, [this](const std::string& n, double v) { sets.emplace_back(n, v); }, nullptr, &out);
  }
  // Runs the component until time `until_s`.
  void run_to(ExerciseComponent& c, double until_s) {
    while ((step + 1) * dt <= until_s + 1e-9) {
      ++step;
      c.on_external_step(StepContext{step, step * dt, dt});
    }
  }
};

double eval(const std::string& text, const SignalTable& t, double time = 0.0, std::vector<char> zones = {}) {
  Condition c = parse_condition(text, "c.toml", {1, 1}, {"a", "b"});
  bind_condition(c, t);
  zones.resize(2, 0);
  return eval_condition(c, EvalEnv{&t, time, &zones});
}

InputError load_error(const std::string& toml, SignalTable* bind_to = nullptr) {
  try {
    const ExerciseDef def = load_exercise_def(parse_toml_text(toml, "ex.toml"), false);
    if (bind_to) ExerciseComponent c(def, *bind_to, {});
  } catch (const InputError& e) {
    return e;
  }
  return InputError("<no error>");
}

}  // namespace

TEST(ExerciseCondition, PrecedenceAndLogic) {
  Bench b;
  b.speed.set(14.0);
  b.fx.set(-2.0);
  EXPECT_EQ(eval("vehicle/speed > 13.9 and t > 20", b.table, 20.5), 1.0);
  EXPECT_EQ(eval("vehicle/speed > 13.9 and t > 20", b.table, 19.0), 0.0);
  // and binds tighter than or: 1 or (1 and 0) = 1; (1 or 1) and 0 = 0.
  EXPECT_EQ(eval("1 or 1 and 0", b.table), 1.0);
  EXPECT_EQ(eval("(1 or 1) and 0", b.table), 0.0);
  // not binds tighter than and, looser than comparison.
  EXPECT_EQ(eval("not vehicle/speed > 20 and 1", b.table), 1.0);
  EXPECT_EQ(eval("not (1 and 0)", b.table), 1.0);
  EXPECT_EQ(eval("not not 0", b.table), 0.0);
  // unary minus, comparisons of every kind.
  EXPECT_EQ(eval("vehicle/fx < -1.5", b.table), 1.0);
  EXPECT_EQ(eval("-vehicle/fx == 2", b.table), 1.0);
  EXPECT_EQ(eval("vehicle/speed >= 14 and vehicle/speed <= 14 and vehicle/speed != 13", b.table), 1.0);
  EXPECT_EQ(eval("1e1 == 10 and .5 < 1 and true and not false", b.table), 1.0);
  EXPECT_EQ(eval("vehicle/speed", b.table), 14.0);
  EXPECT_EQ(eval("in_zone(\"b\") and not in_zone('a')", b.table, 0.0, {0, 1}), 1.0);
}

TEST(ExerciseCondition, SyntaxErrorsCarryTheirColumn) {
  struct Case {
    std::string text;
    int column;  // 1-based column in "when = \"...\"" (the text starts at column 9)
    std::string says;
  };
  const std::vector<Case> cases = {
      {"vehicle/speed > and t", 9 + 16, "expected a value, found 'and'"},
      {"vehicle/speed > 3 and", 9 + 21, "expected a value at the end"},
      {"(t > 1", 9 + 6, "expected ')'"},
      {"t > 1)", 9 + 5, "unexpected ')'"},
      {"t = 1", 9 + 2, "use '=='"},
      {"1 < t < 3", 9 + 6, "do not chain"},
      {"Vehicle/Speed > 1", 9, "lower snake case"},
      {"t > 1..2", 9 + 4, "malformed number"},
      {"in_zone('nowhere')", 9 + 8, "unknown zone 'nowhere'"},
      {"in_zone('slop')", 9 + 8, "did you mean 'slope'"},
      {"t > 1 # x", 9 + 6, "unexpected '#'"},
      {"", 9, "empty condition"},
  };
  for (const Case& c : cases) {
    const std::string toml = "[[zone]]\nname = \"slope\"\npoints = [[0, 0], [1, 0], [1, 1]]\n[[event]]\nwhen = \"" +
                             c.text + "\"\nmessage = \"m\"\n";
    const InputError e = load_error(toml);
    EXPECT_EQ(e.file(), "ex.toml") << c.text << ": " << e.what();
    EXPECT_EQ(e.line(), 5) << c.text << ": " << e.what();
    EXPECT_EQ(e.column(), c.column) << c.text << ": " << e.what();
    EXPECT_NE(std::string(e.what()).find(c.says), std::string::npos) << c.text << ": " << e.what();
  }
}

// Regression (issue 22): the parser recursed once per '(' or 'not', so a condition of a few
// hundred KB overflowed the stack; deep nesting is refused at its column.
TEST(ExerciseCondition, DeepNestingIsRefusedNotAStackOverflow) {
  for (const std::string& text : {std::string(200000, '(') + "1" + std::string(200000, ')'),
                                  [] {
                                    std::string t;
                                    for (int i = 0; i < 100000; ++i) t += "not ";
                                    return t + "1";
                                  }(),
                                  std::string(200000, '-') + "1"}) {
    try {
      parse_condition(text, "c.toml", {3, 10}, {});
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_NE(e.what_only().find("nested deeper than 64"), std::string::npos) << e.what_only().substr(0, 300);
      EXPECT_LT(e.what_only().size(), 400u) << "the condition's text is cut in the message";
    }
  }
}

TEST(ExerciseCondition, UnknownSignalNamesTheNearestAtItsPosition) {
  Bench b;
  const InputError e = load_error("[[event]]\nwhen = \"t > 2 and vehicle/sped > 1\"\nmessage = \"m\"\n", &b.table);
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.column(), 9 + 10);
  EXPECT_NE(std::string(e.what()).find("ex.toml:2:19: "), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("did you mean 'vehicle/speed'"), std::string::npos) << e.what();
  // A set on a read-only or unknown signal, or out of range, is refused at its key.
  const InputError ro = load_error("[[event]]\nwhen = \"t > 1\"\nset = { \"vehicle/speed\" = 1.0 }\n", &b.table);
  EXPECT_EQ(ro.line(), 3);
  EXPECT_NE(std::string(ro.what()).find("read-only"), std::string::npos) << ro.what();
  const InputError range = load_error("[[event]]\nwhen = \"t > 1\"\nset = { \"weather/fog_m\" = -5 }\n", &b.table);
  EXPECT_NE(std::string(range.what()).find("out of range"), std::string::npos) << range.what();
  const InputError unknown = load_error("[[event]]\nwhen = \"t > 1\"\nset = { \"weather/fog\" = 5 }\n", &b.table);
  EXPECT_NE(std::string(unknown.what()).find("did you mean 'weather/fog_m'"), std::string::npos) << unknown.what();
  // Unknown keys and criteria are refused by the strict reader.
  EXPECT_NE(std::string(load_error("[[score]]\nkind = \"stal\"\npenalty = 1\n").what()).find("stall"), std::string::npos);
  EXPECT_NE(std::string(load_error("[[event]]\nwhen = \"t > 1\"\nmesage = \"m\"\n").what()).find("did you mean"),
            std::string::npos);
  EXPECT_NE(std::string(load_error("[[score]]\nkind = \"rollback\"\nzone = \"nope\"\npenalty = 1\n").what())
                .find("unknown zone 'nope'"),
            std::string::npos);
}

TEST(ExerciseZones, PolygonMembership) {
  // An L shape: the notch at the top right is outside.
  const std::vector<std::array<double, 2>> l = {{0, 0}, {10, 0}, {10, 5}, {5, 5}, {5, 10}, {0, 10}};
  EXPECT_TRUE(point_in_polygon(l, 1, 1));
  EXPECT_TRUE(point_in_polygon(l, 9, 4));
  EXPECT_TRUE(point_in_polygon(l, 4, 9));
  EXPECT_FALSE(point_in_polygon(l, 7, 7));
  EXPECT_FALSE(point_in_polygon(l, -1, 1));
  EXPECT_FALSE(point_in_polygon(l, 11, 1));
  // in_zone follows vehicle/x, vehicle/y through the component.
  Bench b;
  auto c = b.make("[[zone]]\nname = \"l\"\npoints = [[0, 0], [10, 0], [10, 5], [5, 5], [5, 10], [0, 10]]\n"
                  "[[event]]\nwhen = \"in_zone(\\\"l\\\")\"\nrepeat = true\nmessage = \"in\"\n");
  b.x.set(7);
  b.y.set(7);
  b.run_to(*c, 1.0);
  EXPECT_TRUE(c->messages().empty());
  b.x.set(4);
  b.run_to(*c, 2.0);
  b.x.set(7);
  b.run_to(*c, 3.0);
  b.x.set(2);
  b.run_to(*c, 4.0);
  ASSERT_EQ(c->messages().size(), 2u);
  EXPECT_NEAR(c->messages()[0].t, 1.01, 1e-9);
  EXPECT_NEAR(c->messages()[1].t, 3.01, 1e-9);
}

TEST(ExerciseEvents, OnceRepeatHoldSetsAndMessages) {
  Bench b;
  auto c = b.make(R"(
[[event]]
when = "vehicle/speed > 13.9 and t > 2"
message = "Fog ahead"
set = { "weather/fog_m" = 50.0 }
[[event]]
when = "vehicle/speed > 13.9"
repeat = true
hold_s = 0.5
message = "slow down"
)");
  b.speed.set(15.0);
  b.run_to(*c, 1.0);  // 'slow down' after 0.5 s of speed (from t = 0.01)
  b.speed.set(10.0);
  b.run_to(*c, 3.0);
  b.speed.set(15.0);
  b.run_to(*c, 5.0);  // both: the fog at once (t = 3.01), 'slow down' at 3.51
  b.speed.set(10.0);
  b.run_to(*c, 6.0);
  b.speed.set(15.0);
  b.run_to(*c, 8.0);  // the fog was once; 'slow down' again at 6.51
  ASSERT_EQ(c->messages().size(), 4u);
  EXPECT_EQ(c->messages()[0].text, "slow down");
  EXPECT_NEAR(c->messages()[0].t, 0.51, 1e-9);
  EXPECT_EQ(c->messages()[1].text, "Fog ahead");
  EXPECT_NEAR(c->messages()[1].t, 3.01, 1e-9);
  EXPECT_NEAR(c->messages()[2].t, 3.51, 1e-9);
  EXPECT_NEAR(c->messages()[3].t, 6.51, 1e-9);
  ASSERT_EQ(b.sets.size(), 1u);
  EXPECT_EQ(b.sets[0].first, "weather/fog_m");
  EXPECT_EQ(b.sets[0].second, 50.0);
  EXPECT_NE(b.out.str().find("cabsim: exercise: t=3.01: Fog ahead\n"), std::string::npos) << b.out.str();
}

TEST(ExerciseScoring, EachCriterionFiresAtTheRightTime) {
  Bench b;
  auto c = b.make(R"(
[exercise]
title = "all criteria"
pass_mark = 50
[[zone]]
name = "slope"
points = [[0, 0], [100, 0], [100, 100], [0, 100]]
[[score]]
kind = "speed_limit"
zone = "slope"
limit_mps = 8.0
hold_s = 0.0
penalty = 10
[[score]]
kind = "harsh_braking"
threshold_mps2 = 5.0
penalty = 5
[[score]]
kind = "harsh_acceleration"
threshold_mps2 = 4.0
penalty = 4
[[score]]
kind = "stall"
penalty = 20
[[score]]
kind = "rollback"
zone = "slope"
penalty = 30
[[score]]
kind = "stuck"
penalty = 7
[[score]]
kind = "time_limit"
limit_s = 20.0
goal = "vehicle/x > 200"
penalty = 3
)");
  b.x.set(-10);  // outside the zone
  b.y.set(50);
  b.speed.set(12.0);  // over the limit, but not in the zone
  b.run_to(*c, 1.0);
  EXPECT_TRUE(c->scoring_events().empty());
  b.x.set(10);  // into the zone at 12 m/s: speeding at 1.01
  b.run_to(*c, 2.0);
  b.fx.set(-6.0);  // braking from 2.01; counts after 0.2 s: 2.21
  b.run_to(*c, 2.1);
  b.fx.set(0.0);  // too short: 2.01..2.10 is under 0.2 s (re-armed)
  b.run_to(*c, 2.5);
  b.fx.set(-6.0);  // 2.51 .. 2.71
  b.run_to(*c, 3.0);
  b.fx.set(4.5);  // accelerating 3.01 .. 3.21
  b.speed.set(5.0);
  b.run_to(*c, 4.0);
  b.fx.set(0.0);
  b.running.set(0.0);  // stall at 4.01
  b.run_to(*c, 5.0);
  b.running.set(1.0);
  b.speed.set(-0.05);  // not yet rolling back
  b.run_to(*c, 6.0);
  b.speed.set(-0.2);  // rollback at 6.01
  b.run_to(*c, 7.0);
  b.speed.set(0.1);
  b.throttle.set(0.4);  // not enough throttle to count as stuck
  b.run_to(*c, 13.0);
  b.throttle.set(0.8);  // stuck from 13.01: counts at 18.01
  b.run_to(*c, 19.0);
  b.throttle.set(0.0);
  b.run_to(*c, 25.0);  // time limit at 20.00

  const auto& ev = c->scoring_events();
  const std::vector<std::pair<std::string, double>> expected = {
      {"speed_limit", 1.01}, {"harsh_braking", 2.71}, {"harsh_acceleration", 3.21}, {"stall", 4.01},
      {"rollback", 6.01},    {"stuck", 18.01},        {"time_limit", 20.0}};
  ASSERT_EQ(ev.size(), expected.size()) << c->result_json().dump(1);
  for (std::size_t i = 0; i < ev.size(); ++i) {
    EXPECT_EQ(ev[i].criterion, expected[i].first) << i;
    EXPECT_NEAR(ev[i].t, expected[i].second, 1e-9) << ev[i].criterion;
  }
  EXPECT_EQ(ev[0].x, 10.0);
  EXPECT_EQ(ev[0].y, 50.0);
  EXPECT_DOUBLE_EQ(c->score(), 100.0 - 10 - 5 - 4 - 20 - 30 - 7 - 3);
  EXPECT_FALSE(c->passed());
  EXPECT_FALSE(c->completed());
  const nlohmann::json j = c->result_json();
  EXPECT_EQ(j["title"], "all criteria");
  EXPECT_EQ(j["events"].size(), 7u);
  EXPECT_EQ(j["events"][3]["what"], "engine stalled");
  EXPECT_EQ(j["events"][3]["penalty"], 20.0);
  EXPECT_NE(b.out.str().find("cabsim: exercise: t=4.01: penalty 20: engine stalled\n"), std::string::npos) << b.out.str();
}

TEST(ExerciseScoring, StallNeedsARunningEngineAndGoalsPass) {
  Bench b;
  b.running.set(0.0);  // engine off at the start: starting it is not a stall
  auto c = b.make(R"(
[exercise]
pass_mark = 70
[[score]]
kind = "stall"
penalty = 20
[[score]]
kind = "time_limit"
limit_s = 5.0
goal = "vehicle/x > 10"
penalty = 50
[[score]]
kind = "condition"
when = "vehicle/x > 5 and vehicle/x < 6"
what = "cone hit"
once = true
penalty = 15
)");
  b.run_to(*c, 1.0);
  b.running.set(1.0);
  b.x.set(5.5);  // cone at 1.01
  b.run_to(*c, 2.0);
  b.x.set(4.0);
  b.run_to(*c, 2.5);
  b.x.set(5.5);  // once: no second penalty
  b.run_to(*c, 3.0);
  b.x.set(11.0);  // goal at 3.01
  b.run_to(*c, 10.0);
  ASSERT_EQ(c->scoring_events().size(), 1u);
  EXPECT_EQ(c->scoring_events()[0].what, "cone hit");
  EXPECT_DOUBLE_EQ(c->score(), 85.0);
  EXPECT_TRUE(c->completed());
  EXPECT_TRUE(c->passed());
}

TEST(ExerciseScoring, ShippedExercisesLoad) {
  for (const char* name : {"slope_start", "brake_to_line", "slalom", "mud_crossing"}) {
    const fs::path file = fs::path(CABSIM_SOURCE_DIR) / "content/exercises" / (std::string(name) + ".toml");
    const ExerciseDef def = load_exercise_file(file);
    EXPECT_FALSE(def.title.empty()) << name;
    EXPECT_TRUE(fs::exists(def.scenario_file)) << def.scenario_file;
    EXPECT_FALSE(def.criteria.empty()) << name;
    EXPECT_NO_THROW(load_scenario_def(read_toml_file(def.scenario_file))) << def.scenario_file;
  }
}

TEST(ExerciseSession, ShippedExercisesRunWithTheVirtualDriver) {
  // The scenario's virtual driver drives each shipped exercise: the names resolve against a
  // real session's signals and the scores come out as the driver deserves.
  for (const char* name : {"slope_start", "brake_to_line", "slalom", "mud_crossing"}) {
    const ExerciseDef def =
        load_exercise_file(fs::path(CABSIM_SOURCE_DIR) / "content/exercises" / (std::string(name) + ".toml"));
    SessionOptions o;
    o.scenario_file = def.scenario_file;
    o.fast = true;
    o.quiet = true;
    Session s(o);
    std::ostringstream out;
    auto& ex = s.manager().add_component<ExerciseComponent>(
        def, s.signals(), [&s](const std::string& n, double v) { s.request_set(n, v); }, [&s] { s.request_stop(); },
        &out);
    s.run();
    std::cout << name << ":\n" << out.str() << "  " << ex.result_json()["events"].dump() << "\n  score " << ex.score()
              << (ex.passed() ? " passed" : " failed") << "\n";
    const std::string n = name;
    if (n == "slope_start") {
      EXPECT_TRUE(ex.passed()) << out.str();
      EXPECT_TRUE(ex.scoring_events().empty()) << out.str();
    } else if (n == "brake_to_line") {
      // The virtual driver only follows the course: it never brakes for the line, and fails.
      EXPECT_FALSE(ex.passed()) << out.str();
      EXPECT_NE(out.str().find("crossed the line"), std::string::npos) << out.str();
    } else if (n == "slalom") {
      EXPECT_TRUE(ex.completed()) << out.str();
      EXPECT_NE(out.str().find("Slalom done."), std::string::npos) << out.str();
    } else {
      EXPECT_NE(out.str().find("In the mud"), std::string::npos) << out.str();
      EXPECT_TRUE(ex.passed()) << out.str();
    }
  }
}

TEST(ExerciseSession, SlopeStartRunsInARealSessionDeterministically) {
  const fs::path file = fs::path(CABSIM_SOURCE_DIR) / "content/exercises/slope_start.toml";
  auto run_once = [&](std::string* printed) {
    const ExerciseDef def = load_exercise_file(file);
    SessionOptions o;
    o.scenario_file = def.scenario_file;
    o.duration_s = 30.0;
    o.fast = true;
    o.quiet = true;
    o.log_csv = fs::temp_directory_path() / "cabsim_exercise_test_log.csv";
    Session s(o);
    std::ostringstream out;
    auto& ex = s.manager().add_component<ExerciseComponent>(
        def, s.signals(), [&s](const std::string& n, double v) { s.request_set(n, v); }, [&s] { s.request_stop(); },
        &out);
    nlohmann::json summary = s.run();
    summary["exercise"] = ex.result_json();
    *printed = out.str();
    return summary;
  };
  std::string printed;
  const nlohmann::json a = run_once(&printed);
  std::cout << printed << a["exercise"].dump(1) << "\n";
  const nlohmann::json& ex = a["exercise"];
  EXPECT_EQ(ex["title"], "Slope start");
  EXPECT_NE(printed.find("cabsim: exercise: t=0.50: Drive up the slope"), std::string::npos) << printed;
  ASSERT_TRUE(ex["score"].is_number());
  ASSERT_TRUE(ex["events"].is_array());
  for (const auto& e : ex["events"]) {
    EXPECT_TRUE(e.contains("t") && e.contains("x") && e.contains("y") && e.contains("what") && e.contains("penalty"));
  }
  std::string printed_b;
  const nlohmann::json b = run_once(&printed_b);
  EXPECT_EQ(a["exercise"].dump(), b["exercise"].dump()) << "the same session gives the same score";
  EXPECT_EQ(printed, printed_b);
}

TEST(ExerciseSession, SlopeStartFailsWhenTheDriverLetsItRollBack) {
  // A scripted driver climbs onto the slope, then lets go in neutral: the vehicle rolls back.
  const fs::path csv = fs::temp_directory_path() / "cabsim_exercise_rollback.csv";
  {
    std::ofstream f(csv);
    f << "t,steer,throttle,brake,clutch,gear,handbrake\n0,0,0.5,0,0,1,0\n6,0,0,0,0,0,0\n";
  }
  const ExerciseDef def = load_exercise_file(fs::path(CABSIM_SOURCE_DIR) / "content/exercises/slope_start.toml");
  SessionOptions o;
  o.scenario_file = def.scenario_file;
  o.duration_s = 20.0;
  o.fast = true;
  o.quiet = true;
  o.inputs_csv = csv;
  o.log_csv = fs::temp_directory_path() / "cabsim_exercise_test_rollback_log.csv";
  Session s(o);
  std::ostringstream out;
  auto& ex = s.manager().add_component<ExerciseComponent>(
      def, s.signals(), [&s](const std::string& n, double v) { s.request_set(n, v); }, [&s] { s.request_stop(); },
      &out);
  s.run();
  const nlohmann::json j = ex.result_json();
  std::cout << out.str();
  EXPECT_FALSE(j["passed"].get<bool>()) << j.dump(1);
  EXPECT_FALSE(j["completed"].get<bool>());
  bool rolled_back = false;
  for (const auto& e : j["events"]) {
    if (e["criterion"] != "rollback") continue;
    rolled_back = true;
    EXPECT_GT(e["t"].get<double>(), 6.0);
    EXPECT_GE(e["y"].get<double>(), 100.0);
    EXPECT_LE(e["y"].get<double>(), 140.0);
  }
  EXPECT_TRUE(rolled_back) << j.dump(1);
  EXPECT_LE(j["score"].get<double>(), 70.0);
}

TEST(ExerciseSession, AReplayOfTheRecordingScoresTheSame) {
  // As the app does it: the exercise file's text goes into the recording header; the replay
  // rebuilds the exercise from it and must reach the same score and events.
  const fs::path file = fs::path(CABSIM_SOURCE_DIR) / "content/exercises/slope_start.toml";
  const fs::path rec_file = fs::temp_directory_path() / "cabsim_exercise_test.cbrec";
  const fs::path csv = fs::temp_directory_path() / "cabsim_exercise_replay_inputs.csv";
  {
    std::ofstream f(csv);
    f << "t,steer,throttle,brake,clutch,gear,handbrake\n0,0,0.5,0,0,1,0\n6,0,0,0,0,0,0\n";
  }
  nlohmann::json recorded;
  {
    const TomlDocument doc = read_toml_file(file);
    const ExerciseDef def = load_exercise_def(doc);
    SessionOptions o;
    o.scenario_file = def.scenario_file;
    o.duration_s = 15.0;
    o.fast = true;
    o.quiet = true;
    o.inputs_csv = csv;
    o.record_file = rec_file;
    Session s(o);
    auto& ex = s.manager().add_component<ExerciseComponent>(
        def, s.signals(), [&s](const std::string& n, double v) { s.request_set(n, v); }, [&s] { s.request_stop(); });
    s.annotate_recording("exercise", document_json(doc));
    s.run();
    recorded = ex.result_json();
  }
  const Recording rec = read_recording(rec_file);
  ASSERT_TRUE(rec.header.contains("exercise"));
  SessionOptions o;
  o.fast = true;
  o.quiet = true;
  Session replay(rec, o);
  auto& ex = replay.manager().add_component<ExerciseComponent>(
      load_exercise_from_json(rec.header["exercise"]), replay.signals(),
      [&replay](const std::string& n, double v) { replay.request_set(n, v); });
  replay.run();
  EXPECT_FALSE(recorded["events"].empty()) << recorded.dump(1);
  EXPECT_EQ(ex.result_json().dump(), recorded.dump());
}

TEST(ExerciseSession, BrakeToLinePassesWithAScriptedDriver) {
  // Throttle 0.6 in first gear, then brake 0.4 from t = 10.45 s: it stops at x = 56 m or so, in
  // the box (x 52..60) before the line, without harsh braking.
  const fs::path csv = fs::temp_directory_path() / "cabsim_exercise_brake.csv";
  {
    std::ofstream f(csv);
    f << "t,steer,throttle,brake,clutch,gear,handbrake\n"
      << "0,0,0.6,0,0,1,0\n10.45,0,0,0.4,0,1,0\n";
  }
  const ExerciseDef def = load_exercise_file(fs::path(CABSIM_SOURCE_DIR) / "content/exercises/brake_to_line.toml");
  SessionOptions o;
  o.scenario_file = def.scenario_file;
  o.fast = true;
  o.quiet = true;
  o.inputs_csv = csv;
  Session s(o);
  std::ostringstream out;
  auto& ex = s.manager().add_component<ExerciseComponent>(
      def, s.signals(), [&s](const std::string& n, double v) { s.request_set(n, v); }, [&s] { s.request_stop(); },
      &out);
  const nlohmann::json summary = s.run();
  std::cout << out.str() << "final pose " << summary["final_pose"].dump() << "\n";
  EXPECT_TRUE(ex.passed()) << out.str() << ex.result_json().dump(1);
  EXPECT_TRUE(ex.scoring_events().empty()) << ex.result_json().dump(1);
  EXPECT_NE(out.str().find("Stopped in the box."), std::string::npos);
}

namespace {
// The exercise's scenario, as fast as it goes, quietly.
SessionOptions fast_session(const ExerciseDef& def, double duration_s) {
  SessionOptions o;
  o.scenario_file = def.scenario_file;
  o.duration_s = duration_s;
  o.fast = true;
  o.quiet = true;
  return o;
}
}  // namespace

TEST(ExerciseReport, HtmlHasTheScorePenaltiesMapAndPlots) {
  // The virtual driver fails brake_to_line (it never brakes): the report shows why.
  const ExerciseDef def = load_exercise_file(fs::path(CABSIM_SOURCE_DIR) / "content/exercises/brake_to_line.toml");
  Session s(fast_session(def, 20.0));
  auto& ex = s.manager().add_component<ExerciseComponent>(def, s.signals(), SetSignalFn{});
  auto& track = s.manager().add_component<TrackRecorder>(s.signals(), 10);
  s.run();
  EXPECT_EQ(track.samples().size(), 200u);
  const std::string html = exercise_report_html(ex.result_json(), track.samples(), s.scenario().title);
  const fs::path out = fs::temp_directory_path() / "cabsim_exercise_report.html";
  std::ofstream(out) << html;
  std::cout << "report: " << out.string() << " (" << html.size() << " bytes)\n";
  EXPECT_NE(html.find("<h1>Brake to the line</h1>"), std::string::npos);
  EXPECT_NE(html.find("not passed"), std::string::npos);
  EXPECT_NE(html.find("<td>crossed the line</td>"), std::string::npos);
  EXPECT_EQ(std::count(html.begin(), html.end(), '\n') > 100, true);
  std::size_t svgs = 0;
  for (std::size_t p = html.find("<svg"); p != std::string::npos; p = html.find("<svg", p + 1)) ++svgs;
  EXPECT_EQ(svgs, 4u) << "a map and three plots";
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("http://", 0) , html.find("http://www.w3.org/2000/svg")) << "no external resources";
}

TEST(ExerciseReport, MapShowsTheObjectsWhereTheyEndedAndWhereHitOnesStood) {
  // The slalom's six cones, read from a real session's signals after the run.
  const ExerciseDef def = load_exercise_file(fs::path(CABSIM_SOURCE_DIR) / "content/exercises/slalom.toml");
  Session s(fast_session(def, 2.0));
  s.run();
  const nlohmann::json objects = report_objects(s.scenario().objects, s.signals());
  ASSERT_EQ(objects.size(), 6u);
  for (std::size_t i = 0; i < objects.size(); ++i) {
    EXPECT_EQ(objects[i]["kind"], "cone");
    EXPECT_EQ(objects[i]["name"], s.scenario().objects[i].name);
    EXPECT_NEAR(objects[i]["end_x"].get<double>(), s.scenario().objects[i].x_m, 0.05) << "untouched: where it stood";
    EXPECT_FALSE(objects[i]["hit"].get<bool>());
  }
  std::string html = exercise_report_html({{"title", "Slalom"}}, {}, "t", objects);
  std::size_t groups = 0;
  for (std::size_t p = html.find("<g class='object"); p != std::string::npos; p = html.find("<g class='object", p + 1)) ++groups;
  EXPECT_EQ(groups, 6u);
  EXPECT_EQ(html.find("stroke-dasharray"), std::string::npos) << "none moved";

  nlohmann::json knocked = objects;  // one knocked 2 m aside by the vehicle
  knocked[2]["end_x"] = knocked[2]["x"].get<double>() + 2.0;
  knocked[2]["hit"] = true;
  html = exercise_report_html({{"title", "Slalom"}}, {}, "t", knocked);
  EXPECT_NE(html.find("<g class='object hit'><title>" + objects[2]["name"].get<std::string>() + " (hit)</title>"),
            std::string::npos);
  EXPECT_NE(html.find("stroke-dasharray"), std::string::npos) << "the moved cone's old place is outlined";
}

TEST(ExerciseReport, TheTraineeIsNamedAtTheTopEscaped) {
  const std::string html =
      exercise_report_html({{"title", "Slalom"}}, {}, "t", nlohmann::json::array(), "Pte. Jan Novák <b>&'\"");
  const std::size_t at = html.find("<p class='trainee'>Trainee: <b>Pte. Jan Novák &lt;b&gt;&amp;&#39;&quot;</b></p>");
  ASSERT_NE(at, std::string::npos) << html.substr(0, 800);
  EXPECT_LT(at, html.find("Scenario:")) << "at the top, under the title";
  EXPECT_GT(at, html.find("<h1>Slalom</h1>"));
  EXPECT_EQ(exercise_report_html({{"title", "Slalom"}}, {}, "t").find("Trainee"), std::string::npos)
      << "no trainee named: no line for one";
}

// The cab functions read the classroom's other cabs from their signals (peer/ID/*): this cab
// at the origin heading east, 4 m long; "lead" 20 m ahead, 6 m long; "tail" 10 m behind. A cab
// not in the world (never seen, or gone) is infinitely far and nothing is ahead of it.
TEST(ExerciseCondition, CabFunctionsMeasureTheOtherCabs) {
  SignalTable t;
  t.add_real("vehicle/x", "m");
  t.add_real("vehicle/y", "m");
  t.add_real("vehicle/yaw", "rad");
  t.add("classroom/own_length_m", {.unit = "m", .initial = 4.0});
  RemoteVehicles remotes;
  auto cab = [&](const std::string& id, double x, double y, double yaw, double length, bool in_world) {
    const std::string p = "peer/" + id + "/";
    t.add(p + "x", {.unit = "m", .initial = x});
    t.add(p + "y", {.unit = "m", .initial = y});
    t.add(p + "yaw", {.unit = "rad", .initial = yaw});
    t.add(p + "length_m", {.unit = "m", .initial = length});
    t.add(p + "in_world", {.unit = "bool", .kind = SignalKind::boolean, .initial = in_world ? 1.0 : 0.0});
    remotes.add({"peer/" + id, "truck_6x6", 6, true});
  };
  cab("lead", 20.0, 0.0, 0.0, 6.0, true);
  cab("tail", -10.0, 0.0, 0.0, 4.0, true);
  cab("gone", 5.0, 0.0, 0.0, 4.0, false);
  auto value = [&](const std::string& text) {
    Condition c = parse_condition(text, "c.toml", {1, 1}, {});
    bind_condition(c, t);
    return eval_condition(c, EvalEnv{&t, 0.0, nullptr, nullptr, nullptr, &remotes});
  };
  EXPECT_DOUBLE_EQ(value("distance_to(\"lead\")"), 20.0);
  EXPECT_DOUBLE_EQ(value("gap_to(\"lead\")"), 15.0) << "20 m less half of 4 m and of 6 m";
  EXPECT_DOUBLE_EQ(value("gap_to(\"ahead\")"), 15.0) << "the gone cab at 5 m is not in the world";
  EXPECT_DOUBLE_EQ(value("gap_to(\"tail\")"), 6.0);
  EXPECT_EQ(value("ahead_of(\"tail\")"), 1.0);
  EXPECT_EQ(value("ahead_of(\"lead\")"), 0.0);
  EXPECT_EQ(value("distance_to(\"gone\") > 1000000"), 1.0);
  EXPECT_EQ(value("distance_to(\"nobody\") > 1000000"), 1.0) << "a cab that never joined";
  EXPECT_EQ(value("ahead_of(\"nobody\")"), 0.0);
  try {
    parse_condition("gap_to(\"a b\") < 3", "c.toml", {4, 8}, {});
    FAIL() << "a cab id with a space was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("c.toml:4:15: condition \"gap_to(\"a b\") < 3\": gap_to(\"id\"): a cab id is 1 to 32 letters"), std::string::npos)
        << e.what();
  }
}

TEST(ExerciseScoring, TheConvoyExerciseLoads) {
  const ExerciseDef def = load_exercise_file(fs::path(CABSIM_SOURCE_DIR) / "content/exercises/convoy.toml");
  EXPECT_EQ(def.title, "Convoy on the road loop");
  EXPECT_EQ(def.criteria.size(), 5u);
}
