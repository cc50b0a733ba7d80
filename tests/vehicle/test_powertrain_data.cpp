// Loaders of the real HMMWV Chrono powertrain JSON files in tests/data/vehicles.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "sim/core/error.hpp"
#include "sim/vehicle/powertrain_data.hpp"
#include "tests/support/test_support.hpp"

using cabsim::test::error_of;

using cabsim::InputError;
using namespace cabsim::vehicle;

namespace {

const std::string kVehicles = std::string(CABSIM_SAMPLE_DATA) + "/vehicles/";

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The real file with the first occurrence of `from` replaced by `to`.
std::string edited(const std::string& file, const std::string& from, const std::string& to) {
  std::string text = slurp(kVehicles + file);
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

int line_of(const std::string& file, const std::string& what) {
  const std::string text = slurp(kVehicles + file);
  const std::size_t at = text.find(what);
  int line = 1;
  for (std::size_t i = 0; i < at; ++i) line += text[i] == '\n';
  return line;
}

}  // namespace

TEST(PowertrainData, CurveInterpolatesAndHoldsItsEnds) {
  Curve c{{0.0, 1.0, 3.0}, {10.0, 20.0, 0.0}};
  EXPECT_DOUBLE_EQ(c(-5.0), 10.0);
  EXPECT_DOUBLE_EQ(c(0.5), 15.0);
  EXPECT_DOUBLE_EQ(c(2.0), 10.0);
  EXPECT_DOUBLE_EQ(c(9.0), 0.0);
}

TEST(PowertrainData, EngineSimpleMap) {
  const EngineData e = load_engine_json(kVehicles + "HMMWV_EngineSimpleMap.json");
  EXPECT_EQ(e.model, EngineData::Model::simple_map);
  EXPECT_EQ(e.name, "HMMWV Simple Map Engine");
  EXPECT_DOUBLE_EQ(e.max_speed_rpm, 2600.0);
  ASSERT_EQ(e.full_throttle_nm.x.size(), 20u);
  EXPECT_DOUBLE_EQ(e.full_throttle_nm(1600.0), 793.0);  // the map's peak
  EXPECT_DOUBLE_EQ(e.full_throttle_nm(1650.0), 790.5);  // halfway between 793 and 788
  EXPECT_DOUBLE_EQ(e.zero_throttle_nm(2000.0), -70.0);  // engine braking
  EXPECT_DOUBLE_EQ(e.torque_nm(2000.0, 1.0), 728.0);
  EXPECT_DOUBLE_EQ(e.torque_nm(2000.0, 0.0), -70.0);
  EXPECT_DOUBLE_EQ(e.torque_nm(2000.0, 0.5), 0.5 * (728.0 - 70.0));
  EXPECT_DOUBLE_EQ(e.torque_nm(2000.0, 2.0), 728.0);  // throttle clamped
}

TEST(PowertrainData, EngineShafts) {
  const EngineData e = load_engine_json(kVehicles + "HMMWV_EngineShafts.json");
  EXPECT_EQ(e.model, EngineData::Model::shafts);
  EXPECT_DOUBLE_EQ(e.motor_block_inertia, 10.5);
  EXPECT_DOUBLE_EQ(e.motorshaft_inertia, 1.1);
  EXPECT_DOUBLE_EQ(e.max_speed_rpm, 2700.0);
  // Chrono's EngineShafts adds the losses to throttle * torque map.
  EXPECT_DOUBLE_EQ(e.torque_nm(1000.0, 1.0), 579.0 - 50.0);
  EXPECT_DOUBLE_EQ(e.torque_nm(1000.0, 0.0), -50.0);
}

TEST(PowertrainData, TransmissionSimpleMap) {
  const TransmissionData t = load_transmission_json(kVehicles + "HMMWV_AutomaticTransmissionSimpleMap.json");
  EXPECT_EQ(t.model, TransmissionData::Model::simple_map);
  ASSERT_EQ(t.forward_ratios.size(), 6u);
  EXPECT_DOUBLE_EQ(t.forward_ratios[0], 0.1708);
  EXPECT_DOUBLE_EQ(t.forward_ratios[5], 1.5361);
  EXPECT_DOUBLE_EQ(t.reverse_ratio, -0.151);
  ASSERT_EQ(t.shift_points.size(), 6u);
  EXPECT_DOUBLE_EQ(t.shift_points[0].downshift_rpm, 1000.0);
  EXPECT_DOUBLE_EQ(t.shift_points[5].upshift_rpm, 2700.0);
  EXPECT_FALSE(t.torque_converter.has_value());
}

TEST(PowertrainData, TransmissionShaftsWithTorqueConverter) {
  const TransmissionData t = load_transmission_json(kVehicles + "HMMWV_AutomaticTransmissionShafts.json");
  EXPECT_EQ(t.model, TransmissionData::Model::shafts);
  ASSERT_EQ(t.forward_ratios.size(), 3u);
  EXPECT_DOUBLE_EQ(t.forward_ratios[2], 0.8);
  EXPECT_DOUBLE_EQ(t.reverse_ratio, -0.1);
  EXPECT_DOUBLE_EQ(t.shift_latency_s, 1.0);
  ASSERT_EQ(t.shift_points.size(), 3u);
  EXPECT_DOUBLE_EQ(t.shift_points[1].upshift_rpm, 2500.0);
  EXPECT_DOUBLE_EQ(t.shift_points[1].downshift_rpm, 1200.0);
  EXPECT_DOUBLE_EQ(t.transmission_block_inertia, 10.5);
  EXPECT_DOUBLE_EQ(t.driveshaft_inertia, 0.5);
  ASSERT_TRUE(t.torque_converter.has_value());
  EXPECT_DOUBLE_EQ(t.torque_converter->capacity_factor(0.0), 15.0);
  EXPECT_DOUBLE_EQ(t.torque_converter->capacity_factor(0.95), 26.5);
  EXPECT_DOUBLE_EQ(t.torque_converter->torque_ratio(0.0), 2.0);  // stall multiplication
  EXPECT_DOUBLE_EQ(t.torque_converter->torque_ratio(1.0), 1.0);
}

TEST(PowertrainDataErrors, SyntaxErrorHasLine) {
  const std::string file = "HMMWV_EngineSimpleMap.json";
  const std::string text = edited(file, "[ 900, 490 ],", "[ 900, 490 ]");  // a comma missing
  const auto e = error_of([&] { parse_engine_json(text, file); });
  EXPECT_EQ(e.file(), file);
  EXPECT_EQ(e.line(), line_of(file, "[ 1000, 579 ]"));
  EXPECT_NE(e.what_only().find("invalid JSON"), std::string::npos) << e.what();
  // A truncated file.
  const std::string full = slurp(kVehicles + file);
  const auto e2 = error_of([&] { parse_engine_json(full.substr(0, full.size() / 2), file); });
  EXPECT_NE(e2.what_only().find("invalid JSON"), std::string::npos) << e2.what();
  EXPECT_GT(e2.line(), 10);
}

TEST(PowertrainDataErrors, MissingKeyUnknownKeyWrongTemplate) {
  const std::string file = "HMMWV_EngineSimpleMap.json";
  auto e = error_of([&] { parse_engine_json(edited(file, "\"Map Zero Throttle\"", "\"Map Zero Throtle\""), file); });
  EXPECT_NE(e.what_only().find("Map Zero Throtle"), std::string::npos) << e.what();
  EXPECT_NE(e.what_only().find("did you mean \"Map Zero Throttle\""), std::string::npos) << e.what();
  EXPECT_EQ(e.line(), line_of(file, "\"Map Zero Throttle\""));

  e = error_of([&] { parse_engine_json(edited(file, "\"EngineSimpleMap\"", "\"EngineTurbo\""), file); });
  EXPECT_NE(e.what_only().find("EngineTurbo"), std::string::npos) << e.what();
  EXPECT_EQ(e.line(), line_of(file, "\"Template\""));

  e = error_of([&] { parse_engine_json(edited(file, "\"Engine\"", "\"Tire\""), file); });
  EXPECT_NE(e.what_only().find("\"Type\""), std::string::npos) << e.what();
}

TEST(PowertrainDataErrors, NonPhysicalValues) {
  const std::string eng = "HMMWV_EngineSimpleMap.json";
  // A map out of order.
  auto e = error_of([&] { parse_engine_json(edited(eng, "[ 1100, 650 ]", "[ 900, 650 ]"), eng); });
  EXPECT_NE(e.what_only().find("sorted"), std::string::npos) << e.what();
  EXPECT_EQ(e.line(), line_of(eng, "[ 1100, 650 ]"));
  // A string where a number belongs.
  e = error_of([&] { parse_engine_json(edited(eng, "2600", "\"fast\""), eng); });
  EXPECT_NE(e.what_only().find("Maximal Engine Speed RPM"), std::string::npos) << e.what();
  EXPECT_NE(e.what_only().find("must be a number"), std::string::npos) << e.what();

  const std::string tr = "HMMWV_AutomaticTransmissionShafts.json";
  e = error_of([&] { parse_transmission_json(edited(tr, "\"Reverse Gear Ratio\": -0.1", "\"Reverse Gear Ratio\": 0.1"), tr); });
  EXPECT_NE(e.what_only().find("Reverse Gear Ratio"), std::string::npos) << e.what();
  EXPECT_NE(e.what_only().find("[-100, 0]"), std::string::npos) << e.what();
  EXPECT_EQ(e.line(), line_of(tr, "\"Reverse Gear Ratio\""));

  e = error_of([&] { parse_transmission_json(edited(tr, "[ 0.2, 0.4, 0.8 ]", "[ 0.2, 0.1, 0.8 ]"), tr); });
  EXPECT_NE(e.what_only().find("Forward Gear Ratios"), std::string::npos) << e.what();

  e = error_of([&] { parse_transmission_json(edited(tr, "[ 0.90, 18.00 ]", "[ 0.90, -18.00 ]"), tr); });
  EXPECT_NE(e.what_only().find("Capacity Factor Map"), std::string::npos) << e.what();
  EXPECT_EQ(e.line(), line_of(tr, "[ 0.90, 18.00 ]"));

  e = error_of([&] { parse_transmission_json(edited(tr, "\"Upshift RPM\": 2500", "\"Upshift RPM\": 1000"), tr); });
  EXPECT_NE(e.what_only().find("Upshift RPM"), std::string::npos) << e.what();

  const std::string sm = "HMMWV_AutomaticTransmissionSimpleMap.json";
  e = error_of([&] { parse_transmission_json(edited(sm, "[ 1000, 2700 ]", "[ 1000 ]"), sm); });
  EXPECT_NE(e.what_only().find("[down, up]"), std::string::npos) << e.what();
  EXPECT_EQ(e.line(), line_of(sm, "[ 1000, 2700 ]"));
}

TEST(PowertrainDataErrors, MissingFile) {
  const auto e = error_of([&] { load_engine_json(kVehicles + "nope.json"); });
  EXPECT_NE(e.what_only().find("cannot open"), std::string::npos);
}
