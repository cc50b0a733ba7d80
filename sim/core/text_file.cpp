#include "sim/core/text_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "sim/core/error.hpp"

namespace cabsim {

namespace {
[[noreturn]] void fail(const std::filesystem::path& path, int error) {
  throw OutputLost(path.string() + ": cannot write: " + std::strerror(error));
}
}  // namespace

// stdio rather than a stream: fwrite and fclose report errno, so the error names its cause; the
// close is checked because a full disk often shows only when the buffer is flushed.
void write_text_file_checked(const std::filesystem::path& path, std::string_view text) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) fail(path, errno);
  const std::size_t written = std::fwrite(text.data(), 1, text.size(), file);
  const int write_error = written == text.size() ? 0 : errno;
  const int close_result = std::fclose(file);
  if (write_error != 0) fail(path, write_error);
  if (close_result != 0) fail(path, errno);
}

}  // namespace cabsim
