// The log's columns: the standard ones (every signal declared with logged = true) and those
// --log-signals adds after them.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "sim/core/cli_support.hpp"
#include "sim/core/error.hpp"
#include "sim/session/csv_logger.hpp"
#include "sim/session/recording.hpp"
#include "sim/session/session.hpp"
#include "tests/session/session_fixtures.hpp"

using namespace cabsim;
using namespace cabsim::session;
namespace fs = std::filesystem;
using Names = std::vector<std::string>;

namespace {
fs::path temp(const std::string& name) { return fs::temp_directory_path() / ("cabsim_log_signals_test_" + name); }

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string first_line(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  return line;
}

// A table as a session with a classroom has it: its own signals, and two remote cabs' that are
// logged only when asked.
void declare_cab_signals(SignalTable& t) {
  t.add("vehicle/speed", {.unit = "m/s"});
  t.add("peer/cab2/x", {.unit = "m", .logged = false});
  t.add("engine/rpm", {.unit = "rpm"});
  t.add("peer/cab2/y", {.unit = "m", .logged = false});
  t.add("peer/cab10/x", {.unit = "m", .logged = false});
}

SessionOptions fast(double duration_s, const fs::path& log, const fs::path& record = {}) {
  return test::fast_options(duration_s, log, record);
}
}  // namespace

TEST(LogSignals, UnloggedSignalsAreNotStandardColumns) {
  SignalTable t;
  declare_cab_signals(t);
  EXPECT_EQ(CsvLogger::default_columns(t), (Names{"vehicle/speed", "engine/rpm"}));
}

TEST(LogSignals, MatchesAreAppendedInDeclarationOrderOnce) {
  SignalTable t;
  declare_cab_signals(t);
  Names columns = CsvLogger::default_columns(t);
  // `peer/*` spans the '/' of peer/cab2/x (no FNM_PATHNAME); the patterns' order is not the
  // columns' (declaration order is); vehicle/* is a standard column already, not a second time;
  // the switch is never a column; a pattern that matches nothing is returned.
  const Names unmatched =
      CsvLogger::add_matching_columns(t, {"peer/*/y", "traffic/*", "peer/*", "vehicle/*", "log/*"}, columns);
  EXPECT_EQ(columns, (Names{"vehicle/speed", "engine/rpm", "peer/cab2/x", "peer/cab2/y", "peer/cab10/x"}));
  EXPECT_EQ(unmatched, (Names{"traffic/*"}));
  // Asked again (a replay given the run's patterns over the recorded columns): nothing added.
  const Names again = CsvLogger::add_matching_columns(t, {"peer/cab?/x", "*/speed"}, columns);
  EXPECT_EQ(columns.size(), 5u);
  EXPECT_TRUE(again.empty());
  Names bracket{"vehicle/speed", "engine/rpm"};  // default_columns declares the switch: once a table
  CsvLogger::add_matching_columns(t, {"peer/cab[0-9]/x"}, bracket);
  EXPECT_EQ(bracket.back(), "peer/cab2/x");
  EXPECT_EQ(bracket.size(), 3u);
}

TEST(LogSignals, PatternListIsChecked) {
  EXPECT_EQ(parse_pattern_list("peer/*,traffic/*", "--log-signals"), (Names{"peer/*", "traffic/*"}));
  EXPECT_EQ(parse_pattern_list("vehicle/speed", "--log-signals"), (Names{"vehicle/speed"}));
  for (const std::string& bad : Names{"", "a,,b", "a,", ",a", std::string("a\x01", 2), "a\tb", "a\x7f"}) {
    try {
      parse_pattern_list(bad, "--log-signals");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("--log-signals"), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\x01'), std::string::npos) << "the control byte is echoed";
    }
  }
}

// In a session: a signal declared with logged = false is logged only when a pattern asks, after
// the standard columns, and a replay given no pattern logs the recorded columns, the same bytes.
TEST(LogSignals, SessionLogsTheMatchesAndItsReplayTheSame) {
  const auto add_hidden = [](Session& s) {
    s.signals().add("peer/cab2/x", {.unit = "m", .initial = 12.5, .logged = false});
  };
  {
    Session plain(fast(0.5, temp("plain.csv")));
    add_hidden(plain);
    plain.run();
  }
  const std::string plain_header = first_line(temp("plain.csv"));
  EXPECT_EQ(plain_header.find("peer/"), std::string::npos) << "a logged = false signal is not a standard column";

  SessionOptions o = fast(0.5, temp("asked.csv"), temp("asked.cbrec"));
  o.log_signal_patterns = {"peer/*", "vehicle/speed"};
  {
    Session asked(o);
    add_hidden(asked);
    asked.run();
    const Names columns = asked.recording_header()["log_columns"].get<Names>();
    EXPECT_EQ(columns.back(), "peer/cab2/x");
  }
  const std::string header = first_line(temp("asked.csv"));
  EXPECT_EQ(header, plain_header + ",peer/cab2/x") << "the match after the standard columns, vehicle/speed not twice";
  EXPECT_NE(slurp(temp("asked.csv")).find(",12.5\n"), std::string::npos) << "the match's value is logged";

  const Recording rec = read_recording(temp("asked.cbrec"));
  Session replay(rec, fast(0, temp("replay.csv")));
  add_hidden(replay);
  replay.run();
  EXPECT_TRUE(slurp(temp("asked.csv")) == slurp(temp("replay.csv"))) << "the replay logs other columns or values";
}
