#include <gtest/gtest.h>

#include <cmath>

#include "sim/core/error.hpp"
#include "sim/core/signals.hpp"

using namespace cabsim;

TEST(SignalTable, OwnerWritesReaderSeesByResolvedId) {
  SignalTable t;
  Signal speed = t.add_real("vehicle/speed", "m/s");
  const SignalId id = t.resolve("vehicle/speed");
  speed.set(12.5);
  EXPECT_EQ(t.value(id), 12.5);
  EXPECT_EQ(t.info(id).unit, "m/s");
}

TEST(SignalTable, HandlesSurviveGrowth) {
  SignalTable t;
  Signal first = t.add_real("a/first", "m");
  for (int i = 0; i < 10000; ++i) t.add_real("bulk/s" + std::to_string(i), "");
  first.set(3.0);
  EXPECT_EQ(t.value(t.resolve("a/first")), 3.0);
}

TEST(SignalTable, ASecondDeclarationIsAnErrorNamingBothPlaces) {
  SignalTable t;
  t.add_real("vehicle/impact_impulse_ns", "N s");  // this line is the first owner
  const int first_line = __LINE__ - 1;
  try {
    t.add_real("vehicle/impact_impulse_ns", "N s");
    FAIL() << "a second owner was accepted";
  } catch (const std::logic_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'vehicle/impact_impulse_ns' declared twice"), std::string::npos) << what;
    EXPECT_NE(what.find("tests/core/test_signals.cpp:" + std::to_string(first_line + 3)), std::string::npos) << what;
    EXPECT_NE(what.find("already at tests/core/test_signals.cpp:" + std::to_string(first_line)), std::string::npos)
        << what;
  }
  EXPECT_EQ(t.size(), 1u);
}

TEST(SignalTable, AReleasedSignalIsReboundByItsRebuiltOwner) {
  SignalTable t;
  Signal before = t.add_real("engine/rpm", "rpm");
  const SignalId reader = t.resolve("engine/rpm");
  before.set(800);
  t.release(before);
  EXPECT_EQ(t.value(reader), 800) << "readers keep the last value while the owner is rebuilt";
  EXPECT_THROW(t.add("engine/rpm", SignalSpec{.kind = SignalKind::boolean}), std::logic_error);
  Signal after = t.add("engine/rpm", {.unit = "rpm", .initial = 650});
  EXPECT_EQ(after.id(), reader);
  EXPECT_EQ(t.value(reader), 650) << "the new declaration's initial value";
  after.set(900);
  EXPECT_EQ(t.value(reader), 900);
  EXPECT_EQ(t.size(), 1u);
  EXPECT_THROW(t.add_real("engine/rpm", "rpm"), std::logic_error) << "bound again: one owner";
}

TEST(SignalTable, AnUnknownNameNamesTheNearestDeclaredOnes) {
  SignalTable t;
  t.add_real("engine/oil_pressure_bar", "bar");
  t.add("engine/oil_pressure_low", {.unit = "bool", .kind = SignalKind::boolean});
  t.add_real("vehicle/speed", "m/s");
  try {
    t.resolve("engine/oil_presure_low");
    FAIL();
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("unknown signal 'engine/oil_presure_low'"), std::string::npos) << what;
    EXPECT_NE(what.find("did you mean 'engine/oil_pressure_low', 'engine/oil_pressure_bar'?"), std::string::npos) << what;
    EXPECT_EQ(what.find("vehicle/speed"), std::string::npos) << "not a plausible typo: " << what;
  }
}

TEST(SignalTable, NamesMustBeLowerSnakeCaseJoinedBySlash) {
  SignalTable t;
  EXPECT_THROW(t.add_real("Vehicle/Speed", ""), std::invalid_argument);
  EXPECT_THROW(t.add_real("vehicle//speed", ""), std::invalid_argument);
  EXPECT_THROW(t.add_real("/vehicle", ""), std::invalid_argument);
  EXPECT_THROW(t.add_real("vehicle speed", ""), std::invalid_argument);
  EXPECT_NO_THROW(t.add_real("wheel/3/slip_angle", "rad"));
}

TEST(SignalTable, UnknownNameSuggestsNearest) {
  SignalTable t;
  t.add_real("vehicle/speed", "m/s");
  t.add_real("engine/rpm", "rpm");
  try {
    t.resolve("vehicle/sped");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'vehicle/speed'"), std::string::npos) << e.what();
  }
}

TEST(SignalTable, OutsideWritesAreValidated) {
  SignalTable t;
  t.add_real("vehicle/speed", "m/s");
  t.add("surface/mud/mu_scale", SignalSpec{.access = SignalAccess::writable, .min = 0.0, .max = 2.0, .initial = 1.0});
  t.add("driveline/gear_request", SignalSpec{.kind = SignalKind::integer, .access = SignalAccess::writable, .min = -1, .max = 9});
  const SignalId speed = t.resolve("vehicle/speed");
  const SignalId mu = t.resolve("surface/mud/mu_scale");
  const SignalId gear = t.resolve("driveline/gear_request");
  EXPECT_NE(t.try_set(speed, 3.0), "");
  EXPECT_EQ(t.value(speed), 0.0);
  EXPECT_NE(t.try_set(mu, 5.0).find("out of range"), std::string::npos);
  EXPECT_NE(t.try_set(mu, std::nan("")), "");
  EXPECT_EQ(t.value(mu), 1.0) << "a refused write leaves the old value";
  EXPECT_EQ(t.try_set(mu, 0.4), "");
  EXPECT_EQ(t.value(mu), 0.4);
  EXPECT_NE(t.try_set(gear, 2.5), "");
  EXPECT_EQ(t.try_set(gear, 3), "");
}
