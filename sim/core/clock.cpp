#include "sim/core/clock.hpp"

#include <cmath>
#include <sstream>

#include "sim/core/error.hpp"

namespace cabsim {

Clock::Clock(const ClockDef& def) : tick_s_(def.tick_s) {
  if (!std::isfinite(def.tick_s) || def.tick_s <= 0.0 || def.tick_s > 0.1)
    throw InputError("clock tick_s must be in (0, 0.1] s");
  if (!std::isfinite(def.external_step_s) || def.external_step_s <= 0.0 || def.external_step_s > 1.0)
    throw InputError("clock external_step_s must be in (0, 1] s");
  const double ratio = def.external_step_s / def.tick_s;
  const double whole = std::round(ratio);
  if (whole < 1.0 || std::fabs(ratio - whole) > 1e-9 * whole) {
    std::ostringstream s;
    s << "clock external_step_s = " << def.external_step_s << " s is not a whole multiple of tick_s = " << def.tick_s
      << " s (ratio " << ratio << ")";
    throw InputError(s.str());
  }
  ticks_per_step_ = static_cast<std::int64_t>(whole);
}

}  // namespace cabsim
