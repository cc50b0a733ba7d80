#pragma once
// Finding shipped content: a relative path is tried from the working directory first, then from
// the source tree the program was built from, so `build/cabsim run` works from anywhere.
#include <filesystem>

namespace cabsim {

std::filesystem::path resolve_content_path(const std::filesystem::path& path);
std::filesystem::path source_dir();

}  // namespace cabsim
