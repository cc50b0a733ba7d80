#include "sim/session/scripted_inputs.hpp"

namespace cabsim::session {

DriverInput ScriptedInputs::sample(double time_s) {
  // A row applies from the first step that starts at or after its time (within half a tick).
  while (next_ < rows_.size() && rows_[next_].t <= time_s + 1e-9) current_ = rows_[next_++].input;
  return current_;
}

}  // namespace cabsim::session
