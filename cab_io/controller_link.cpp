#include "cab_io/controller_link.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <future>
#include <iostream>
#include <mutex>
#include <thread>

#include <SDL2/SDL.h>

#include "sim/core/error.hpp"

namespace cabsim::cab {

using Clock = std::chrono::steady_clock;

namespace {

struct FeedbackRequest {
  double level = 0.0;
  Clock::time_point at{};
};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool name_matches(const std::string& wanted, const char* name) {
  return wanted.empty() || (name && lower(name).find(lower(wanted)) != std::string::npos);
}

std::string sdl_error() { return SDL_GetError(); }

// The first axis, button or hat the mapping uses that the device lacks ("" when it has them all):
// a wheel mapped for another model is refused rather than driven with a dead pedal.
std::string first_missing(const ControllerMapping& m, SDL_Joystick* j) {
  auto axis = [&](const AxisBinding& b, const char* what) -> std::string {
    if (b.axis < 0 || b.axis < SDL_JoystickNumAxes(j)) return "";
    return m.file + ":" + std::to_string(b.line) + ": axes." + what + ".axis = " + std::to_string(b.axis) +
           " but the device has " + std::to_string(SDL_JoystickNumAxes(j)) + " axes";
  };
  const std::pair<const AxisBinding*, const char*> axes[] = {
      {&m.steer, "steer"}, {&m.throttle, "throttle"}, {&m.brake, "brake"}, {&m.clutch, "clutch"}, {&m.pedals, "pedals"}};
  for (const auto& [b, what] : axes)
    if (auto e = axis(*b, what); !e.empty()) return e;
  for (const ButtonBinding& b : m.bindings) {
    if (b.source == ButtonBinding::Source::key) continue;
    const bool hat = b.source == ButtonBinding::Source::hat;
    const int have = hat ? SDL_JoystickNumHats(j) : SDL_JoystickNumButtons(j);
    if (b.index < have) continue;
    return m.file + ":" + std::to_string(b.line) + ": buttons." + action_name(b.action) + " uses " +
           (hat ? "hat " : "button ") + std::to_string(b.index) + " but the device has " + std::to_string(have);
  }
  return "";
}

}  // namespace

const char* feedback_kind_name(FeedbackKind k) {
  switch (k) {
    case FeedbackKind::haptic_constant: return "haptic constant force";
    case FeedbackKind::rumble: return "rumble";
    case FeedbackKind::none: break;
  }
  return "none";
}

// Everything that runs on the SDL thread.
struct ControllerLink::IoSide {
  IoSide(const ControllerMapping& m, ControllerLinkDef d) : mapping(m), def(std::move(d)) {
    if (!def.note) def.note = [](const std::string& s) { std::cerr << "cabsim: controller: " << s << "\n"; };
  }

  // ---- start and stop ----
  void init() {
    // SDL must leave the process's signal handlers alone (the session's SIGINT/SIGHUP), and
    // joystick events must come even when the keyboard window does not have the focus.
    SDL_SetHint(SDL_HINT_NO_SIGNAL_HANDLERS, "1");
    SDL_SetHint(SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS, "1");
    if (SDL_InitSubSystem(SDL_INIT_JOYSTICK) != 0) throw RuntimeFailure("SDL joystick subsystem: " + sdl_error());
    joystick_up = true;
    if (mapping.feedback.enabled) {
      if (SDL_InitSubSystem(SDL_INIT_HAPTIC) == 0) haptic_up = true;
      else def.note("no SDL haptic subsystem (" + sdl_error() + "): force feedback by rumble only");
    }
    if (mapping.keyboard.enabled) open_window();
  }

