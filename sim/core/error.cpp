#include "sim/core/error.hpp"
#include "sim/core/error_text.hpp"

#include <algorithm>
#include <vector>

namespace cabsim {

namespace {
// The last guard of the one-line message: a parser that quoted a key or a section name from the
// file without printable() still cannot put a newline or a terminal escape on the user's screen.
// Only control bytes change, so text already escaped by quoted_text() passes unchanged.
std::string one_line(std::string text) {
  static constexpr char hex[] = "0123456789abcdef";
  if (std::none_of(text.begin(), text.end(), [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; }))
    return text;
  std::string out;
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u != 0x7f) {
      out += c;
    } else {
      out += "\\x";
      out += hex[u >> 4];
      out += hex[u & 0xf];
    }
  }
  return out;
}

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
    : std::runtime_error(format_position(one_line(file), line, column, one_line(what))),
      file_(std::move(file)),
      line_(line),
      column_(column),
      what_(one_line(what)) {}

InputError::InputError(const std::string& what) : std::runtime_error(one_line(what)), what_(one_line(what)) {}

namespace {
std::string escaped(std::string_view text, std::size_t max_chars, char quote) {
  std::string out;
  std::size_t shown = 0;
  for (; shown < text.size() && shown < max_chars; ++shown) {
    const auto c = static_cast<unsigned char>(text[shown]);
    if (c == static_cast<unsigned char>(quote) || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c < 0x20 || c >= 0x7f) {
      static const char hex[] = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}
// Said after a text cut to its first characters: how long it really was.
std::string cut_note(std::string_view text, std::size_t max_chars) {
  return text.size() > max_chars ? "... (" + std::to_string(text.size()) + " bytes)" : "";
}
}  // namespace

std::string quoted_text(std::string_view text, std::size_t max_chars) {
  return "\"" + escaped(text, max_chars, '"') + "\"" + cut_note(text, max_chars);
}

std::string printable(std::string_view text, std::size_t max_chars) {
  return escaped(text, max_chars, '\0') + cut_note(text, max_chars);
}

std::string library_message(std::string_view what) {
  if (what.starts_with("[json.exception.")) {
    const std::size_t end = what.find("] ");
    if (end != std::string_view::npos) what.remove_prefix(end + 2);
  }
  return printable(what, 200);
}

std::string did_you_mean(const std::vector<std::string>& near) {
  std::string tail;
  for (const std::string& name : near) tail += (tail.empty() ? " (did you mean '" : "', '") + printable(name);
  return tail.empty() ? "" : tail + "'?)";
}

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
