#pragma once
// The CSV log: first row the signal names (first column t), one row per external step. Reads
// only the signal table. Values are written in the shortest form that reads back to the same
// double (std::to_chars), so a replay's log is byte-identical when the state is. The writable
// signal `log/enabled` switches logging off and on during a run. Every write is checked: after a
// failure (a full disk) ok() is false, error() says which file and why, and no more rows are
// written, so the file holds the rows up to the failure.
#include <filesystem>
#include <string>
#include <vector>

#include "sim/core/game_manager.hpp"
#include "sim/core/output_file.hpp"

namespace cabsim::session {

class CsvLogger final : public Component {
public:
  // Logs the named signals in that order (a replay logs the recorded session's columns); a name
  // nobody declares is an InputError naming it and the nearest declared names. The switch must
  // have been declared (default_columns()).
  CsvLogger(const SignalTable& signals, const std::filesystem::path& file, const std::vector<std::string>& columns);
  // Declares the logger's switch, once per session, and gives the columns a logger made now would
  // have: every signal declared so far with SignalSpec::logged, in declaration order, but the switch.
  static std::vector<std::string> default_columns(SignalTable& signals);
  // Appends to `columns` the signals declared so far that match one of `patterns` and are not
  // columns yet, in declaration order (the switch never: a row is only written while it is on).
  // Patterns are fnmatch(3) globs without FNM_PATHNAME, so `peer/*` matches `peer/cab2/x`.
  // Returns the patterns that match no signal declared so far.
  static std::vector<std::string> add_matching_columns(const SignalTable& signals, const std::vector<std::string>& patterns,
                                                       std::vector<std::string>& columns);
  ~CsvLogger() override;
  void on_external_step(const StepContext& ctx) override;
  void flush();
  bool ok() const { return file_.ok(); }
  const std::string& error() const { return file_.error(); }

private:
  static SignalId declare_switch(SignalTable& signals);
  const SignalTable& signals_;
  std::vector<SignalId> columns_;
  SignalId enabled_;
  CheckedFile file_;
  std::string row_;
};

}  // namespace cabsim::session
