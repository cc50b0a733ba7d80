#include "sim/core/error.hpp"

#include <algorithm>
#include <vector>

namespace cabsim {

namespace {
std::string format_position(const std::string& file, int line, int column, const std::string& what) {
  std::string out = file;
  if (line > 0) {
    out.append(":").append(std::to_string(line));
    if (column > 0) out.append(":").append(std::to_string(column));
  }
  if (!out.empty()) out += ": ";
  return out + what;
}
}  // namespace

InputError::InputError(std::string file, int line, int column, const std::string& what)
    : std::runtime_error(format_position(file, line, column, what)),
      file_(std::move(file)),
      line_(line),
      column_(column),
      what_(what) {}

InputError::InputError(const std::string& what) : std::runtime_error(what), what_(what) {}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + cost});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace cabsim
