#include "sim/session/scripted_inputs.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "sim/core/error.hpp"
#include "sim/core/error_text.hpp"
#include "sim/core/input_file.hpp"

namespace cabsim::session {

namespace {
const char* const kColumns[] = {"t", "steer", "throttle", "brake", "clutch", "gear", "handbrake"};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    std::string field = line.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    while (!field.empty() && (field.back() == '\r' || field.back() == ' ')) field.pop_back();
    while (!field.empty() && field.front() == ' ') field.erase(field.begin());
    out.push_back(field);
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}
}  // namespace

std::vector<ScriptedRow> load_scripted_inputs(const std::filesystem::path& file) {
  std::istringstream in(read_input_file(file, 64 * kMiB));
  std::string line;
  int line_no = 0;
  if (!std::getline(in, line)) throw InputError(file.string(), 1, 1, "empty file; expected the header t,steer,throttle,brake,clutch,gear,handbrake");
  ++line_no;
  const auto header = split(line);
  if (header.size() != 7) throw InputError(file.string(), 1, 1, "header must be t,steer,throttle,brake,clutch,gear,handbrake");
  for (std::size_t i = 0; i < 7; ++i)
    if (header[i] != kColumns[i])
      throw InputError(file.string(), 1, 1, "column " + std::to_string(i + 1) + " of the header is '" + header[i] +
                                                "', expected '" + kColumns[i] + "'");
  std::vector<ScriptedRow> rows;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r") continue;
    const auto fields = split(line);
    if (fields.size() != 7)
      throw InputError(file.string(), line_no, 1, "expected 7 fields, found " + std::to_string(fields.size()));
    double v[7];
    int column = 1;
    for (std::size_t i = 0; i < 7; ++i) {
      const std::string& f = fields[i];
      const auto [ptr, ec] = std::from_chars(f.data(), f.data() + f.size(), v[i]);
      if (f.empty() || ec != std::errc() || ptr != f.data() + f.size() || !std::isfinite(v[i]))
        throw InputError(file.string(), line_no, column, std::string(kColumns[i]) + " '" + printable(f) + "' is not a finite number");
      column += static_cast<int>(f.size()) + 1;
    }
    auto check = [&](int i, double lo, double hi) {
      if (v[i] < lo || v[i] > hi)
        throw InputError(file.string(), line_no, 1, std::string(kColumns[i]) + " = " + fields[static_cast<std::size_t>(i)] +
                                                       " is out of range; allowed range [" + std::to_string(lo).substr(0, 4) +
                                                       ", " + std::to_string(hi).substr(0, 4) + "]");
    };
    check(1, -1, 1);
    check(2, 0, 1);
    check(3, 0, 1);
    check(4, 0, 1);
    check(5, -1, 9);
    check(6, 0, 1);
    if (v[5] != std::floor(v[5])) throw InputError(file.string(), line_no, 1, "gear must be a whole number");
    if (v[6] != 0.0 && v[6] != 1.0) throw InputError(file.string(), line_no, 1, "handbrake must be 0 or 1");
    if (v[0] < 0.0 || (!rows.empty() && v[0] < rows.back().t))
      throw InputError(file.string(), line_no, 1, "t must not be negative or go back in time");
    ScriptedRow row;
    row.t = v[0];
    row.input.steer = v[1];
    row.input.throttle = v[2];
    row.input.brake = v[3];
    row.input.clutch = v[4];
    row.input.gear = static_cast<int>(v[5]);
    row.input.set(CabButton::handbrake, v[6] == 1.0);
    rows.push_back(row);
  }
  if (rows.empty()) throw InputError(file.string(), line_no, 1, "no input rows after the header");
  return rows;
}

DriverInput ScriptedInputs::sample(double time_s) {
  // A row applies from the first step that starts at or after its time (within half a tick).
  while (next_ < rows_.size() && rows_[next_].t <= time_s + 1e-9) current_ = rows_[next_++].input;
  return current_;
}

}  // namespace cabsim::session
