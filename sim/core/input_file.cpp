#include "sim/core/input_file.hpp"

#include <cstdio>
#include <memory>
#include <system_error>

#include "sim/core/error.hpp"

namespace cabsim {

namespace fs = std::filesystem;

std::string byte_size_text(double bytes) {
  const char* units[] = {"bytes", "KiB", "MiB", "GiB", "TiB"};
  int u = 0;
  while (bytes >= 1024.0 && u < 4) {
    bytes /= 1024.0;
    ++u;
  }
  char text[48];
  std::snprintf(text, sizeof text, u == 0 ? "%.0f %s" : "%.1f %s", bytes, units[u]);
  return text;
}

void check_input_file(const fs::path& file, std::size_t max_bytes, const std::string& what) {
  std::error_code ec;
  const fs::file_status status = fs::status(file, ec);
  if (ec || !fs::exists(status)) throw InputError(file.string(), 0, 0, "cannot open " + what + " (missing or unreadable)");
  if (fs::is_directory(status)) throw InputError(file.string(), 0, 0, "cannot read " + what + ": it is a directory");
  if (!fs::is_regular_file(status))
    throw InputError(file.string(), 0, 0, "cannot read " + what + ": not a regular file (a device, FIFO or socket)");
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec) throw InputError(file.string(), 0, 0, "cannot open " + what + " (missing or unreadable)");
  if (size > max_bytes)
    throw InputError(file.string(), 0, 0, what + " is " + byte_size_text(static_cast<double>(size)) +
                                              ", more than the limit of " + byte_size_text(static_cast<double>(max_bytes)));
}

std::string read_input_file(const fs::path& file, std::size_t max_bytes, const std::string& what) {
  check_input_file(file, max_bytes, what);
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> in(std::fopen(file.c_str(), "rb"), &std::fclose);
  if (!in) throw InputError(file.string(), 0, 0, "cannot open " + what + " (missing or unreadable)");
  std::string text;
  char buffer[1 << 16];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, in.get())) > 0) {
    if (text.size() + n > max_bytes)
      throw InputError(file.string(), 0, 0, what + " grew past the limit of " +
                                                byte_size_text(static_cast<double>(max_bytes)) + " while it was read");
    text.append(buffer, n);
  }
  if (std::ferror(in.get())) throw InputError(file.string(), 0, 0, "cannot read " + what + " (read error)");
  return text;
}

}  // namespace cabsim
