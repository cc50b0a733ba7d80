#include "sim/session/csv_logger.hpp"

#include <fnmatch.h>

#include <charconv>
#include <unordered_set>

#include "sim/core/error.hpp"

namespace cabsim::session {

namespace {
void append_number(std::string& out, double v) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  out.append(buffer, result.ptr);
}
}  // namespace

std::vector<std::string> CsvLogger::default_columns(SignalTable& signals) {
  const SignalId enabled = declare_switch(signals);
  std::vector<std::string> names;
  for (SignalId id = 0; id < signals.size(); ++id)
    if (id != enabled && signals.info(id).logged) names.push_back(signals.info(id).name);
  return names;
}

std::vector<std::string> CsvLogger::add_matching_columns(const SignalTable& signals, const std::vector<std::string>& patterns,
                                                         std::vector<std::string>& columns) {
  std::unordered_set<std::string> present(columns.begin(), columns.end());
  present.insert("log/enabled");
  std::vector<bool> matched(patterns.size(), false);
  for (SignalId id = 0; id < signals.size(); ++id) {
    const std::string& name = signals.info(id).name;
    bool wanted = false;
    for (std::size_t k = 0; k < patterns.size(); ++k)
      if (fnmatch(patterns[k].c_str(), name.c_str(), 0) == 0) matched[k] = wanted = true;
    if (wanted && present.insert(name).second) columns.push_back(name);
  }
  std::vector<std::string> unmatched;
  for (std::size_t k = 0; k < patterns.size(); ++k)
    if (!matched[k]) unmatched.push_back(patterns[k]);
  return unmatched;
}

SignalId CsvLogger::declare_switch(SignalTable& signals) {
  signals.add("log/enabled", {.unit = "bool", .kind = SignalKind::boolean, .access = SignalAccess::writable,
                              .min = 0, .max = 1, .initial = 1, .description = "CSV logging on or off"});
  return signals.resolve("log/enabled");
}

CsvLogger::CsvLogger(const SignalTable& signals, const std::filesystem::path& file, const std::vector<std::string>& columns)
    : signals_(signals), enabled_(signals.resolve("log/enabled")), file_(file, "log") {
  std::string header = "t";
  for (const std::string& name : columns) {
    columns_.push_back(signals.resolve(name));
    header += ',';
    header += name;
  }
  header += '\n';
  file_.write(header);
}

CsvLogger::~CsvLogger() { file_.close(); }

void CsvLogger::on_external_step(const StepContext& ctx) {
  if (signals_.value(enabled_) == 0.0) return;
  row_.clear();
  append_number(row_, ctx.time_s);
  for (SignalId id : columns_) {
    row_ += ',';
    append_number(row_, signals_.value(id));
  }
  row_ += '\n';
  file_.write(row_);
}

void CsvLogger::flush() { file_.flush(); }

}  // namespace cabsim::session
