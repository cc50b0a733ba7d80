// Where shipped content is found (sim/core/paths.hpp). The installed layout (P/bin beside
// P/share/cabsim) is checked on a real, moved installation by scripts/check-install.sh.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "sim/core/paths.hpp"

using namespace cabsim;
namespace fs = std::filesystem;

namespace {
// Runs the test from a fresh temporary folder, and goes back afterwards.
class FromTemporaryFolder : public ::testing::Test {
protected:
  void SetUp() override {
    before_ = fs::current_path();
    dir_ = fs::temp_directory_path() / ("cabsim_paths_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    fs::current_path(dir_);
  }
  void TearDown() override {
    fs::current_path(before_);
    fs::remove_all(dir_);
  }
  fs::path before_, dir_;
};
}  // namespace

TEST(Paths, AProgramInTheBuildFolderFindsTheSourceTree) {
  ASSERT_FALSE(data_root().empty()) << "no cabsim-data-root.txt above " << fs::read_symlink("/proc/self/exe");
  EXPECT_EQ(fs::canonical(data_root()), fs::canonical(CABSIM_SOURCE_TREE));
}

TEST_F(FromTemporaryFolder, ARelativePathIsReadFromTheWorkingDirectoryFirstThenFromTheDataRoot) {
  const fs::path scenario = "content/scenarios/default.toml";
  EXPECT_EQ(resolve_content_path(scenario), data_root() / scenario);
  fs::create_directories(scenario.parent_path());
  std::ofstream(scenario) << "# a site's own\n";
  EXPECT_EQ(resolve_content_path(scenario), scenario) << "the working directory's file comes first";
  EXPECT_EQ(resolve_content_path("calibration/washout.toml"), data_root() / "calibration/washout.toml")
      << "file by file: what the working directory lacks comes from the data root";
}

TEST_F(FromTemporaryFolder, AMissingOrAbsolutePathIsLeftAsGiven) {
  EXPECT_EQ(resolve_content_path("content/no_such.toml"), fs::path("content/no_such.toml"));
  EXPECT_EQ(resolve_content_path("/no/such/file.toml"), fs::path("/no/such/file.toml"));
}
