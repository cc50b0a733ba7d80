#pragma once
// Shared by the libFuzzer targets (issue 22): the input as a file (the readers are tried through
// the same path a user's file takes), and the one outcome bad input may have besides success,
// an InputError. Any other exception escapes and libFuzzer reports it as a crash.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

#include "sim/core/error.hpp"

namespace cabsim::fuzz {

inline std::string_view text_of(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// The bytes in a file of this process named for its extension (the loaders look at it).
inline std::filesystem::path as_file(std::string_view bytes, const std::string& extension) {
  const std::filesystem::path p =
      std::filesystem::temp_directory_path() / ("cabsim_fuzz_" + std::to_string(::getpid()) + extension);
  std::FILE* f = std::fopen(p.c_str(), "wb");
  if (!f) __builtin_trap();
  if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size()) __builtin_trap();
  std::fclose(f);
  return p;
}

// Runs `f`; a refusal (InputError, with its one-line message) is a fine answer to bad input.
template <class F>
void refusal_allowed(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    // The message is one line of printable text: file bytes reach it escaped.
    for (char c : std::string_view(e.what()))
      if (c == '\n' || c == '\x1b') __builtin_trap();
  }
}

}  // namespace cabsim::fuzz