  void open_window() {
    if (!def.allow_window) {
      def.note("keyboard input unavailable: headless, there is no window to take key presses");
      return;
    }
    auto set = [](const char* name) { const char* v = std::getenv(name); return v && *v; };
    if (!set("DISPLAY") && !set("WAYLAND_DISPLAY") && !set("SDL_VIDEODRIVER")) {
      def.note("keyboard input unavailable: no display (DISPLAY and WAYLAND_DISPLAY are not set)");
      return;
    }
    if (SDL_InitSubSystem(SDL_INIT_VIDEO) != 0) {
      def.note("keyboard input unavailable: no window (SDL video: " + sdl_error() + ")");
      return;
    }
    video_up = true;
    // Without a display SDL falls back to a driver whose windows nobody can see or type into;
    // that is no keyboard, unless it was asked for by name (the display-less driver the tests name).
    const std::string driver = SDL_GetCurrentVideoDriver() ? SDL_GetCurrentVideoDriver() : "";
    const char* asked = std::getenv("SDL_VIDEODRIVER");
    if ((driver == "offscreen" || driver == "dummy") && !(asked && driver == asked)) {
      def.note("keyboard input unavailable: no display (SDL's video driver is '" + driver + "')");
      return;
    }
    // The render window is not an SDL window, so the keys come to a small window of our own.
    window = SDL_CreateWindow("cabsim desk keyboard (keep the focus here to drive)", SDL_WINDOWPOS_UNDEFINED,
                              SDL_WINDOWPOS_UNDEFINED, 360, 80, SDL_WINDOW_SHOWN);
    if (!window) {
      def.note("keyboard input unavailable: cannot open a window (" + sdl_error() + ")");
      return;
    }
    state.keyboard_available = true;
  }

  void shutdown() {
    close_device(false);
    if (window) SDL_DestroyWindow(window);
    window = nullptr;
    if (video_up) SDL_QuitSubSystem(SDL_INIT_VIDEO);
    if (haptic_up) SDL_QuitSubSystem(SDL_INIT_HAPTIC);
    if (joystick_up) SDL_QuitSubSystem(SDL_INIT_JOYSTICK);
  }

  // ---- devices ----
  void try_open(int index) {
    if (joystick) return;
    const char* name = SDL_JoystickNameForIndex(index);
    if (!name_matches(mapping.device_name, name)) return;
    SDL_Joystick* j = SDL_JoystickOpen(index);
    if (!j) {
      def.note(std::string("cannot open '") + (name ? name : "?") + "': " + sdl_error());
      return;
    }
    if (const std::string missing = first_missing(mapping, j); !missing.empty()) {
      def.note(std::string("'") + (name ? name : "?") + "' does not fit the mapping: " + missing);
      SDL_JoystickClose(j);
      return;
    }
    joystick = j;
    instance = SDL_JoystickInstanceID(j);
    state.connected = true;
    ++state.opens;
    std::snprintf(state.name.data(), state.name.size(), "%s", name ? name : "");
    state.axis_count = SDL_JoystickNumAxes(j);
    state.button_count = SDL_JoystickNumButtons(j);
    state.hat_count = SDL_JoystickNumHats(j);
    open_feedback();
    def.note(std::string("'") + state.name.data() + "' open; force feedback: " + feedback_kind_name(state.feedback));
  }

  void open_feedback() {
    state.feedback = FeedbackKind::none;
    if (!mapping.feedback.enabled) return;
    if (haptic_up && SDL_JoystickIsHaptic(joystick) == 1) {
      haptic = SDL_HapticOpenFromJoystick(joystick);
      if (haptic && (SDL_HapticQuery(haptic) & SDL_HAPTIC_CONSTANT)) {
        // The wheel's own centring spring would fight the simulated feel.
        if (SDL_HapticQuery(haptic) & SDL_HAPTIC_AUTOCENTER) SDL_HapticSetAutocenter(haptic, 0);
        if (SDL_HapticQuery(haptic) & SDL_HAPTIC_GAIN) SDL_HapticSetGain(haptic, 100);
        effect = {};
        effect.type = SDL_HAPTIC_CONSTANT;
        // SDL's direction is where the force comes from: from the right (+x) pushes the rim to the
        // left, so a positive level turns the wheel to the left like a positive wheel torque.
        effect.constant.direction.type = SDL_HAPTIC_CARTESIAN;
        effect.constant.direction.dir[0] = 1;
        effect.constant.length = SDL_HAPTIC_INFINITY;
        effect.constant.level = 0;
        effect_id = SDL_HapticNewEffect(haptic, &effect);
        if (effect_id >= 0 && SDL_HapticRunEffect(haptic, effect_id, 1) == 0) {
          state.feedback = FeedbackKind::haptic_constant;
          return;
        }
        def.note("haptic constant effect refused: " + sdl_error());
      }
      if (haptic) SDL_HapticClose(haptic);
      haptic = nullptr;
      effect_id = -1;
    }
    if (SDL_JoystickHasRumble(joystick)) state.feedback = FeedbackKind::rumble;
  }

