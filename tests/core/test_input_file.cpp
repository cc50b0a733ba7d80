// The one way a user's file is read (issue 22): regular files only, within a stated size, and
// text from files made safe for a one-line message.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "sim/core/config.hpp"
#include "sim/core/error.hpp"
#include "sim/core/error_text.hpp"
#include "sim/core/input_file.hpp"
#include "tests/support/test_support.hpp"

using namespace cabsim;

namespace {
std::string refusal(const std::function<void()>& f) { return test::error_of(f).what(); }
std::filesystem::path temp(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("cabsim_core_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}
}  // namespace

// /dev/zero as a scenario read for ever (the TOML reader had no end to wait for).
TEST(InputFile, DevicesFifosAndDirectoriesAreRefused) {
  EXPECT_EQ(refusal([] { read_toml_file("/dev/zero"); }),
            "/dev/zero: cannot read file: not a regular file (a device, FIFO or socket)");
  const auto fifo = temp("scenario.fifo");
  std::filesystem::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(refusal([&] { read_input_file(fifo, kMiB, "recording"); }).find("cannot read recording: not a regular file"),
            std::string::npos);
  std::filesystem::remove(fifo);
  EXPECT_NE(refusal([] { read_input_file("/tmp", kMiB); }).find("it is a directory"), std::string::npos);
  EXPECT_NE(refusal([] { read_input_file("/nonexistent/x.toml", kMiB); }).find("cannot open file (missing or unreadable)"),
            std::string::npos);
}

TEST(InputFile, SizeOverTheLimitIsRefusedWithTheLimit) {
  const auto f = temp("big.txt");
  std::ofstream(f) << std::string(3000, 'x');
  EXPECT_EQ(read_input_file(f, 3000).size(), 3000u);
  EXPECT_EQ(refusal([&] { read_input_file(f, 2048, "tyre property file"); }),
            f.string() + ": tyre property file is 2.9 KiB, more than the limit of 2.0 KiB");
}

TEST(InputFile, FileTextInMessagesIsEscapedAndCut) {
  EXPECT_EQ(quoted_text("ab\x1b[31m\n\"q\"\\"), "\"ab\\x1b[31m\\n\\\"q\\\"\\\\\"");
  EXPECT_EQ(printable("it's \xc3\xa9"), "it's \\xc3\\xa9");
  const std::string key(100000, 'k');
  EXPECT_EQ(quoted_text(key, 4), "\"kkkk\"... (100000 bytes)");
  EXPECT_EQ(library_message("[json.exception.type_error.302] type must be number, but is string"),
            "type must be number, but is string");
}

// A 100 KB key with terminal escapes came back raw in the unknown-key message.
TEST(InputFile, ConfigEchoesKeysEscapedAndShort) {
  const std::string key = "\x1b[2J" + std::string(100000, 'a');
  auto doc = parse_toml_text("\"" + std::string("\\u001b[2J") + std::string(100000, 'a') + "\" = 1\n", "hostile.toml");
  ConfigTable t = ConfigTable::root(doc);
  const std::string m = refusal([&] { t.finish(); });
  EXPECT_LT(m.size(), 300u) << m.substr(0, 300);
  EXPECT_EQ(m.find('\x1b'), std::string::npos);
  EXPECT_NE(m.find("unknown key '\\x1b[2Jaaaa"), std::string::npos) << m.substr(0, 300);
  EXPECT_NE(m.find("(100004 bytes)"), std::string::npos) << m.substr(0, 300);
}

// The last guard: a message built from raw file text still comes out as one printable line.
TEST(InputFile, AnInputErrorIsAlwaysOneLine) {
  const cabsim::InputError e("road.rdf", 3, 0, "unknown key A\x1b[2J\nB");
  EXPECT_STREQ(e.what(), "road.rdf:3: unknown key A\\x1b[2J\\x0aB");
  EXPECT_EQ(e.what_only(), "unknown key A\\x1b[2J\\x0aB");
  EXPECT_EQ(cabsim::InputError(quoted_text("a\x1b")).what(), std::string("\"a\\x1b\""));
}
