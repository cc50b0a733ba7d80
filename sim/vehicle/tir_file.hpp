#pragma once
// Reader of TeimOrbit tyre property files (.tir), the format of MF-Tyre, PAC2002, MFeval, Adams
// and Chrono.
//
//   $ comment line              ! comment line (also after a value)
//   [SECTION]                   section header; keys below belong to it until the next header
//   KEY = value  $ comment      value: a number (1.5, -8.7E-5, 1e+006) or a 'quoted string'
//   {pen  fz}                   column heading of a table section (ignored)
//    0.05  17876.0              a numeric table row ([SHAPE], [DEFLECTION_LOAD_CURVE], ...)
//
// Section and key names are case-insensitive (stored upper case). Every entry keeps its line and
// column so that a later check can point at it: all errors are cabsim::InputError with
// file:line:col. The reader itself only checks syntax; which keys must exist and which values are
// physical is the business of the reader's user (see magic_formula.cpp), through the typed
// lookups below that name the key and the allowed range in their message.
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "sim/core/config.hpp"  // cabsim::Range
#include "sim/core/error.hpp"

namespace cabsim::vehicle {

struct TirEntry {
  std::string section;  // upper case, without brackets
  std::string key;      // upper case
  std::string text;     // the value as written (without quotes for a string)
  bool quoted = false;  // 'a string'
  bool is_number = false;
  double number = 0.0;  // when is_number
  int line = 0;
  int column = 0;  // of the value
};

struct TirTableRow {
  std::vector<double> values;
  int line = 0;
};

struct TirSection {
  std::string name;
  int line = 0;  // of the [HEADER]
  std::vector<TirEntry> entries;
  std::vector<TirTableRow> rows;  // numeric rows without '='
};

class TirFile {
public:
  // Reads and parses; a missing file or a syntax error throws InputError.
  static TirFile read(const std::filesystem::path& path);
  static TirFile parse(std::string_view text, std::string file_for_messages);

  const std::string& file() const { return file_; }
  int line_count() const { return line_count_; }
  const std::vector<TirSection>& sections() const { return sections_; }
  const TirSection* section(std::string_view name) const;

  bool has(std::string_view section, std::string_view key) const { return find(section, key) != nullptr; }
  const TirEntry* find(std::string_view section, std::string_view key) const;

  // A required number in `range`; absent, not a number, not finite or out of range: InputError.
  double number(std::string_view section, std::string_view key, Range range) const;
  // An optional number: `fallback` when the key is absent; present but bad is still an error.
  double number(std::string_view section, std::string_view key, Range range, double fallback) const;
  std::optional<double> number_if(std::string_view section, std::string_view key, Range range) const;
  // A whole number in [lo, hi].
  long integer(std::string_view section, std::string_view key, long lo, long hi) const;
  std::optional<long> integer_if(std::string_view section, std::string_view key, long lo, long hi) const;
  // A string value (quoted or a bare word); a number given where a string is expected is refused.
  std::string string(std::string_view section, std::string_view key) const;
  std::optional<std::string> string_if(std::string_view section, std::string_view key) const;

  // Refuses any key of `section` not in `known`, suggesting the nearest known name.
  void check_known_keys(std::string_view section, const std::set<std::string>& known) const;

  // An error at the entry (or at the section header, or at the end of the file when neither
  // exists). The message starts with "[SECTION] KEY".
  [[noreturn]] void fail(std::string_view section, std::string_view key, const std::string& what) const;
  [[noreturn]] void fail_at(int line, int column, const std::string& what) const;

private:
  std::string file_;
  int line_count_ = 0;
  std::vector<TirSection> sections_;
};

}  // namespace cabsim::vehicle
