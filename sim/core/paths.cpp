#include "sim/core/paths.hpp"

#ifndef CABSIM_SOURCE_DIR
#error "CABSIM_SOURCE_DIR must be defined by the build"
#endif

namespace cabsim {

std::filesystem::path source_dir() { return CABSIM_SOURCE_DIR; }

std::filesystem::path resolve_content_path(const std::filesystem::path& path) {
  if (path.is_absolute() || std::filesystem::exists(path)) return path;
  const auto in_source = source_dir() / path;
  if (std::filesystem::exists(in_source)) return in_source;
  return path;  // let the reader report it missing, under the name the user gave
}

}  // namespace cabsim
