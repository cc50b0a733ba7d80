#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "sim/core/error.hpp"
#include "sim/session/scenario.hpp"
#include "sim/session/session.hpp"
#include "sim/vehicle/vehicle_def.hpp"

using namespace cabsim;
namespace fs = std::filesystem;

namespace {
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no error>";
}

const char* kScenario = R"(title = "t"
terrain = "t.toml"
vehicle = "v.toml"
[start]
x_m = 0.0
y_m = 0.0
)";

std::string shipped_vehicle() {
  std::ifstream in(fs::path(CABSIM_SOURCE_DIR) / "content/vehicles/light_utility_4x4.toml");
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}
}  // namespace

TEST(ScenarioErrors, UnknownKeyNamesTheNearest) {
  const std::string m = error_of([] {
    session::load_scenario_def(parse_toml_text("duraton_s = 5\n" + std::string(kScenario), "s.toml"));
  });
  EXPECT_EQ(m, "s.toml:1:13: unknown key 'duraton_s' (did you mean 'duration_s'?)");
}

TEST(ScenarioErrors, ClockThatIsNotAWholeMultipleIsRefusedWithItsLine) {
  const std::string m = error_of([] {
    session::load_scenario_def(parse_toml_text(std::string(kScenario) + "[clock]\ntick_s = 0.001\nexternal_step_s = 0.0125\n", "s.toml"));
  });
  EXPECT_NE(m.find("s.toml:9:"), std::string::npos) << m;
  EXPECT_NE(m.find("not a whole multiple"), std::string::npos) << m;
}

TEST(ScenarioErrors, MissingStartAndWrongTypes) {
  EXPECT_NE(error_of([] { session::load_scenario_def(parse_toml_text("title = \"t\"\nterrain = \"a\"\nvehicle = \"b\"\n", "s.toml")); })
                .find("missing key 'start'"),
            std::string::npos);
  const std::string m = error_of([] {
    session::load_scenario_def(parse_toml_text(replaced(kScenario, "x_m = 0.0", "x_m = \"west\""), "s.toml"));
  });
  EXPECT_NE(m.find("s.toml:5:7: 'start.x_m': expected a number, found a string"), std::string::npos) << m;
}

TEST(ScenarioErrors, MissingScenarioFile) {
  session::SessionOptions o;
  o.scenario_file = "/no/such/scenario.toml";
  const std::string m = error_of([&] { session::Session s(o); });
  EXPECT_NE(m.find("/no/such/scenario.toml"), std::string::npos) << m;
}

TEST(VehicleErrors, NonPhysicalValuesAreRefusedWithTheRange) {
  const std::string v = shipped_vehicle();
  std::string m = error_of([&] { vehicle::load_vehicle_def(parse_toml_text(replaced(v, "mass_kg = 2449.0", "mass_kg = -2449.0"), "v.toml")); });
  EXPECT_NE(m.find("'chassis.mass_kg': value -2449 is out of range; allowed range [50, 100000]"), std::string::npos) << m;
  m = error_of([&] { vehicle::load_vehicle_def(parse_toml_text(replaced(v, "final_drive_ratio = 2.73", "final_drive_ratio = 0"), "v.toml")); });
  EXPECT_NE(m.find("final_drive_ratio"), std::string::npos) << m;
  EXPECT_NE(m.find("allowed range (0, 30]"), std::string::npos) << m;
  m = error_of([&] { vehicle::load_vehicle_def(parse_toml_text(replaced(v, "track_m = 1.82", "track_m = nan"), "v.toml")); });
  EXPECT_NE(m.find("finite"), std::string::npos) << m;
  m = error_of([&] { vehicle::load_vehicle_def(parse_toml_text(replaced(v, "idle_rpm = 800.0", "idle_rmp = 800.0"), "v.toml")); });
  EXPECT_NE(m.find("idle_rpm"), std::string::npos) << m;
}
