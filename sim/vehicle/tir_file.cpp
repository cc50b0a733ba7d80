#include "sim/vehicle/tir_file.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include "sim/core/error_text.hpp"
#include "sim/core/input_file.hpp"

#include "sim/core/error.hpp"

namespace cabsim::vehicle {

namespace {

std::string upper(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

bool is_comment_start(char c) { return c == '$' || c == '!'; }

// A whole token as a number (from_chars accepts "1e+006", "-8.731E-5", "nan", "inf").
bool parse_number(std::string_view token, double& out) {
  if (token.empty()) return false;
  const char* first = token.data();
  if (*first == '+') ++first;  // from_chars refuses a leading '+'
  const char* last = token.data() + token.size();
  auto [ptr, ec] = std::from_chars(first, last, out);
  return ec == std::errc() && ptr == last;
}

std::string number_text(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

std::string display(const TirEntry& e) { return e.quoted ? "'" + printable(e.text) + "'" : printable(e.text); }

}  // namespace

TirFile TirFile::read(const std::filesystem::path& path) {
  return parse(read_input_file(path, 4 * kMiB, "tyre property file"), path.string());
}

TirFile TirFile::parse(std::string_view text, std::string file_for_messages) {
  TirFile tir;
  tir.file_ = std::move(file_for_messages);
  TirSection* current = nullptr;
  int line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);

    std::size_t i = 0;
    while (i < line.size() && is_space(line[i])) ++i;
    if (i == line.size()) continue;
    const char first = line[i];
    if (is_comment_start(first)) continue;
    if (line.find('\0') != std::string_view::npos)
      tir.fail_at(line_no, 1, "binary data in a tyre property file");

    if (first == '[') {
      const std::size_t close = line.find(']', i);
      if (close == std::string_view::npos)
        tir.fail_at(line_no, static_cast<int>(i) + 1, "section header without a closing ']'");
      std::string name = upper(line.substr(i + 1, close - i - 1));
      name.erase(0, name.find_first_not_of(" \t"));
      name.erase(name.find_last_not_of(" \t") + 1);
      if (name.empty()) tir.fail_at(line_no, static_cast<int>(i) + 1, "empty section name '[]'");
      // Section names are quoted in later messages as they stand: only printable ASCII is a name.
      if (std::any_of(name.begin(), name.end(), [](char c) { return c < 0x20 || c > 0x7e; }))
        tir.fail_at(line_no, static_cast<int>(i) + 1, "section name [" + printable(name) + "] is not printable text");
      for (const auto& s : tir.sections_)
        if (s.name == name)
          tir.fail_at(line_no, static_cast<int>(i) + 1,
                      "section [" + printable(name) + "] appears twice (first at line " + std::to_string(s.line) + ")");
      std::size_t rest = close + 1;
      while (rest < line.size() && is_space(line[rest])) ++rest;
      if (rest < line.size() && !is_comment_start(line[rest]))
        tir.fail_at(line_no, static_cast<int>(rest) + 1, "unexpected text after section header [" + printable(name) + "]");
      tir.sections_.push_back(TirSection{name, line_no, {}, {}});
      current = &tir.sections_.back();
      continue;
    }
    if (first == '{') continue;  // column heading of a table: {pen fz}

    const std::size_t eq = line.find('=');
    if (eq == std::string_view::npos) {
      // A numeric table row.
      if (current == nullptr)
        tir.fail_at(line_no, static_cast<int>(i) + 1, "text before the first [SECTION] header");
      TirTableRow row;
      row.line = line_no;
      std::size_t j = i;
      while (j < line.size()) {
        while (j < line.size() && is_space(line[j])) ++j;
        if (j == line.size() || is_comment_start(line[j])) break;
        std::size_t k = j;
        while (k < line.size() && !is_space(line[k]) && !is_comment_start(line[k])) ++k;
        double v = 0.0;
        if (!parse_number(line.substr(j, k - j), v) || !std::isfinite(v))
          tir.fail_at(line_no, static_cast<int>(j) + 1,
                      "expected 'KEY = value' or a row of numbers in [" + current->name + "], found '" +
                          printable(line.substr(j, k - j)) + "'");
        row.values.push_back(v);
        j = k;
      }
      current->rows.push_back(std::move(row));
      continue;
    }

    // KEY = value
    std::size_t key_end = eq;
    while (key_end > i && is_space(line[key_end - 1])) --key_end;
    const std::string_view key_text = line.substr(i, key_end - i);
    const bool key_ok = !key_text.empty() &&
                        (std::isalpha(static_cast<unsigned char>(key_text[0])) || key_text[0] == '_') &&
                        std::all_of(key_text.begin(), key_text.end(), [](char c) {
                          return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
                        });
    if (!key_ok)
      tir.fail_at(line_no, static_cast<int>(i) + 1, "invalid key name '" + printable(std::string(key_text)) + "'");
    const std::string key = upper(key_text);
    if (current == nullptr)
      tir.fail_at(line_no, static_cast<int>(i) + 1, key + " appears before the first [SECTION] header");

    std::size_t v = eq + 1;
    while (v < line.size() && is_space(line[v])) ++v;
    TirEntry entry;
    entry.section = current->name;
    entry.key = key;
    entry.line = line_no;
    entry.column = static_cast<int>(v) + 1;
    std::size_t after = 0;
    if (v < line.size() && line[v] == '\'') {
      const std::size_t close = line.find('\'', v + 1);
      if (close == std::string_view::npos)
        tir.fail_at(line_no, static_cast<int>(v) + 1, "[" + current->name + "] " + key + ": unterminated string");
      entry.text = std::string(line.substr(v + 1, close - v - 1));
      entry.quoted = true;
      after = close + 1;
    } else {
      std::size_t k = v;
      while (k < line.size() && !is_space(line[k]) && !is_comment_start(line[k])) ++k;
      entry.text = std::string(line.substr(v, k - v));
      if (entry.text.empty())
        tir.fail_at(line_no, static_cast<int>(v) + 1, "[" + current->name + "] " + key + " has no value");
      entry.is_number = parse_number(entry.text, entry.number);
      after = k;
    }
    while (after < line.size() && is_space(line[after])) ++after;
    if (after < line.size() && !is_comment_start(line[after]))
      tir.fail_at(line_no, static_cast<int>(after) + 1,
                  "[" + current->name + "] " + key + ": unexpected text '" + printable(line.substr(after)) +
                      "' after the value (comments start with $ or !)");
    for (const auto& e : current->entries)
      if (e.key == key)
        tir.fail_at(line_no, static_cast<int>(i) + 1,
                    "[" + current->name + "] " + key + " is given twice (first at line " + std::to_string(e.line) + ")");
    current->entries.push_back(std::move(entry));
  }
  tir.line_count_ = line_no;
  return tir;
}

const TirSection* TirFile::section(std::string_view name) const {
  const std::string n = upper(name);
  for (const auto& s : sections_)
    if (s.name == n) return &s;
  return nullptr;
}

const TirEntry* TirFile::find(std::string_view section_name, std::string_view key) const {
  const TirSection* s = section(section_name);
  if (s == nullptr) return nullptr;
  const std::string k = upper(key);
  for (const auto& e : s->entries)
    if (e.key == k) return &e;
  return nullptr;
}

void TirFile::fail_at(int line, int column, const std::string& what) const {
  throw InputError(file_, line, column, what);
}

void TirFile::fail(std::string_view section_name, std::string_view key, const std::string& what) const {
  const std::string label = "[" + upper(section_name) + "] " + upper(key) + ": " + what;
  if (const TirEntry* e = find(section_name, key)) fail_at(e->line, e->column, label);
  if (const TirSection* s = section(section_name)) fail_at(s->line, 1, label);
  fail_at(std::max(line_count_, 1), 0, label);
}

std::optional<double> TirFile::number_if(std::string_view section_name, std::string_view key, Range range) const {
  const TirEntry* e = find(section_name, key);
  if (e == nullptr) return std::nullopt;
  if (!e->is_number)
    fail(section_name, key, "value " + display(*e) + " is not a number; allowed range " + range.describe());
  if (!std::isfinite(e->number))
    fail(section_name, key, "value " + printable(e->text) + " is not finite; allowed range " + range.describe());
  if (!range.contains(e->number))
    fail(section_name, key,
         "value " + number_text(e->number) + " is out of range; allowed range " + range.describe());
  return e->number;
}

double TirFile::number(std::string_view section_name, std::string_view key, Range range) const {
  if (auto v = number_if(section_name, key, range)) return *v;
  if (section(section_name) == nullptr)
    fail(section_name, key, "missing: the file has no [" + upper(section_name) + "] section (file truncated?)");
  fail(section_name, key, "missing required key (allowed range " + range.describe() + ")");
}

double TirFile::number(std::string_view section_name, std::string_view key, Range range, double fallback) const {
  return number_if(section_name, key, range).value_or(fallback);
}

std::optional<long> TirFile::integer_if(std::string_view section_name, std::string_view key, long lo, long hi) const {
  const auto v = number_if(section_name, key, Range::between(static_cast<double>(lo), static_cast<double>(hi)));
  if (!v) return std::nullopt;
  if (std::floor(*v) != *v) fail(section_name, key, "value " + number_text(*v) + " is not a whole number");
  return static_cast<long>(*v);
}

long TirFile::integer(std::string_view section_name, std::string_view key, long lo, long hi) const {
  if (auto v = integer_if(section_name, key, lo, hi)) return *v;
  fail(section_name, key,
       "missing required whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

std::optional<std::string> TirFile::string_if(std::string_view section_name, std::string_view key) const {
  const TirEntry* e = find(section_name, key);
  if (e == nullptr) return std::nullopt;
  if (!e->quoted && e->is_number) fail(section_name, key, "expected a 'quoted string', found the number " + e->text);
  return e->text;
}

std::string TirFile::string(std::string_view section_name, std::string_view key) const {
  if (auto v = string_if(section_name, key)) return *v;
  fail(section_name, key, "missing required string");
}

void TirFile::check_known_keys(std::string_view section_name, const std::set<std::string>& known) const {
  const TirSection* s = section(section_name);
  if (s == nullptr) return;
  for (const auto& e : s->entries) {
    if (known.count(e.key)) continue;
    std::string what = "[" + s->name + "] " + e.key + ": unknown key in this section";
    fail_at(e.line, 1, what + did_you_mean(e.key, known));
  }
}

}  // namespace cabsim::vehicle
