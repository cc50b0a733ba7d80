#pragma once
// What the driver does, from whatever source (cab, controller, script, recording, virtual
// driver). Plain values, copied between threads; CONTRACT's ranges.
#include <cstdint>

namespace cabsim {

enum class CabButton : std::uint16_t {
  handbrake = 1u << 0,
  ignition = 1u << 1,
  starter = 1u << 2,
  horn = 1u << 3,
  indicator_left = 1u << 4,
  indicator_right = 1u << 5,
  headlights = 1u << 6,
  differential_lock = 1u << 7,
  low_range = 1u << 8,
  emergency_stop = 1u << 9,
};

struct DriverInput {
  double steer = 0.0;      // -1..1, positive turns left
  double throttle = 0.0;   // 0..1
  double brake = 0.0;      // 0..1
  double clutch = 0.0;     // 0..1, 1 = pedal fully down (disengaged)
  int gear = 1;            // -1 reverse, 0 neutral, 1.. forward
  std::uint16_t buttons = static_cast<std::uint16_t>(CabButton::ignition);

  bool pressed(CabButton b) const { return (buttons & static_cast<std::uint16_t>(b)) != 0; }
  void set(CabButton b, bool on) {
    if (on) buttons = static_cast<std::uint16_t>(buttons | static_cast<std::uint16_t>(b));
    else buttons = static_cast<std::uint16_t>(buttons & ~static_cast<std::uint16_t>(b));
  }
  bool operator==(const DriverInput&) const = default;
};

// Clamps every field into its CONTRACT range; NaN becomes the safe value (0, or neutral).
DriverInput sanitized(const DriverInput& in);

}  // namespace cabsim
