#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "sim/core/error.hpp"
#include "sim/core/text_file.hpp"

namespace {
std::string failure_of(const std::filesystem::path& path, const std::string& text) {
  try {
    cabsim::write_text_file_checked(path, text);
  } catch (const cabsim::RuntimeFailure& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(TextFile, WritesTheWholeText) {
  const auto path = std::filesystem::temp_directory_path() / "cabsim_text_file_test.txt";
  const std::string text(100000, 'x');
  cabsim::write_text_file_checked(path, text + "\n");
  std::ifstream in(path);
  std::stringstream read;
  read << in.rdbuf();
  EXPECT_EQ(read.str(), text + "\n");
  std::filesystem::remove(path);
}

// /dev/full takes the open and fails every write with ENOSPC, as a full disk does.
TEST(TextFile, AFullDiskIsAnErrorNamingFileAndCause) {
  ASSERT_TRUE(std::filesystem::exists("/dev/full"));
  EXPECT_EQ(failure_of("/dev/full", "{}\n"), "/dev/full: cannot write: No space left on device");
  EXPECT_EQ(failure_of("/dev/full", std::string(1 << 20, 'x')), "/dev/full: cannot write: No space left on device");
}

TEST(TextFile, AMissingFolderIsAnError) {
  EXPECT_EQ(failure_of("/nonexistent-cabsim-dir/summary.json", "{}"),
            "/nonexistent-cabsim-dir/summary.json: cannot write: No such file or directory");
}
