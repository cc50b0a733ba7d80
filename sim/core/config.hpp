#pragma once
// Strict reading of human-edited TOML files.
//
// Every reader asks for the keys it knows, with the range a value may take; `finish()` then
// refuses any key nobody asked for and suggests the nearest known one. Readers build a fresh
// definition struct and only the caller swaps it in, so a file with an error never leaves a
// half-applied configuration.
#include <array>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "sim/core/error.hpp"

namespace cabsim {

struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_exclusive = false;  // e.g. a mass must be > 0, not >= 0

  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false}; }
  static Range unit() { return {0.0, 1.0, false}; }
  static Range between(double lo, double hi) { return {lo, hi, false}; }
  bool contains(double v) const { return (min_exclusive ? v > min : v >= min) && v <= max; }
  std::string describe() const;
};

// A parsed TOML document and the file it came from (kept for error positions).
struct TomlDocument {
  std::string file;       // as the user named it, for messages
  std::string text;       // the exact bytes read (recordings embed it)
  std::shared_ptr<toml::table> root;
};

// Reads and parses; a syntax error or a missing file throws InputError with the position.
TomlDocument read_toml_file(const std::filesystem::path& path);
TomlDocument parse_toml_text(std::string text, std::string file_for_messages);

class ConfigTable {
public:
  ConfigTable(const toml::table& table, std::string file, std::string key_path);
  static ConfigTable root(const TomlDocument& doc) { return ConfigTable(*doc.root, doc.file, ""); }

  bool has(const std::string& key) const;

  double real(const std::string& key, Range range) const;
  double real(const std::string& key, Range range, double fallback) const;
  std::int64_t integer(const std::string& key, std::int64_t lo, std::int64_t hi) const;
  std::int64_t integer(const std::string& key, std::int64_t lo, std::int64_t hi, std::int64_t fallback) const;
  bool boolean(const std::string& key) const;
  bool boolean(const std::string& key, bool fallback) const;
  std::string string(const std::string& key) const;
  std::string string(const std::string& key, const std::string& fallback) const;
  // One of `choices`; anything else is an error that lists them.
  std::string choice(const std::string& key, const std::vector<std::string>& choices,
                     std::optional<std::string> fallback = std::nullopt) const;
  std::vector<double> reals(const std::string& key, Range range, std::size_t min_count = 0,
                            std::size_t max_count = std::numeric_limits<std::size_t>::max()) const;
  std::array<double, 3> vec3(const std::string& key, Range range = {}) const;
  std::array<double, 3> vec3(const std::string& key, Range range, std::array<double, 3> fallback) const;
  // A path relative to the file this table came from.
  std::filesystem::path path(const std::string& key) const;
  std::optional<std::filesystem::path> path_if(const std::string& key) const;

  ConfigTable table(const std::string& key) const;
  std::optional<ConfigTable> table_if(const std::string& key) const;
  std::vector<ConfigTable> tables(const std::string& key) const;  // [[array]] of tables

  // Refuses every key that no reader asked for. Call once after reading a table.
  void finish() const;

  // An error positioned at `key` (or at the table when the key is absent).
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;

  const std::string& file() const { return file_; }
  const toml::table& raw() const { return *table_; }
  std::string qualified(const std::string& key) const;

private:
  const toml::node& require(const std::string& key) const;
  const toml::node* lookup(const std::string& key) const;
  double real_from(const std::string& key, const toml::node& node, Range range) const;

  const toml::table* table_;
  std::string file_;
  std::string key_path_;
  mutable std::set<std::string> asked_;
};

}  // namespace cabsim
