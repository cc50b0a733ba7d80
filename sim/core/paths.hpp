#pragma once
// Finding shipped content: a relative path is tried from the working directory first, then from
// the data root, the folder that holds content/, shaders/ and calibration/. No source-tree path is
// compiled in, so an installation can be moved: the data root is found from where the program is.
// - Installed (`cmake --install build --prefix P`, or the .deb with P = /usr): P/bin/cabsim finds
//   P/share/cabsim.
// - In a build tree: the build writes cabsim-data-root.txt (one line, the source tree) at the top
//   of the build folder; a program there or below it (build/cabsim, build/tests/*/...) finds it
//   by looking in its own folder and each folder above.
// The program is the executable, or the shared library holding this code when it is one (the C
// API's libcabsim_vehicle_c.so used by an outside tool).
#include <filesystem>

namespace cabsim {

// The data root, or an empty path when neither layout is found (content is then looked up from
// the working directory only).
const std::filesystem::path& data_root();
std::filesystem::path resolve_content_path(const std::filesystem::path& path);

}  // namespace cabsim
