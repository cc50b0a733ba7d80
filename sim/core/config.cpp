#include "sim/core/config.hpp"

#include <cmath>
#include <sstream>

#include "sim/core/error.hpp"
#include "sim/core/error_text.hpp"
#include "sim/core/input_file.hpp"

namespace cabsim {

namespace {
std::string number_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

const char* type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    default: return "a date or time";
  }
}
}  // namespace

std::string Range::describe() const {
  const bool lo = std::isfinite(min);
  const bool hi = std::isfinite(max);
  if (lo && hi) return std::string(min_exclusive ? "(" : "[") + number_text(min) + ", " + number_text(max) + "]";
  if (lo) return std::string(min_exclusive ? "> " : ">= ") + number_text(min);
  if (hi) return "<= " + number_text(max);
  return "any finite number";
}

TomlDocument parse_toml_text(std::string text, std::string file_for_messages) {
  TomlDocument doc;
  doc.file = std::move(file_for_messages);
  doc.text = std::move(text);
  try {
    doc.root = std::make_shared<toml::table>(toml::parse(doc.text, doc.file));
  } catch (const toml::parse_error& e) {
    throw InputError(doc.file, static_cast<int>(e.source().begin.line),
                     static_cast<int>(e.source().begin.column), printable(e.description(), 200));
  }
  return doc;
}

TomlDocument read_toml_file(const std::filesystem::path& path) {
  // Settings files are a few KiB; 16 MiB leaves room for generated ones and bounds the rest.
  return parse_toml_text(read_input_file(path, 16 * kMiB), path.string());
}

ConfigTable::ConfigTable(const toml::table& table, std::string file, std::string key_path)
    : table_(&table), file_(std::move(file)), key_path_(std::move(key_path)) {}

std::string ConfigTable::qualified(const std::string& key) const {
  return key_path_.empty() ? key : key_path_ + "." + key;
}

void ConfigTable::fail(const std::string& key, const std::string& what) const {
  const toml::node* node = table_->get(key);
  const auto& region = node ? node->source() : table_->source();
  throw InputError(file_, static_cast<int>(region.begin.line), static_cast<int>(region.begin.column),
                   "'" + printable(qualified(key)) + "': " + what);
}

bool ConfigTable::has(const std::string& key) const {
  asked_.insert(key);
  return table_->get(key) != nullptr;
}

const toml::node* ConfigTable::lookup(const std::string& key) const {
  asked_.insert(key);
  return table_->get(key);
}

const toml::node& ConfigTable::require(const std::string& key) const {
  const toml::node* node = lookup(key);
  if (!node) {
    const auto& region = table_->source();
    throw InputError(file_, static_cast<int>(region.begin.line), static_cast<int>(region.begin.column),
                     "missing key '" + printable(qualified(key)) + "'");
  }
  return *node;
}

double ConfigTable::real_from(const std::string& key, const toml::node& node, Range range) const {
  double v = 0.0;
  if (auto f = node.value_exact<double>()) v = *f;
  else if (auto i = node.value_exact<std::int64_t>()) v = static_cast<double>(*i);
  else fail(key, std::string("expected a number, found ") + type_name(node));
  if (!std::isfinite(v)) fail(key, "value must be finite; allowed range " + range.describe());
  if (!range.contains(v))
    fail(key, "value " + number_text(v) + " is out of range; allowed range " + range.describe());
  return v;
}

double ConfigTable::real(const std::string& key, Range range) const {
  return real_from(key, require(key), range);
}

double ConfigTable::real(const std::string& key, Range range, double fallback) const {
  const toml::node* node = lookup(key);
  return node ? real_from(key, *node, range) : fallback;
}

std::int64_t ConfigTable::integer(const std::string& key, std::int64_t lo, std::int64_t hi) const {
  const toml::node& node = require(key);
  auto i = node.value_exact<std::int64_t>();
  if (!i) fail(key, std::string("expected an integer, found ") + type_name(node));
  if (*i < lo || *i > hi)
    fail(key, "value " + std::to_string(*i) + " is out of range; allowed range [" + std::to_string(lo) + ", " +
                  std::to_string(hi) + "]");
  return *i;
}

std::int64_t ConfigTable::integer(const std::string& key, std::int64_t lo, std::int64_t hi,
                                  std::int64_t fallback) const {
  return lookup(key) ? integer(key, lo, hi) : fallback;
}

