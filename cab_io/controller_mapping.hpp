#pragma once
// The desk setup's mapping (calibration/controllers.toml): which game controller or steering
// wheel to use, which of its axes, buttons and hats drive which DriverInput field, each axis's
// calibration (raw range, dead zone, curve, inversion, as the cab's pots), the keyboard's keys and
// ramps, and the force-feedback limits. Read strictly (ConfigTable): unknown keys, out-of-range
// values and unknown key names are InputErrors with file:line.
//
// Indices are SDL's joystick indices (axis 0.., button 0.., hat 0..), as `cabsim calibrate
// controller` shows them; SDL reports every axis as -32768..32767.
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "cab_io/input_calibration.hpp"
#include "sim/core/config.hpp"
#include "sim/core/driver_input.hpp"

namespace cabsim::cab {

// What a button (or hat direction, or key) does.
enum class ControlAction : std::uint8_t {
  handbrake, ignition, starter, horn, indicator_left, indicator_right, headlights, differential_lock,
  low_range, emergency_stop,  // the ten CabButtons, in their bit order
  gear_up, gear_down, gear_neutral,  // sequential: on press
  gear_reverse, gear_1, gear_2, gear_3, gear_4, gear_5, gear_6, gear_7, gear_8, gear_9,  // H-shifter: while held
  steer_left, steer_right, throttle, brake, clutch,  // keyboard only: ramped analogue
};
inline constexpr int kControlActionCount = static_cast<int>(ControlAction::clutch) + 1;
const char* action_name(ControlAction a);
bool is_cab_button(ControlAction a);  // handbrake .. emergency_stop
CabButton cab_button_of(ControlAction a);

enum class BindingMode : std::uint8_t {
  hold,    // on while held
  toggle,  // each press flips it (ignition, lights, diff lock on a gamepad)
};

// One digital source bound to an action.
struct ButtonBinding {
  ControlAction action{};
  BindingMode mode = BindingMode::hold;
  enum class Source : std::uint8_t { button, hat, key } source = Source::button;
  int index = 0;             // button or hat index; key: slot in ControllerMapping::keys
  std::uint8_t hat_mask = 0; // SDL_HAT_UP/RIGHT/DOWN/LEFT for a hat
  int line = 0;              // where it was set, for notes about the device
};

// An analogue axis with its calibration. `axis` < 0: not mapped.
struct AxisBinding {
  int axis = -1;
  ChannelCalibration calibration;
  int line = 0;
};

struct KeyboardDef {
  bool enabled = false;
  double steer_rate_per_s = 1.5;    // how fast a held arrow key turns the wheel (full lock in 0.67 s)
  double steer_return_per_s = 3.0;  // how fast it returns to centre when released
  double pedal_rise_per_s = 4.0;    // a held pedal key: 0 to full in 0.25 s
  double pedal_fall_per_s = 8.0;    // released pedal key: back to 0 in 0.125 s
};

struct FeedbackDef {
  bool enabled = true;
  double max_torque_nm = 8.0;          // wheel torque that asks for the device's full force
  double torque_rate_nm_per_s = 80.0;  // fastest change the motor is asked for ($CABOUT's default)
  double gain = 1.0;                   // fraction of the device's full force at max_torque_nm
  bool invert = false;                 // the device pushes the other way round
  double update_period_s = 0.02;       // 50 Hz
};

struct ControllerMapping {
  std::string file;               // where it was read from, for notes
  std::string device_name;        // case-insensitive substring of SDL's name; "" = the first device
  AxisBinding steer, throttle, brake, clutch;
  AxisBinding pedals;             // one combined axis: above raw_center throttle, below it brake
  std::vector<ButtonBinding> bindings;
  std::vector<std::int32_t> keys; // SDL keycodes, by slot
  std::vector<std::string> key_names;
  KeyboardDef keyboard;
  int start_gear = 1;
  int max_gear = 6;
  SafeStateDef safe_state;        // link_timeout_s is unused: SDL tells when a device goes
  FeedbackDef feedback;

  bool uses_controller() const;   // any axis or non-key binding
  bool uses_h_shifter() const;
};

// Throws InputError naming file:line.
ControllerMapping read_controller_mapping(const TomlDocument& doc);
ControllerMapping load_controller_mapping(const std::filesystem::path& path);

inline constexpr const char* kDefaultControllersFile = "calibration/controllers.toml";

}  // namespace cabsim::cab
