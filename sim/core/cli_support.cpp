#include "sim/core/cli_support.hpp"

#include <charconv>
#include <cmath>
#include <optional>

#include "sim/core/error.hpp"
#include "sim/core/error_text.hpp"

namespace cabsim {

namespace {
// C0, DEL and C1: none belongs in a name a page or a report shows.
bool is_control(char32_t c) { return c < 0x20 || (c >= 0x7f && c <= 0x9f); }

// The code point of the UTF-8 sequence at text[at], advancing `at`; nullopt when the bytes there
// are no well-formed sequence (a stray continuation byte, a cut sequence, an overlong form, a
// surrogate, beyond U+10FFFF).
std::optional<char32_t> next_code_point(const std::string& text, std::size_t& at) {
  const auto lead = static_cast<unsigned char>(text[at]);
  const int length = lead < 0x80 ? 1 : (lead >> 5) == 0x6 ? 2 : (lead >> 4) == 0xe ? 3 : (lead >> 3) == 0x1e ? 4 : 0;
  if (length == 0 || at + static_cast<std::size_t>(length) > text.size()) return std::nullopt;
  char32_t c = length == 1 ? lead : lead & (0x7f >> length);
  for (int k = 1; k < length; ++k) {
    const auto b = static_cast<unsigned char>(text[at + static_cast<std::size_t>(k)]);
    if ((b >> 6) != 0x2) return std::nullopt;
    c = (c << 6) | (b & 0x3f);
  }
  constexpr char32_t kShortest[] = {0, 0, 0x80, 0x800, 0x10000};
  if (c < kShortest[length] || c > 0x10ffff || (c >= 0xd800 && c <= 0xdfff)) return std::nullopt;
  at += static_cast<std::size_t>(length);
  return c;
}
}  // namespace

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

std::vector<std::string> parse_pattern_list(const std::string& text, const std::string& what) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find(',', start);
    if (end == std::string::npos) end = text.size();
    const std::string pattern = text.substr(start, end - start);
    const std::string which = "pattern " + std::to_string(out.size() + 1);
    if (pattern.empty())
      throw InputError(what + ": " + which + " is empty (PATTERN[,PATTERN...], shell-style globs such as 'peer/*')");
    for (char c : pattern)
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
        throw InputError(what + ": " + which + " '" + printable(pattern) + "' has a control byte");
    out.push_back(pattern);
    start = end + 1;
  }
  return out;
}

std::string checked_person_name(const std::string& text, const std::string& what) {
  const std::string rule = "a name is 1 to 64 characters of UTF-8 without control characters";
  std::size_t characters = 0;
  for (std::size_t at = 0; at < text.size();) {
    const std::size_t byte = at;
    const std::optional<char32_t> c = next_code_point(text, at);
    if (!c) throw InputError(what + ": not valid UTF-8 at byte " + std::to_string(byte + 1) + " (" + rule + ")");
    ++characters;
    if (is_control(*c))
      throw InputError(what + ": a control character at character " + std::to_string(characters) + " (" + rule + ")");
  }
  if (characters == 0) throw InputError(what + ": empty (" + rule + ")");
  if (characters > 64) throw InputError(what + ": " + std::to_string(characters) + " characters (" + rule + ")");
  return text;
}

}  // namespace cabsim
