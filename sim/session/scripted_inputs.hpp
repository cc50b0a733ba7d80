#pragma once
// Scripted driver inputs from a CSV file (CONTRACT): header t,steer,throttle,brake,clutch,gear,
// handbrake; each row's values hold until the next row's time.
#include <filesystem>
#include <vector>

#include "sim/core/input_source.hpp"

namespace cabsim::session {

struct ScriptedRow {
  double t = 0.0;
  DriverInput input;
};

// Reads and validates the whole file: times must not decrease, values must be in range; errors
// name the file, line and column.
std::vector<ScriptedRow> load_scripted_inputs(const std::filesystem::path& file);

class ScriptedInputs final : public InputSource {
public:
  explicit ScriptedInputs(std::vector<ScriptedRow> rows) : rows_(std::move(rows)) {}
  DriverInput sample(double time_s) override;

private:
  std::vector<ScriptedRow> rows_;
  std::size_t next_ = 0;
  DriverInput current_;
};

}  // namespace cabsim::session
