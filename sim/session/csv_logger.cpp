#include "sim/session/csv_logger.hpp"

#include <charconv>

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
    if (id != enabled) names.push_back(signals.info(id).name);
  return names;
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
