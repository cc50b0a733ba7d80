#include "sim/core/paths.hpp"

#include <dlfcn.h>
#include <link.h>

#include <fstream>
#include <string>
#include <system_error>
#include <vector>

namespace cabsim {

namespace fs = std::filesystem;

namespace {

// Relative to the folder of an installed program (GNU layout: bin/ beside share/).
constexpr const char* kInstalledRoot = "../share/cabsim";
// Written by CMake at the top of the build folder (CMakeLists.txt).
constexpr const char* kBuildTreeMarker = "cabsim-data-root.txt";

// The folders of the running executable and of the object holding this code, when that is a
// shared library elsewhere.
std::vector<fs::path> program_dirs() {
  std::vector<fs::path> dirs;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back(exe.parent_path());
  // The loader's record of the object holding this function: its name is empty for the main
  // program and the path it was loaded from for a shared library.
  Dl_info info{};
  link_map* object = nullptr;
  if (dladdr1(reinterpret_cast<const void*>(&program_dirs), &info, reinterpret_cast<void**>(&object), RTLD_DL_LINKMAP) != 0 &&
      object != nullptr && object->l_name != nullptr && object->l_name[0] == '/')
    dirs.push_back(fs::path(object->l_name).parent_path());
  return dirs;
}

fs::path build_tree_root(fs::path dir) {
  for (;; dir = dir.parent_path()) {
    std::ifstream marker(dir / kBuildTreeMarker);
    std::string root;
    if (marker && std::getline(marker, root) && !root.empty()) return root;
    if (dir == dir.parent_path()) return {};
  }
}

fs::path find_data_root() {
  std::error_code ec;
  for (const fs::path& dir : program_dirs()) {
    const fs::path installed = dir / kInstalledRoot;
    if (fs::is_directory(installed / "content", ec)) return fs::weakly_canonical(installed, ec);
    if (fs::path root = build_tree_root(dir); !root.empty()) return root;
  }
  return {};
}

}  // namespace

const fs::path& data_root() {
  static const fs::path root = find_data_root();
  return root;
}

fs::path resolve_content_path(const fs::path& path) {
  if (path.is_absolute() || fs::exists(path) || data_root().empty()) return path;
  const fs::path in_root = data_root() / path;
  if (fs::exists(in_root)) return in_root;
  return path;  // let the reader report it missing, under the name the user gave
}

}  // namespace cabsim
