#include "sim/vehicle/flasher.hpp"

#include <cmath>

namespace cabsim::vehicle {

IndicatorFlasher::Lamps IndicatorFlasher::update(bool left_on, bool right_on, double time_s) {
  if (!left_on && !right_on) {
    running_ = false;
    return {};
  }
  if (!running_) since_s_ = time_s;
  running_ = true;
  const double period_s = 1.0 / kFrequencyHz;
  const bool lit = std::fmod(time_s - since_s_, period_s) < 0.5 * period_s;
  return {left_on && lit, right_on && lit};
}

}  // namespace cabsim::vehicle
