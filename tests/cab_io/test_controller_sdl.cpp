// The controller link end to end through SDL2 itself, without hardware: SDL's virtual joystick
// API attaches a device that SDL's own joystick layer reports (hot-plug events, axes, buttons,
// hats, rumble), and keyboard events are pushed into SDL's queue; SDL's display-less video driver gives
// the keyboard window. What SDL's virtual joystick cannot be is a haptic device
// (SDL_JoystickIsHaptic is 0 for it), so the constant-force effect is not exercised here; the
// rumble path, which a virtual device does implement, is.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <functional>
#include <mutex>
#include <sstream>
#include <thread>

#include <SDL2/SDL.h>

#include "cab_io/controller_feedback.hpp"
#include "cab_io/controller_input_source.hpp"
#include "cab_io/controller_link.hpp"
#include "cab_io/controller_tools.hpp"
#include "sim/core/error.hpp"

using namespace cabsim;
using namespace cabsim::cab;

namespace {

constexpr const char* kWheel = "cabsim virtual wheel";

ControllerMapping mapping_of(const std::string& text) {
  return read_controller_mapping(parse_toml_text(text, "controllers.toml"));
}

const std::string kWheelMapping =
    "[device]\nname = \"Virtual WHEEL\"\n"
    "[axes.steer]\naxis = 0\nraw_min = -32768\nraw_max = 32767\nraw_center = 0\ndead_zone = 0.1\ncurve = 2\ninvert = true\n"
    "[axes.throttle]\naxis = 1\nraw_min = -32768\nraw_max = 32767\ndead_zone = 0.0\n"
    "[axes.brake]\naxis = 2\nraw_min = -32768\nraw_max = 32767\ndead_zone = 0.0\n"
    "[buttons]\ngear_up = 0\nhorn = { hat = 0, direction = \"up\" }\n"
    "[safe_state]\nbrake_ramp_s = 0.5\nthrottle_release = 0.02\n";

// A device attached through SDL's virtual joystick driver; SDL reports it like a plugged-in one.
class VirtualDevice {
public:
  VirtualDevice(int axes, int buttons, int hats, bool with_rumble = false) {
    SDL_VirtualJoystickDesc d{};
    d.version = SDL_VIRTUAL_JOYSTICK_DESC_VERSION;
    d.type = SDL_JOYSTICK_TYPE_WHEEL;
    d.naxes = static_cast<Uint16>(axes);
    d.nbuttons = static_cast<Uint16>(buttons);
    d.nhats = static_cast<Uint16>(hats);
    d.name = kWheel;
    d.userdata = this;
    if (with_rumble) d.Rumble = &VirtualDevice::on_rumble;
    const int index = SDL_JoystickAttachVirtualEx(&d);
    if (index < 0) throw std::runtime_error(std::string("SDL_JoystickAttachVirtualEx: ") + SDL_GetError());
    handle_ = SDL_JoystickOpen(index);
    if (!handle_) throw std::runtime_error(std::string("SDL_JoystickOpen: ") + SDL_GetError());
    instance_ = SDL_JoystickInstanceID(handle_);
    for (int i = 0; i < axes; ++i) set_axis(i, 0);
  }
  ~VirtualDevice() { detach(); }

