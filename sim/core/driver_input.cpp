#include "sim/core/driver_input.hpp"

#include <algorithm>
#include <cmath>

namespace cabsim {

namespace {
double clamp_or_zero(double v, double lo, double hi) { return std::isfinite(v) ? std::clamp(v, lo, hi) : 0.0; }
}  // namespace

DriverInput sanitized(const DriverInput& in) {
  DriverInput out = in;
  out.steer = clamp_or_zero(in.steer, -1.0, 1.0);
  out.throttle = clamp_or_zero(in.throttle, 0.0, 1.0);
  out.brake = clamp_or_zero(in.brake, 0.0, 1.0);
  out.clutch = clamp_or_zero(in.clutch, 0.0, 1.0);
  out.gear = std::clamp(in.gear, -1, 9);
  out.buttons = static_cast<std::uint16_t>(in.buttons & 0x03FF);
  return out;
}

}  // namespace cabsim
