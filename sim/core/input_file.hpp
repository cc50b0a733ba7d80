#pragma once
// Every reader of a user's file opens it through here. Only a regular file is read (a FIFO,
// a terminal or /dev/zero would never end), and no more bytes than the reader's stated limit,
// so a wrong path or a hostile file ends in one clear error instead of a hang or exhausted memory.
#include <cstddef>
#include <filesystem>
#include <string>

namespace cabsim {

inline constexpr std::size_t kMiB = std::size_t{1} << 20;

// Throws InputError (FILE: what) unless `file` is a regular file (after symbolic links) of at
// most `max_bytes`; `what` names the file's kind in the message ("recording", "height map").
void check_input_file(const std::filesystem::path& file, std::size_t max_bytes, const std::string& what = "file");

// The whole file's bytes, after check_input_file. Reading stops at `max_bytes` even if the
// file grows while it is read.
std::string read_input_file(const std::filesystem::path& file, std::size_t max_bytes, const std::string& what = "file");

// "12.5 MiB" style size for messages that state a limit.
std::string byte_size_text(double bytes);

}  // namespace cabsim
