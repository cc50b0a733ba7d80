#include "sim/core/cli_support.hpp"

#include <charconv>
#include <cmath>

#include "sim/core/error.hpp"

namespace cabsim {

std::vector<double> parse_number_list(const std::string& text, std::size_t count, const std::string& what) {
  std::vector<double> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find(',', start);
    if (end == std::string::npos) end = text.size();
    const std::string field = text.substr(start, end - start);
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(field.data(), field.data() + field.size(), v);
    if (field.empty() || ec != std::errc() || ptr != field.data() + field.size() || !std::isfinite(v))
      throw InputError(what + ": '" + field + "' is not a finite number");
    out.push_back(v);
    start = end + 1;
  }
  if (count > 0 && out.size() != count)
    throw InputError(what + ": expected " + std::to_string(count) + " comma-separated numbers, got " +
                     std::to_string(out.size()));
  return out;
}

}  // namespace cabsim