  // `lost`: the device went away (counted, and the session goes to its safe state).
  void close_device(bool lost) {
    if (!joystick) return;
    send_level(0.0);
    if (haptic) {
      if (effect_id >= 0) SDL_HapticDestroyEffect(haptic, effect_id);
      SDL_HapticClose(haptic);
    }
    haptic = nullptr;
    effect_id = -1;
    SDL_JoystickClose(joystick);
    joystick = nullptr;
    instance = -1;
    const std::string name = state.name.data();
    const std::uint64_t opens = state.opens, losses = state.losses + (lost ? 1 : 0);
    const bool keyboard = state.keyboard_available;
    const std::uint64_t keys = state.keys_down;
    state = ControllerSnapshot{};
    state.opens = opens;
    state.losses = losses;
    state.keyboard_available = keyboard;
    state.keys_down = keys;
    if (lost) def.note("'" + name + "' lost: safe state until it returns");
  }

  void refresh_devices() {
    std::vector<DeviceInfo> list;
    for (int i = 0; i < SDL_NumJoysticks(); ++i) {
      DeviceInfo d;
      d.index = i;
      const char* n = SDL_JoystickNameForIndex(i);
      d.name = n ? n : "";
      if (SDL_Joystick* j = SDL_JoystickOpen(i)) {  // the open one is ref-counted, not reopened
        d.axes = SDL_JoystickNumAxes(j);
        d.buttons = SDL_JoystickNumButtons(j);
        d.hats = SDL_JoystickNumHats(j);
        d.rumble = SDL_JoystickHasRumble(j);
        d.haptic = haptic_up && SDL_JoystickIsHaptic(j) == 1;
        if (d.haptic && j == joystick) d.haptic_constant = state.feedback == FeedbackKind::haptic_constant;
        else if (d.haptic)
          if (SDL_Haptic* h = SDL_HapticOpenFromJoystick(j)) {
            d.haptic_constant = (SDL_HapticQuery(h) & SDL_HAPTIC_CONSTANT) != 0;
            SDL_HapticClose(h);
          }
        SDL_JoystickClose(j);
      }
      list.push_back(d);
    }
    std::lock_guard<std::mutex> lock(devices_mutex);
    devices = std::move(list);
  }

  // ---- the loop ----
  void on_event(const SDL_Event& e) {
    switch (e.type) {
      case SDL_JOYDEVICEADDED:
        try_open(e.jdevice.which);  // `which` is the device index here
        refresh_devices();
        break;
      case SDL_JOYDEVICEREMOVED:  // `which` is the instance id here
        if (joystick && e.jdevice.which == instance) {
          close_device(true);
          for (int i = 0; i < SDL_NumJoysticks() && !joystick; ++i) try_open(i);  // another matching one
        }
        refresh_devices();
        break;
      case SDL_KEYDOWN:
      case SDL_KEYUP: on_key(e.key); break;
      case SDL_WINDOWEVENT:
        // A key released while another window has the focus never reaches us: without this a
        // throttle key would stay held.
        if (e.window.event == SDL_WINDOWEVENT_FOCUS_LOST) state.keys_down = 0;
        if (e.window.event == SDL_WINDOWEVENT_CLOSE && window) {
          SDL_DestroyWindow(window);
          window = nullptr;
          state.keyboard_available = false;
          state.keys_down = 0;
          def.note("keyboard window closed: keyboard input unavailable");
        }
        break;
      default: break;
    }
  }

  void on_key(const SDL_KeyboardEvent& k) {
    if (!state.keyboard_available || k.repeat) return;
    const auto it = std::find(mapping.keys.begin(), mapping.keys.end(), k.keysym.sym);
    if (it == mapping.keys.end()) return;
    const std::uint64_t bit = std::uint64_t{1} << (it - mapping.keys.begin());
    if (k.state == SDL_PRESSED) state.keys_down |= bit;
    else state.keys_down &= ~bit;
  }

  void read_device() {
    if (!joystick) return;
    for (int i = 0; i < std::min(state.axis_count, ControllerSnapshot::kMaxAxes); ++i)
      state.axes[static_cast<std::size_t>(i)] = SDL_JoystickGetAxis(joystick, i);
    state.buttons = {};
    for (int i = 0; i < std::min(state.button_count, 128); ++i)
      if (SDL_JoystickGetButton(joystick, i)) state.buttons[static_cast<std::size_t>(i / 64)] |= std::uint64_t{1} << (i % 64);
    for (int i = 0; i < std::min(state.hat_count, ControllerSnapshot::kMaxHats); ++i)
      state.hats[static_cast<std::size_t>(i)] = SDL_JoystickGetHat(joystick, i);
  }

