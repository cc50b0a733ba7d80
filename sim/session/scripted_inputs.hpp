#pragma once
// A session's driver from scripted inputs (sim/core/scripted_inputs.hpp reads the file): each
// row's values hold until the next row's time.
#include <vector>

#include "sim/core/input_source.hpp"
#include "sim/core/scripted_inputs.hpp"

namespace cabsim::session {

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