bool ConfigTable::boolean(const std::string& key) const {
  const toml::node& node = require(key);
  auto b = node.value_exact<bool>();
  if (!b) fail(key, std::string("expected true or false, found ") + type_name(node));
  return *b;
}

bool ConfigTable::boolean(const std::string& key, bool fallback) const {
  return lookup(key) ? boolean(key) : fallback;
}

std::string ConfigTable::string(const std::string& key) const {
  const toml::node& node = require(key);
  auto s = node.value_exact<std::string>();
  if (!s) fail(key, std::string("expected a string, found ") + type_name(node));
  return *s;
}

std::string ConfigTable::string(const std::string& key, const std::string& fallback) const {
  return lookup(key) ? string(key) : fallback;
}

std::string ConfigTable::choice(const std::string& key, const std::vector<std::string>& choices,
                                std::optional<std::string> fallback) const {
  if (!lookup(key) && fallback) return *fallback;
  const std::string value = string(key);
  for (const auto& c : choices)
    if (c == value) return value;
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
  fail(key, "'" + printable(value) + "' is not one of: " + list + did_you_mean(value, choices));
}

std::vector<double> ConfigTable::reals(const std::string& key, Range range, std::size_t min_count,
                                       std::size_t max_count) const {
  const toml::node& node = require(key);
  const toml::array* array = node.as_array();
  if (!array) fail(key, std::string("expected an array of numbers, found ") + type_name(node));
  if (array->size() < min_count || array->size() > max_count) {
    const std::string want = min_count == max_count ? std::to_string(min_count)
                             : max_count == std::numeric_limits<std::size_t>::max()
                                 ? "at least " + std::to_string(min_count)
                                 : std::to_string(min_count) + " to " + std::to_string(max_count);
    fail(key, "expected " + want + " numbers, found " + std::to_string(array->size()));
  }
  std::vector<double> out;
  out.reserve(array->size());
  for (const auto& element : *array) out.push_back(real_from(key, element, range));
  return out;
}

std::array<double, 3> ConfigTable::vec3(const std::string& key, Range range) const {
  const auto v = reals(key, range, 3, 3);
  return {v[0], v[1], v[2]};
}

std::array<double, 3> ConfigTable::vec3(const std::string& key, Range range, std::array<double, 3> fallback) const {
  return lookup(key) ? vec3(key, range) : fallback;
}

std::filesystem::path ConfigTable::path(const std::string& key) const {
  const std::filesystem::path p = string(key);
  if (p.is_absolute()) return p;
  return std::filesystem::path(file_).parent_path() / p;
}

std::optional<std::filesystem::path> ConfigTable::path_if(const std::string& key) const {
  if (!lookup(key)) return std::nullopt;
  return path(key);
}

ConfigTable ConfigTable::table(const std::string& key) const {
  const toml::node& node = require(key);
  const toml::table* t = node.as_table();
  if (!t) fail(key, std::string("expected a table, found ") + type_name(node));
  return ConfigTable(*t, file_, qualified(key));
}

std::optional<ConfigTable> ConfigTable::table_if(const std::string& key) const {
  if (!lookup(key)) return std::nullopt;
  return table(key);
}

std::vector<ConfigTable> ConfigTable::tables(const std::string& key) const {
  std::vector<ConfigTable> out;
  const toml::node* node = lookup(key);
  if (!node) return out;
  const toml::array* array = node->as_array();
  if (!array) fail(key, std::string("expected an array of tables ([[") + key + "]]), found " + type_name(*node));
  for (std::size_t i = 0; i < array->size(); ++i) {
    const toml::table* t = (*array)[i].as_table();
    if (!t) fail(key, "element " + std::to_string(i) + " is not a table");
    out.emplace_back(*t, file_, qualified(key) + "[" + std::to_string(i) + "]");
  }
  return out;
}

void ConfigTable::finish() const {
  for (const auto& [k, node] : *table_) {
    const std::string key(k.str());
    if (asked_.count(key)) continue;
    const std::string near = nearest_name(key, asked_);
    const auto& region = node.source();
    throw InputError(file_, static_cast<int>(region.begin.line), static_cast<int>(region.begin.column),
                     "unknown key '" + printable(qualified(key)) + "'" +
                         did_you_mean(near.empty() ? near : qualified(near)));
  }
}

}  // namespace cabsim
