#pragma once
// What the vehicle and the session own in a run, for tests of the motion component alone: the
// motion at the driver's head, at rest, and the safe state; writable, so that the tests move
// them as a drive would (the strict signal table refuses a reader of an undeclared name).
#include "sim/core/signals.hpp"

namespace cabsim::test {

inline void declare_vehicle_motion(SignalTable& t) {
  const char* names[6] = {"driver/fx", "driver/fy", "driver/fz", "vehicle/p", "vehicle/q", "vehicle/r"};
  for (int i = 0; i < 6; ++i)
    t.add(names[i], {.unit = i < 3 ? "m/s^2" : "rad/s", .access = SignalAccess::writable, .min = -1000.0, .max = 1000.0,
                     .initial = i == 2 ? 9.80665 : 0.0});
}

inline void declare_safe_state(SignalTable& t) {
  t.add("session/safe_state", {.unit = "bool", .kind = SignalKind::boolean, .access = SignalAccess::writable,
                               .min = 0, .max = 1});
}

}  // namespace cabsim::test
