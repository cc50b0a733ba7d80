#pragma once
// The desk's game controller / steering wheel and keyboard, through SDL2, on an I/O thread of
// their own.
//
// Why a thread of its own (and not polled from the simulation thread or the cab link's Asio
// context): SDL delivers joystick and keyboard state only through SDL_PumpEvents, which must run
// on the thread that initialised the subsystems (and, for the keyboard, created the window); the
// haptic calls are not documented as thread-safe either. So one thread owns every SDL call: it
// initialises SDL, pumps events every 2 ms, opens and closes devices as they come and go, reads
// the raw axes, buttons and hats, and drives the force-feedback effect at 50 Hz. The simulation
// thread never calls SDL and never waits: the raw state comes to it through a LatestMailbox, and
// the wanted force goes back through another, stamped, so a stalled simulation cannot leave the
// motor pushing (a request older than 0.1 s counts as zero).
//
// Devices are SDL joysticks, addressed by raw axis/button/hat index: hot-plug comes as
// SDL_JOYDEVICEADDED / SDL_JOYDEVICEREMOVED, which SDL sends for every joystick, wheels and pedal
// sets included; SDL_CONTROLLERDEVICEADDED would only come for the gamepads SDL has a
// game-controller mapping for. A lost device is closed (the input source goes to its safe
// state) and the next matching device that appears is opened.
//
// Only one ControllerLink may exist in a process at a time (SDL is process-wide).
#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cab_io/controller_mapping.hpp"
#include "sim/core/mailbox.hpp"

namespace cabsim::cab {

enum class FeedbackKind : std::uint8_t {
  none,             // no device, or the device has neither
  haptic_constant,  // SDL haptic constant effect (force-feedback wheels)
  rumble,           // a gamepad's rumble motors: strength only, no direction
};
const char* feedback_kind_name(FeedbackKind k);

struct ControllerSnapshot {
  static constexpr int kMaxAxes = 16;
  static constexpr int kMaxHats = 8;
  bool connected = false;            // a device matching the mapping is open
  std::array<char, 64> name{};       // its SDL name
  int axis_count = 0, button_count = 0, hat_count = 0;
  std::array<std::int16_t, kMaxAxes> axes{};
  std::array<std::uint64_t, 2> buttons{};  // bit per button index 0..127
  std::array<std::uint8_t, kMaxHats> hats{};
  FeedbackKind feedback = FeedbackKind::none;
  bool keyboard_available = false;   // SDL has a window whose key events reach us
  std::uint64_t keys_down = 0;       // bit per ControllerMapping::keys slot
  std::uint64_t opens = 0;           // times a device was opened (1 at first, +1 per return)
  std::uint64_t losses = 0;          // times the open device went away
  double feedback_level = 0.0;       // -1..1, as last given to the device

  bool button(int i) const { return i >= 0 && i < 128 && ((buttons[static_cast<std::size_t>(i / 64)] >> (i % 64)) & 1u) != 0; }
  bool key(int slot) const { return slot >= 0 && slot < 64 && ((keys_down >> slot) & 1u) != 0; }
};

struct ControllerLinkDef {
  bool allow_window = true;          // false (headless): no window, so no keyboard
  double pump_period_s = 0.002;
  double feedback_stale_s = 0.1;     // a force request older than this counts as zero
  // Notes for the console/terminal (device found, lost, refused, keyboard unavailable). Called on
  // the I/O thread; default: stderr.
  std::function<void(const std::string&)> note;
};

struct DeviceInfo {
  int index = 0;
  std::string name;
  int axes = 0, buttons = 0, hats = 0;
  bool haptic = false, haptic_constant = false, rumble = false;
};

class ControllerLink {
public:
  // Initialises SDL on the new I/O thread; throws RuntimeFailure when SDL's joystick subsystem
  // cannot start. A mapping that wants the keyboard but gets no window gets a note (or, when it
  // maps nothing else, an InputError: it would do nothing).
  ControllerLink(const ControllerMapping& mapping, ControllerLinkDef def = {});
  ~ControllerLink();  // zeroes the force, closes the devices, quits SDL
  ControllerLink(const ControllerLink&) = delete;
  ControllerLink& operator=(const ControllerLink&) = delete;

  // The newest state. One reading thread (the simulation's); every caller on it sees the same.
  const ControllerSnapshot& latest();
  // The force wanted, -1..1 of the device's full force (positive: to the left). Simulation thread.
  void set_feedback_level(double level);

  // Devices SDL sees now (for `calibrate controller`), read on the I/O thread.
  std::vector<DeviceInfo> devices();

private:
  struct IoSide;
  std::unique_ptr<IoSide> io_;
  ControllerSnapshot current_;
};

}  // namespace cabsim::cab
