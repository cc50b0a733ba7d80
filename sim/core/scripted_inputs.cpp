#include "sim/core/scripted_inputs.hpp"

#include <cmath>
#include <iterator>
#include <string>

#include "sim/core/csv_table.hpp"
#include "sim/core/error.hpp"
#include "sim/core/input_file.hpp"

namespace cabsim {

namespace {
struct Column {
  const char* name;
  double lo, hi;
};
constexpr Column kColumns[] = {{"t", 0.0, 1e9},      {"steer", -1.0, 1.0}, {"throttle", 0.0, 1.0},
                               {"brake", 0.0, 1.0},  {"clutch", 0.0, 1.0}, {"gear", -1.0, 9.0},
                               {"handbrake", 0.0, 1.0}};
constexpr std::size_t kCount = std::size(kColumns);
}  // namespace

std::vector<ScriptedRow> load_scripted_inputs(const std::filesystem::path& file) {
  const CsvTable table = CsvTable::read(file, 64 * kMiB);
  bool header_ok = table.header().size() == kCount;
  for (std::size_t i = 0; header_ok && i < kCount; ++i) header_ok = table.header()[i] == kColumns[i].name;
  if (!header_ok) table.fail_header("header must be t,steer,throttle,brake,clutch,gear,handbrake");
  std::vector<ScriptedRow> rows;
  for (const CsvTable::Row& r : table.rows()) {
    double v[kCount];
    for (std::size_t i = 0; i < kCount; ++i) v[i] = table.number(r, i, kColumns[i].name, kColumns[i].lo, kColumns[i].hi);
    if (v[5] != std::floor(v[5])) table.fail(r, 5, "gear must be a whole number");
    if (v[6] != 0.0 && v[6] != 1.0) table.fail(r, 6, "handbrake must be 0 or 1");
    if (!rows.empty() && v[0] < rows.back().t) table.fail(r, 0, "t must not go back in time");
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
  if (rows.empty()) throw InputError(table.file(), table.header_line() + 1, 1, "no input rows after the header");
  return rows;
}

}  // namespace cabsim
