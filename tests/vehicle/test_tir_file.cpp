// TeimOrbit .tir reader: the five real files of tests/data/tyres, and the syntax it refuses.
#include <gtest/gtest.h>

#include <string>

#include "sim/core/error.hpp"
#include "sim/vehicle/tir_file.hpp"
#include "tests/support/test_support.hpp"

using cabsim::test::error_of;

using cabsim::InputError;
using cabsim::Range;
using cabsim::vehicle::TirFile;

namespace {

const std::string kTyres = std::string(CABSIM_SAMPLE_DATA) + "/tyres/";

}  // namespace

TEST(TirFile, ReadsRealPac2002FileWithCrlfTabsAndComments) {
  const TirFile tir = TirFile::read(kTyres + "HMMWV_Pac02Tire.tir");
  // CRLF endings, '!' and '$' comment lines, a tab before the '$' comment of VERTICAL_STIFFNESS.
  EXPECT_EQ(tir.string("MODEL", "PROPERTY_FILE_FORMAT"), "PAC2002");
  EXPECT_DOUBLE_EQ(tir.number("VERTICAL", "VERTICAL_STIFFNESS", Range::positive()), 1e6);
  EXPECT_DOUBLE_EQ(tir.number("DIMENSION", "UNLOADED_RADIUS", Range::positive()), 0.4699);
  EXPECT_DOUBLE_EQ(tir.number("LONGITUDINAL_COEFFICIENTS", "PEX4", Range{}), 2.6509e-006);
  EXPECT_FALSE(tir.has("MODEL", "FITTYP"));
  // Line numbers are the file's: UNLOADED_RADIUS is on line 28 of the file.
  EXPECT_EQ(tir.find("DIMENSION", "UNLOADED_RADIUS")->line, 28);
  // Lookups are case-insensitive.
  EXPECT_TRUE(tir.has("dimension", "unloaded_radius"));
}

TEST(TirFile, ReadsTablesAndQuotedStringsOfTheTruckFile) {
  const TirFile tir = TirFile::read(kTyres + "335_65R22_5_G275MSA_40psi.tir");
  EXPECT_EQ(tir.string("MODEL", "PROPERTY_FILE_FORMAT"), "MF_05");
  EXPECT_EQ(tir.string("GOODYEAR", "TEST_NUMBER"), "");  // ''
  EXPECT_EQ(tir.integer("MODEL", "FITTYP", 0, 100), 5);
  const auto* shape = tir.section("SHAPE");
  ASSERT_NE(shape, nullptr);
  ASSERT_EQ(shape->rows.size(), 10u);
  EXPECT_DOUBLE_EQ(shape->rows[9].values[0], 0.90);
  const auto* curve = tir.section("DEFLECTION_LOAD_CURVE");
  ASSERT_NE(curve, nullptr);
  ASSERT_EQ(curve->rows.size(), 3u);
  EXPECT_DOUBLE_EQ(curve->rows[2].values[1], 40051.666);
  EXPECT_DOUBLE_EQ(tir.number("LATERAL_COEFFICIENTS", "PDY1", Range{}), -7.0977e-001);
}

TEST(TirFile, ReadsAllFiveRealFiles) {
  for (const char* name : {"MagicFormula52_Parameters.tir", "MagicFormula61_Parameters.tir",
                           "MagicFormula62_Parameters.tir", "HMMWV_Pac02Tire.tir", "335_65R22_5_G275MSA_40psi.tir"}) {
    SCOPED_TRACE(name);
    const TirFile tir = TirFile::read(kTyres + name);
    EXPECT_GT(tir.sections().size(), 10u);
    EXPECT_GT(tir.number("VERTICAL", "FNOMIN", Range::positive()), 1000.0);
  }
  EXPECT_EQ(TirFile::read(kTyres + "MagicFormula62_Parameters.tir").integer("MODEL", "FITTYP", 0, 100), 62);
}

