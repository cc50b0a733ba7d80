#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "sim/core/config.hpp"

using namespace cabsim;

namespace {
std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no error>";
}

TomlDocument doc(const std::string& text) { return parse_toml_text(text, "test.toml"); }
}  // namespace

TEST(Config, SyntaxErrorNamesFileLineAndColumn) {
  const std::string m = message_of([] { doc("a = 1\nb = [1, 2\nc = 3\n"); });
  EXPECT_EQ(m.rfind("test.toml:", 0), 0u) << m;
  EXPECT_NE(m.find("test.toml:3:1: "), std::string::npos) << m;
}

TEST(Config, MissingFileIsAnError) {
  const std::string m = message_of([] { read_toml_file("/nonexistent/vehicle.toml"); });
  EXPECT_NE(m.find("/nonexistent/vehicle.toml"), std::string::npos) << m;
  EXPECT_NE(m.find("cannot open"), std::string::npos) << m;
}

TEST(Config, UnknownKeySuggestsNearest) {
  auto d = doc("mass_kg = 1000\nwheelbas_m = 2.8\n");
  ConfigTable t = ConfigTable::root(d);
  t.real("mass_kg", Range::positive());
  t.real("wheelbase_m", Range::positive(), 3.0);
  const std::string m = message_of([&] { t.finish(); });
  EXPECT_EQ(m, "test.toml:2:14: unknown key 'wheelbas_m' (did you mean 'wheelbase_m'?)");
}

TEST(Config, WrongTypeSaysWhatWasExpected) {
  auto d = doc("[engine]\nidle_rpm = \"fast\"\n");
  ConfigTable e = ConfigTable::root(d).table("engine");
  const std::string m = message_of([&] { e.real("idle_rpm", Range::positive()); });
  EXPECT_NE(m.find("test.toml:2:"), std::string::npos) << m;
  EXPECT_NE(m.find("'engine.idle_rpm'"), std::string::npos) << m;
  EXPECT_NE(m.find("expected a number, found a string"), std::string::npos) << m;
}

TEST(Config, OutOfRangeSaysTheRange) {
  auto d = doc("mass_kg = -5\nratio = 0\n");
  ConfigTable t = ConfigTable::root(d);
  std::string m = message_of([&] { t.real("mass_kg", Range::positive()); });
  EXPECT_NE(m.find("out of range; allowed range > 0"), std::string::npos) << m;
  m = message_of([&] { t.real("ratio", Range::positive()); });
  EXPECT_NE(m.find("allowed range > 0"), std::string::npos) << m;
  auto d2 = doc("x = nan\n");
  m = message_of([&] { ConfigTable::root(d2).real("x", Range::between(0, 1)); });
  EXPECT_NE(m.find("finite"), std::string::npos) << m;
}

TEST(Config, MissingKeyIsNamed) {
  auto d = doc("[a]\nb = 1\n");
  const std::string m = message_of([&] { ConfigTable::root(d).table("a").real("c", Range{}); });
  EXPECT_NE(m.find("missing key 'a.c'"), std::string::npos) << m;
}

TEST(Config, ChoiceListsTheOptions) {
  auto d = doc("kind = \"automatc\"\n");
  const std::string m =
      message_of([&] { ConfigTable::root(d).choice("kind", {"manual", "automatic"}); });
  EXPECT_NE(m.find("not one of: manual, automatic (did you mean 'automatic'?)"), std::string::npos) << m;
}

TEST(Config, ArraysAndPathsRelativeToTheFile) {
  auto d = parse_toml_text("p = [1, 2.5, 3]\ntyre = \"tyres/a.tir\"\n", "/x/vehicles/truck.toml");
  ConfigTable t = ConfigTable::root(d);
  auto v = t.vec3("p");
  EXPECT_EQ(v[1], 2.5);
  EXPECT_EQ(t.path("tyre"), std::filesystem::path("/x/vehicles/tyres/a.tir"));
  EXPECT_THROW(t.reals("p", Range{}, 4, 4), InputError);
  t.finish();
}

TEST(Config, ArrayOfTablesEachReportsItsOwnUnknownKeys) {
  auto d = doc("[[axle]]\ntrack_m = 1.6\n[[axle]]\ntrak_m = 1.6\n");
  auto axles = ConfigTable::root(d).tables("axle");
  ASSERT_EQ(axles.size(), 2u);
  axles[0].real("track_m", Range::positive());
  axles[0].finish();
  axles[1].real("track_m", Range::positive(), 1.5);
  const std::string m = message_of([&] { axles[1].finish(); });
  EXPECT_NE(m.find("unknown key 'axle[1].trak_m' (did you mean 'axle[1].track_m'?)"), std::string::npos) << m;
}