  void set_axis(int axis, std::int16_t value) { SDL_JoystickSetVirtualAxis(handle_, axis, value); }
  void set_button(int button, bool down) { SDL_JoystickSetVirtualButton(handle_, button, down ? 1 : 0); }
  void set_hat(int hat, Uint8 value) { SDL_JoystickSetVirtualHat(handle_, hat, value); }
  // Pulls the plug: SDL sends SDL_JOYDEVICEREMOVED.
  void detach() {
    if (!handle_) return;
    for (int i = 0; i < SDL_NumJoysticks(); ++i)
      if (SDL_JoystickGetDeviceInstanceID(i) == instance_) SDL_JoystickDetachVirtual(i);
    SDL_JoystickClose(handle_);
    handle_ = nullptr;
  }
  int rumble_low() const { return rumble_low_.load(); }
  int rumble_calls() const { return rumble_calls_.load(); }

private:
  static int SDLCALL on_rumble(void* self, Uint16 low, Uint16 /*high*/) {
    auto* d = static_cast<VirtualDevice*>(self);
    d->rumble_low_ = low;
    ++d->rumble_calls_;
    return 0;
  }
  SDL_Joystick* handle_ = nullptr;
  SDL_JoystickID instance_ = -1;
  std::atomic<int> rumble_low_{-1};
  std::atomic<int> rumble_calls_{0};
};

// Waits (real time, bounded) until the link's state satisfies `ok`.
bool wait_for(ControllerLink& link, const std::function<bool(const ControllerSnapshot&)>& ok, double timeout_s = 3.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (ok(link.latest())) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

struct Notes {
  std::mutex m;
  std::vector<std::string> lines;
  std::function<void(const std::string&)> sink() {
    return [this](const std::string& s) {
      std::lock_guard<std::mutex> l(m);
      lines.push_back(s);
    };
  }
  bool any(const std::string& part) {
    std::lock_guard<std::mutex> l(m);
    for (const auto& s : lines)
      if (s.find(part) != std::string::npos) return true;
    return false;
  }
};

class ControllerSdl : public ::testing::Test {
protected:
  void SetUp() override {
    setenv("SDL_VIDEODRIVER", "dummy", 1);  // a window without a display, for the keyboard
    def.note = notes.sink();
  }
  Notes notes;
  ControllerLinkDef def;
};

void push_key(SDL_Keycode key, bool down) {
  SDL_Event e{};
  e.type = down ? SDL_KEYDOWN : SDL_KEYUP;
  e.key.state = down ? SDL_PRESSED : SDL_RELEASED;
  e.key.keysym.sym = key;
  SDL_PushEvent(&e);
}

// The bit the link sets for a held key: the key's slot in the mapping.
std::uint64_t key_bit(const ControllerMapping& m, SDL_Keycode key) {
  const auto it = std::find(m.keys.begin(), m.keys.end(), key);
  return it == m.keys.end() ? 0 : std::uint64_t{1} << (it - m.keys.begin());
}

}  // namespace

TEST_F(ControllerSdl, AttachedDeviceIsMappedThroughItsCalibration) {
  const ControllerMapping mapping = mapping_of(kWheelMapping);
  ControllerLink link(mapping, def);
  VirtualDevice wheel(3, 2, 1);
  wheel.set_axis(1, -32768);  // pedals released
  wheel.set_axis(2, -32768);
  ASSERT_TRUE(wait_for(link, [](const ControllerSnapshot& s) { return s.connected && s.axes[1] == -32768; }));
  ControllerInputSource source(link, mapping);
  EXPECT_EQ(std::string(link.latest().name.data()), kWheel);
  DriverInput in = source.sample(0.0);
  EXPECT_TRUE(source.link_ok()) << "device there, throttle released: driving";

  wheel.set_axis(0, 16384);  // right of centre
  wheel.set_axis(1, 0);      // throttle half way
  wheel.set_axis(2, 32767);  // brake full
  ASSERT_TRUE(wait_for(link, [](const ControllerSnapshot& s) { return s.axes[0] == 16384 && s.axes[2] == 32767; }));
  in = source.sample(0.01);
  EXPECT_NEAR(in.steer, -0.19755, 1e-4) << "inverted, 0.1 dead zone, curve 2";
  EXPECT_NEAR(in.throttle, 32768.0 / 65535.0, 1e-9);
  EXPECT_EQ(in.brake, 1.0);
  wheel.set_axis(0, -2000);  // inside the dead zone
  ASSERT_TRUE(wait_for(link, [](const ControllerSnapshot& s) { return s.axes[0] == -2000; }));
  EXPECT_EQ(source.sample(0.02).steer, 0.0);

  wheel.set_button(0, true);
  wheel.set_hat(0, SDL_HAT_UP);
  ASSERT_TRUE(wait_for(link, [](const ControllerSnapshot& s) { return s.button(0) && s.hats[0] == SDL_HAT_UP; }));
  in = source.sample(0.03);
  EXPECT_EQ(in.gear, 2) << "gear_up pressed once";
  EXPECT_TRUE(in.pressed(CabButton::horn));
}

TEST_F(ControllerSdl, UnpluggedDeviceIsTheSafeStateAndItsReturnRecovers) {
  const ControllerMapping mapping = mapping_of(kWheelMapping);
  ControllerLink link(mapping, def);
  auto wheel = std::make_unique<VirtualDevice>(3, 2, 1);
  wheel->set_axis(1, -32768);
  wheel->set_axis(2, -32768);
  ASSERT_TRUE(wait_for(link, [](const ControllerSnapshot& s) { return s.connected && s.axes[1] == -32768; }));
  ControllerInputSource source(link, mapping);
  source.sample(0.0);
  wheel->set_axis(1, 32767);  // full throttle
  ASSERT_TRUE(wait_for(link, [](const ControllerSnapshot& s) { return s.axes[1] == 32767; }));
  ASSERT_EQ(source.sample(0.01).throttle, 1.0);
  ASSERT_TRUE(source.link_ok());

  wheel->detach();
  ASSERT_TRUE(wait_for(link, [](const ControllerSnapshot& s) { return !s.connected; }));
  DriverInput in = source.sample(0.02);
  EXPECT_FALSE(source.link_ok());
  EXPECT_EQ(in.throttle, 0.0);
  EXPECT_NEAR(in.brake, 0.01 / 0.5, 1e-9) << "the brake ramps on from where the foot was";
  in = source.sample(0.27);
  EXPECT_NEAR(in.brake, 0.26 / 0.5, 1e-9);
  EXPECT_EQ(link.latest().losses, 1u);
  EXPECT_TRUE(notes.any("lost"));

  // Back, with the trigger still pulled: still safe until it is released.
  wheel = std::make_unique<VirtualDevice>(3, 2, 1);
  wheel->set_axis(1, 32767);
  wheel->set_axis(2, -32768);
  ASSERT_TRUE(wait_for(link, [](const ControllerSnapshot& s) { return s.connected && s.axes[1] == 32767; }));
  EXPECT_EQ(link.latest().opens, 2u);
  in = source.sample(0.30);
  EXPECT_FALSE(source.link_ok());
  EXPECT_EQ(in.throttle, 0.0);
  wheel->set_axis(1, -32768);
  ASSERT_TRUE(wait_for(link, [](const ControllerSnapshot& s) { return s.axes[1] == -32768; }));
  in = source.sample(0.31);
  EXPECT_TRUE(source.link_ok());
  EXPECT_EQ(in.brake, 0.0);
}

TEST_F(ControllerSdl, DeviceLackingAMappedAxisIsRefusedWithTheMappingLine) {
  ControllerLink link(mapping_of(kWheelMapping), def);
  VirtualDevice small(2, 2, 1);  // the mapping wants axis 2 (brake)
  ASSERT_TRUE(wait_for(link, [&](const ControllerSnapshot&) { return notes.any("does not fit"); }));
  EXPECT_FALSE(link.latest().connected);
  EXPECT_TRUE(notes.any("controllers.toml:17: axes.brake.axis = 2 but the device has 2 axes"));
}

TEST_F(ControllerSdl, KeyboardSteersWithARateAndReturnsToCentre) {
  const ControllerMapping mapping = mapping_of(
      "[keyboard]\nsteer_rate_per_s = 2.0\nsteer_return_per_s = 4.0\npedal_rise_per_s = 5.0\npedal_fall_per_s = 10.0\n"
      "[keyboard.keys]\nsteer_left = \"Left\"\nsteer_right = \"Right\"\nthrottle = \"Up\"\nbrake = \"Down\"\n"
      "headlights = { key = \"L\", mode = \"toggle\" }\n");
  ControllerLink link(mapping, def);
  ASSERT_TRUE(link.latest().keyboard_available);
  ControllerInputSource source(link, mapping);
  source.sample(0.0);
  EXPECT_TRUE(source.link_ok());
  push_key(SDLK_LEFT, true);
  push_key(SDLK_UP, true);
  const std::uint64_t left_up = key_bit(mapping, SDLK_LEFT) | key_bit(mapping, SDLK_UP);
  ASSERT_TRUE(wait_for(link, [&](const ControllerSnapshot& s) { return s.keys_down == left_up; }));
  DriverInput in = source.sample(0.1);
  EXPECT_NEAR(in.steer, 0.2, 1e-12) << "2 per second for 0.1 s, positive is left";
  EXPECT_NEAR(in.throttle, 0.5, 1e-12);
  in = source.sample(0.6);
  EXPECT_EQ(in.steer, 1.0);
  EXPECT_EQ(in.throttle, 1.0);
  push_key(SDLK_LEFT, false);
  push_key(SDLK_UP, false);
  push_key(SDLK_l, true);
  ASSERT_TRUE(wait_for(link, [&](const ControllerSnapshot& s) { return s.keys_down == key_bit(mapping, SDLK_l); }));
  in = source.sample(0.7);
  EXPECT_NEAR(in.steer, 0.6, 1e-12) << "back toward the centre at 4 per second";
  EXPECT_NEAR(in.throttle, 0.0, 1e-12) << "released at 10 per second: 0.1 s from full";
  EXPECT_TRUE(in.pressed(CabButton::headlights));
  in = source.sample(1.0);
  EXPECT_EQ(in.steer, 0.0) << "centred, exactly";
  EXPECT_EQ(in.throttle, 0.0);
}

TEST_F(ControllerSdl, HeadlessHasNoKeyboard) {
  def.allow_window = false;
  const std::string keys_only = "[keyboard.keys]\nthrottle = \"Up\"\n";
  EXPECT_THROW(ControllerLink(mapping_of(keys_only), def), InputError) << "a keyboard-only mapping would do nothing";
  EXPECT_TRUE(notes.any("keyboard input unavailable: headless"));
  ControllerLink link(mapping_of(kWheelMapping + "[keyboard.keys]\nthrottle = \"Up\"\n"), def);
  EXPECT_FALSE(link.latest().keyboard_available);
}

TEST_F(ControllerSdl, NoDisplayHasNoKeyboard) {
  for (const char* v : {"SDL_VIDEODRIVER", "DISPLAY", "WAYLAND_DISPLAY"}) unsetenv(v);
  ControllerLink link(mapping_of(kWheelMapping + "[keyboard.keys]\nthrottle = \"Up\"\n"), def);
  EXPECT_FALSE(link.latest().keyboard_available);
  EXPECT_TRUE(notes.any("keyboard input unavailable: no display"));
}

TEST_F(ControllerSdl, RumbleFollowsTheWheelTorqueAndStopsOnEmergencyStop) {
  ControllerMapping mapping = mapping_of(kWheelMapping);
  mapping.feedback.gain = 1.0;
  mapping.feedback.max_torque_nm = 8.0;
  mapping.feedback.torque_rate_nm_per_s = 1000.0;
  ControllerLink link(mapping, def);
  VirtualDevice wheel(3, 2, 1, true);
  ASSERT_TRUE(wait_for(link, [](const ControllerSnapshot& s) { return s.connected; }));
  EXPECT_EQ(link.latest().feedback, FeedbackKind::rumble) << "a virtual device has no haptic; it rumbles";

  SignalTable signals;
  const Signal torque = signals.add_real("steering/wheel_torque_nm", "N m");
  const Signal buttons = signals.add("input/buttons", {.kind = SignalKind::integer});
  signals.add("session/safe_state", {.kind = SignalKind::boolean});  // the session's, in a run
  ControllerFeedbackComponent ffb(signals, link, mapping.feedback);
  torque.set(-4.0);  // half the full torque, to the right: rumble has no direction
  StepContext ctx;
  ctx.dt_s = 0.01;
  auto run_until = [&](int wanted) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(3);
    while (std::chrono::steady_clock::now() < end) {
      ffb.on_external_step(ctx);
      ctx.time_s += ctx.dt_s;
      if (wheel.rumble_low() == wanted) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  };
  EXPECT_TRUE(run_until(32768)) << "|-4| / 8 of full strength; got " << wheel.rumble_low();
  EXPECT_DOUBLE_EQ(ffb.level(), -0.5);
  buttons.set(static_cast<double>(static_cast<std::uint16_t>(CabButton::emergency_stop)));
  EXPECT_TRUE(run_until(0)) << "e-stop: no force; got " << wheel.rumble_low();
  EXPECT_EQ(ffb.level(), 0.0);
}

TEST_F(ControllerSdl, CalibrateListsTheDevicesAndShowsRawBesideMapped) {
  const ControllerMapping mapping = mapping_of(kWheelMapping);
  ControllerLink link(mapping, def);
  VirtualDevice wheel(3, 2, 1, true);
  wheel.set_axis(0, -16384);
  wheel.set_button(1, true);
  ASSERT_TRUE(wait_for(link, [](const ControllerSnapshot& s) { return s.connected && s.axes[0] == -16384 && s.button(1); }));
  std::ostringstream list;
  print_devices(link.devices(), list);
  EXPECT_NE(list.str().find("'cabsim virtual wheel'  3 axes, 2 buttons, 1 hats; force feedback: rumble"), std::string::npos)
      << list.str();
  ControllerMapper mapper(mapping);
  const std::string line = live_line(link.latest(), mapper.map(link.latest(), 0.0));
  EXPECT_NE(line.find("axes 0:-16384 1:    +0 2:    +0 | buttons 1 | hats 0:0"), std::string::npos) << line;
  EXPECT_NE(line.find("steer +0.198"), std::string::npos) << line;
}