  void send_level(double level) {
    level = std::isfinite(level) ? std::clamp(level, -1.0, 1.0) : 0.0;
    state.feedback_level = level;
    if (state.feedback == FeedbackKind::haptic_constant) {
      effect.constant.level = static_cast<Sint16>(std::lround(level * 32767.0));
      SDL_HapticUpdateEffect(haptic, effect_id, &effect);
    } else if (state.feedback == FeedbackKind::rumble) {
      // Rumble has no direction: its strength follows the torque's size. Each command lasts
      // a little longer than the update period, so it stops by itself if updates stop.
      const auto strength = static_cast<Uint16>(std::lround(std::abs(level) * 65535.0));
      SDL_JoystickRumble(joystick, strength, strength, strength ? 100 : 0);
    }
  }

  void update_feedback(Clock::time_point now) {
    FeedbackRequest r;
    if (feedback_box.take(r)) request = r;
    const bool fresh = now - request.at <= std::chrono::duration<double>(def.feedback_stale_s);
    send_level(state.connected && fresh ? request.level : 0.0);
  }

  void run(std::promise<void>& ready) {
    try {
      init();
    } catch (...) {
      shutdown();
      ready.set_exception(std::current_exception());
      return;
    }
    refresh_devices();
    if (mapping.uses_controller() && SDL_NumJoysticks() == 0)
      def.note("no game controller or wheel found yet (a session stays in its safe state until one is plugged in)");
    mailbox.publish(state);
    ready.set_value();
    const auto pump = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(def.pump_period_s));
    const auto ffb = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(mapping.feedback.update_period_s));
    auto next_ffb = Clock::now();
    for (auto next = Clock::now(); running.load(); next += pump) {
      SDL_Event e;
      while (SDL_PollEvent(&e)) on_event(e);  // SDL_PollEvent pumps: joystick updates happen here
      read_device();
      const auto now = Clock::now();
      if (now >= next_ffb) {
        update_feedback(now);
        next_ffb = now + ffb;
      }
      mailbox.publish(state);
      if (next < now - pump) next = now;  // after a stall, no burst of catch-up pumps
      std::this_thread::sleep_until(next + pump);
    }
    shutdown();
  }

  ControllerMapping mapping;
  ControllerLinkDef def;
  LatestMailbox<ControllerSnapshot> mailbox;
  LatestMailbox<FeedbackRequest> feedback_box;
  FeedbackRequest request;
  std::atomic<bool> running{true};
  std::thread thread;
  std::mutex devices_mutex;
  std::vector<DeviceInfo> devices;

  // SDL thread only:
  ControllerSnapshot state;
  bool joystick_up = false, haptic_up = false, video_up = false;
  SDL_Joystick* joystick = nullptr;
  SDL_JoystickID instance = -1;
  SDL_Haptic* haptic = nullptr;
  SDL_HapticEffect effect{};
  int effect_id = -1;
  SDL_Window* window = nullptr;
};

ControllerLink::ControllerLink(const ControllerMapping& mapping, ControllerLinkDef def)
    : io_(std::make_unique<IoSide>(mapping, std::move(def))) {
  if (mapping.keys.size() > 64) throw InputError(mapping.file, 0, 0, "more than 64 distinct keys mapped");
  std::promise<void> ready;
  std::future<void> started = ready.get_future();
  io_->thread = std::thread([this, &ready] { io_->run(ready); });
  try {
    started.get();
  } catch (...) {
    io_->thread.join();
    throw;
  }
  io_->mailbox.take(current_);
  if (!mapping.uses_controller() && !current_.keyboard_available) {
    io_->running = false;
    io_->thread.join();
    throw InputError(mapping.file, 1, 1, "maps only the keyboard, and keyboard input is unavailable (no window)");
  }
}

ControllerLink::~ControllerLink() {
  io_->running = false;
  io_->thread.join();
}

const ControllerSnapshot& ControllerLink::latest() {
  io_->mailbox.take(current_);
  return current_;
}

void ControllerLink::set_feedback_level(double level) { io_->feedback_box.publish({level, Clock::now()}); }

std::vector<DeviceInfo> ControllerLink::devices() {
  std::lock_guard<std::mutex> lock(io_->devices_mutex);
  return io_->devices;
}

}  // namespace cabsim::cab
