#include "sim/core/csv_table.hpp"

#include <charconv>
#include <cmath>
#include <sstream>

#include "sim/core/error.hpp"
#include "sim/core/error_text.hpp"
#include "sim/core/input_file.hpp"

namespace cabsim {

namespace {

// Splits at commas; each field trimmed, with the column where its text starts.
CsvTable::Row split(const std::string& line, int line_no) {
  CsvTable::Row row;
  row.line = line_no;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    const std::size_t end = comma == std::string::npos ? line.size() : comma;
    std::size_t b = start, e = end;
    while (b < e && (line[b] == ' ' || line[b] == '\t')) ++b;
    while (e > b && (line[e - 1] == ' ' || line[e - 1] == '\t' || line[e - 1] == '\r')) --e;
    row.fields.push_back(line.substr(b, e - b));
    row.columns.push_back(static_cast<int>(b) + 1);
    if (comma == std::string::npos) return row;
    start = comma + 1;
  }
}

bool skipped(const std::string& line) {
  const auto first = line.find_first_not_of(" \t\r");
  return first == std::string::npos || line[first] == '#';
}

}  // namespace

CsvTable CsvTable::read(const std::filesystem::path& path, std::size_t max_bytes, const std::string& what) {
  CsvTable t;
  t.file_ = path.string();
  std::istringstream in(read_input_file(path, max_bytes, what));
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (skipped(line)) continue;
    Row row = split(line, line_no);
    if (t.header_line_ == 0) {
      t.header_ = std::move(row.fields);
      t.header_line_ = line_no;
      continue;
    }
    if (row.fields.size() != t.header_.size())
      throw InputError(t.file_, line_no, 1, "row has " + std::to_string(row.fields.size()) + " fields, the header " +
                                                std::to_string(t.header_.size()));
    t.rows_.push_back(std::move(row));
  }
  if (t.header_line_ == 0) throw InputError(t.file_, 1, 1, "empty file: no header line");
  return t;
}

std::optional<std::size_t> CsvTable::column(std::string_view name) const {
  for (std::size_t i = 0; i < header_.size(); ++i)
    if (header_[i] == name) return i;
  return std::nullopt;
}

double CsvTable::number(const Row& row, std::size_t index, std::string_view name, double lo, double hi) const {
  const std::string& f = row.fields[index];
  double v = 0.0;
  const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
  if (f.empty() || ec != std::errc() || end != f.data() + f.size() || !std::isfinite(v))
    fail(row, index, std::string(name) + " '" + printable(f) + "' is not a finite number");
  if (v < lo || v > hi) {
    std::ostringstream what;
    what << name << " = " << f << " is out of range; allowed [" << lo << ", " << hi << "]";
    fail(row, index, what.str());
  }
  return v;
}

void CsvTable::fail(const Row& row, std::size_t index, const std::string& what) const {
  throw InputError(file_, row.line, index < row.columns.size() ? row.columns[index] : 1, what);
}

void CsvTable::fail_header(const std::string& what) const { throw InputError(file_, header_line_, 1, what); }

}  // namespace cabsim
