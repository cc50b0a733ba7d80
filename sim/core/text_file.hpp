#pragma once
// Writing a whole output file (a summary, a report) so that a failure is never silent: a full
// disk or a missing folder must not leave exit 0 beside an empty or cut-off file.
#include <filesystem>
#include <string_view>

namespace cabsim {

// Writes `text` to `path`, replacing it. Throws OutputLost (exit 3) "PATH: cannot write: REASON"
// (REASON from the operating system: "No space left on device", "No such file or directory")
// when the file cannot be opened, written in full or closed.
void write_text_file_checked(const std::filesystem::path& path, std::string_view text);

}  // namespace cabsim