TEST(TirFile, TypedLookupsNameKeyLineAndRange) {
  const TirFile tir = TirFile::parse(
      "[MODEL]\n"
      "FITTYP = 61 $ version\n"
      "NAME = 'abc'  ! comment\n"
      "[DIMENSION]\n"
      "UNLOADED_RADIUS = 0\n"
      "WIDTH = wide\n"
      "ASPECT = nan\n",
      "t.tir");
  EXPECT_EQ(tir.string("MODEL", "NAME"), "abc");
  auto e = error_of([&] { tir.number("DIMENSION", "UNLOADED_RADIUS", Range::positive()); });
  EXPECT_EQ(e.file(), "t.tir");
  EXPECT_EQ(e.line(), 5);
  EXPECT_NE(e.what_only().find("UNLOADED_RADIUS"), std::string::npos);
  EXPECT_NE(e.what_only().find("> 0"), std::string::npos) << e.what();

  e = error_of([&] { tir.number("DIMENSION", "WIDTH", Range::positive()); });
  EXPECT_EQ(e.line(), 6);
  EXPECT_NE(e.what_only().find("not a number"), std::string::npos) << e.what();

  e = error_of([&] { tir.number("DIMENSION", "ASPECT", Range{}); });
  EXPECT_EQ(e.line(), 7);
  EXPECT_NE(e.what_only().find("not finite"), std::string::npos) << e.what();

  // Missing key: positioned at its section's header.
  e = error_of([&] { tir.number("DIMENSION", "RIM_RADIUS", Range::positive()); });
  EXPECT_EQ(e.line(), 4);
  EXPECT_NE(e.what_only().find("missing"), std::string::npos);
  // Missing section: at the end of the file.
  e = error_of([&] { tir.number("VERTICAL", "FNOMIN", Range::positive()); });
  EXPECT_EQ(e.line(), 7);
  EXPECT_NE(e.what_only().find("[VERTICAL]"), std::string::npos);

  e = error_of([&] { tir.integer("MODEL", "FITTYP", 0, 10); });
  EXPECT_EQ(e.line(), 2);
  EXPECT_DOUBLE_EQ(tir.number("DIMENSION", "RIM_RADIUS", Range::positive(), 0.2), 0.2);
}

TEST(TirFile, RefusesBrokenSyntaxWithLineAndColumn) {
  struct Case {
    const char* text;
    int line;
    const char* words;
  };
  const Case cases[] = {
      {"[MODEL\nFITTYP = 6\n", 1, "closing ']'"},
      {"FITTYP = 6\n", 1, "before the first [SECTION]"},
      {"[MODEL]\nFITTYP =\n", 2, "no value"},
      {"[MODEL]\nNAME = 'abc\n", 2, "unterminated string"},
      {"[MODEL]\nFITTYP = 6 7\n", 2, "unexpected text"},
      {"[MODEL]\nFITTYP = 6\nFITTYP = 61\n", 3, "given twice"},
      {"[MODEL]\nPDX 1 = 1\n", 2, "invalid key name"},
      {"[SHAPE]\n1.0 abc\n", 2, "row of numbers"},
      {"[A]\n[A]\n", 2, "appears twice"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.text);
    const InputError e = error_of([&] { TirFile::parse(c.text, "bad.tir"); });
    EXPECT_EQ(e.file(), "bad.tir");
    EXPECT_EQ(e.line(), c.line);
    EXPECT_GT(e.column(), 0);
    EXPECT_NE(e.what_only().find(c.words), std::string::npos) << e.what();
  }
}

// Found by fuzz_tir: text after a value, a section's name and a bad table cell reached the message
// raw, terminal escapes and all.
TEST(TirFile, FileTextInMessagesIsEscaped) {
  const char* cases[] = {"[MODEL]\nFITTYP = 6 \x1b[31mred\n", "[MO\x1b[2JDEL]\nFITTYP = 6\n", "[SHAPE]\n1.0 \x1b[0m\n",
                         "[A\nB]\n"};
  for (const char* text : cases) {
    SCOPED_TRACE(text);
    const InputError e = error_of([&] { TirFile::parse(text, "bad.tir"); });
    const std::string what = e.what();
    EXPECT_EQ(what.find('\x1b'), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(TirFile, UnknownKeySuggestsNearest) {
  const TirFile tir = TirFile::parse("[LONGITUDINAL_COEFFICIENTS]\nPCX1 = 1.5\nPDXl = 1.1\n", "k.tir");
  const InputError e = error_of([&] { tir.check_known_keys("LONGITUDINAL_COEFFICIENTS", {"PCX1", "PDX1", "PDX2"}); });
  EXPECT_EQ(e.line(), 3);
  EXPECT_NE(e.what_only().find("PDXL"), std::string::npos) << e.what();
  EXPECT_NE(e.what_only().find("did you mean 'PDX1'?"), std::string::npos) << e.what();
}

TEST(TirFile, MissingFileIsAnInputError) {
  const InputError e = error_of([&] { TirFile::read(kTyres + "no_such.tir"); });
  EXPECT_NE(e.what_only().find("cannot open"), std::string::npos);
}
