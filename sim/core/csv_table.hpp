#pragma once
// The one reader of the project's CSV inputs (scripted driver inputs, motion input profiles, road
// axis surveys): a header line of column names, then a row a line, fields separated by commas.
// Fields are trimmed of spaces, tabs and the CR of a CRLF file; blank lines and lines starting
// with '#' are skipped. Every error is an InputError at FILE:LINE:COL.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cabsim {

class CsvTable {
public:
  struct Row {
    int line = 0;
    std::vector<std::string> fields;
    std::vector<int> columns;  // 1-based character column where each field starts
  };

  // Reads through read_input_file (a regular file of at most max_bytes; `what` names its kind in
  // the message). Refuses a file that has no header, or a row whose field count is not the
  // header's.
  static CsvTable read(const std::filesystem::path& path, std::size_t max_bytes, const std::string& what = "file");

  const std::string& file() const { return file_; }
  const std::vector<std::string>& header() const { return header_; }
  int header_line() const { return header_line_; }
  const std::vector<Row>& rows() const { return rows_; }
  // The index of the column called `name`, if the header has it.
  std::optional<std::size_t> column(std::string_view name) const;

  // Field `index` of `row` as a finite number in [lo, hi]; errors name the column `name` and
  // show the field's text escaped (error_text.hpp).
  double number(const Row& row, std::size_t index, std::string_view name, double lo, double hi) const;
  [[noreturn]] void fail(const Row& row, std::size_t index, const std::string& what) const;
  [[noreturn]] void fail_header(const std::string& what) const;

private:
  std::string file_;
  std::vector<std::string> header_;
  int header_line_ = 0;
  std::vector<Row> rows_;
};

}  // namespace cabsim
