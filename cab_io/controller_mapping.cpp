#include "cab_io/controller_mapping.hpp"

#include <algorithm>

#include <SDL2/SDL_joystick.h>
#include <SDL2/SDL_keyboard.h>

namespace cabsim::cab {

namespace {

constexpr const char* kActionNames[kControlActionCount] = {
    "handbrake", "ignition", "starter", "horn", "indicator_left", "indicator_right", "headlights",
    "differential_lock", "low_range", "emergency_stop", "gear_up", "gear_down", "gear_neutral",
    "gear_reverse", "gear_1", "gear_2", "gear_3", "gear_4", "gear_5", "gear_6", "gear_7", "gear_8",
    "gear_9", "steer_left", "steer_right", "throttle", "brake", "clutch"};

constexpr double kSdlAxisMin = -32768.0;
constexpr double kSdlAxisMax = 32767.0;

int line_of(const ConfigTable& t, const std::string& key) {
  const toml::node* node = t.raw().get(key);
  return node ? static_cast<int>(node->source().begin.line) : static_cast<int>(t.raw().source().begin.line);
}

std::optional<AxisBinding> read_axis(const ConfigTable& axes, const char* key, bool bipolar, ChannelCalibration defaults) {
  const auto t = axes.table_if(key);
  if (!t) return std::nullopt;
  AxisBinding b;
  b.axis = static_cast<int>(t->integer("axis", 0, 63));
  b.line = line_of(*t, "axis");
  ChannelCalibration& c = b.calibration;
  const Range raw = Range::between(kSdlAxisMin, kSdlAxisMax);
  c.raw_min = t->real("raw_min", raw, defaults.raw_min);
  c.raw_max = t->real("raw_max", raw, defaults.raw_max);
  if (c.raw_max <= c.raw_min)
    t->fail("raw_max", "must be greater than raw_min; use invert = true for an axis that reads the other way");
  if (bipolar) {
    c.raw_center = t->real("raw_center", raw, 0.5 * (c.raw_min + c.raw_max));
    if (c.raw_center <= c.raw_min || c.raw_center >= c.raw_max)
      t->fail("raw_center", "must lie strictly between raw_min and raw_max");
  }
  c.dead_zone = t->real("dead_zone", Range::between(0.0, 0.5), defaults.dead_zone);
  c.curve = t->real("curve", Range::between(0.2, 5.0), defaults.curve);
  c.invert = t->boolean("invert", defaults.invert);
  t->finish();
  return b;
}

bool is_keyboard_only(ControlAction a) { return a >= ControlAction::steer_left; }
bool is_h_slot(ControlAction a) { return a >= ControlAction::gear_reverse && a <= ControlAction::gear_9; }

BindingMode read_mode(const ConfigTable& t, ControlAction action) {
  const std::string mode = t.choice("mode", {"hold", "toggle"}, std::string("hold"));
  if (mode == "toggle" && !is_cab_button(action))
    t.fail("mode", std::string("'toggle' is only for the cab's buttons, not for '") + action_name(action) + "'");
  return mode == "toggle" ? BindingMode::toggle : BindingMode::hold;
}

std::uint8_t read_hat_direction(const ConfigTable& t) {
  const std::string d = t.choice("direction", {"up", "right", "down", "left"});
  return d == "up" ? SDL_HAT_UP : d == "right" ? SDL_HAT_RIGHT : d == "down" ? SDL_HAT_DOWN : SDL_HAT_LEFT;
}

// [buttons]: action = INDEX, or action = { button = N [, mode] } / { hat = N, direction = "up" [, mode] }.
void read_buttons(const ConfigTable& root, ControllerMapping& m) {
  const auto t = root.table_if("buttons");
  if (!t) return;
  for (int i = 0; i < kControlActionCount; ++i) {
    const auto action = static_cast<ControlAction>(i);
    const std::string key = action_name(action);
    const toml::node* node = t->raw().get(key);
    if (!t->has(key)) continue;
    if (is_keyboard_only(action))
      t->fail(key, "analogue controls come from [axes]; '" + key + "' is only for [keyboard.keys]");
    ButtonBinding b;
    b.action = action;
    b.line = line_of(*t, key);
    if (node->is_integer()) {
      b.index = static_cast<int>(t->integer(key, 0, 127));
    } else if (node->is_table()) {
      const ConfigTable e = t->table(key);
      if (e.has("button") == e.has("hat")) e.fail(e.has("button") ? "hat" : "button", "give either 'button' or 'hat'");
      if (e.has("button")) {
        b.index = static_cast<int>(e.integer("button", 0, 127));
      } else {
        b.source = ButtonBinding::Source::hat;
        b.index = static_cast<int>(e.integer("hat", 0, 7));
        b.hat_mask = read_hat_direction(e);
      }
      b.mode = read_mode(e, action);
      e.finish();
    } else {
      t->fail(key, "expected a button index or { button = N } / { hat = N, direction = \"up\" }");
    }
    m.bindings.push_back(b);
  }
  t->finish();
}

int key_slot(ControllerMapping& m, SDL_Keycode code, const std::string& name) {
  const auto it = std::find(m.keys.begin(), m.keys.end(), code);
  if (it != m.keys.end()) return static_cast<int>(it - m.keys.begin());
  m.keys.push_back(code);
  m.key_names.push_back(name);
  return static_cast<int>(m.keys.size()) - 1;
}

// [keyboard.keys]: action = "Key Name" (SDL's names: "Left", "Up", "Space", "H"), or
// action = { key = "L", mode = "toggle" }.
void read_keys(const ConfigTable& keys, ControllerMapping& m) {
  for (int i = 0; i < kControlActionCount; ++i) {
    const auto action = static_cast<ControlAction>(i);
    const std::string key = action_name(action);
    if (!keys.has(key)) continue;
    const toml::node* node = keys.raw().get(key);
    std::optional<ConfigTable> entry;
    if (node->is_table()) entry = keys.table(key);
    const ConfigTable& from = entry ? *entry : keys;
    const std::string field = entry ? "key" : key;
    const std::string name = from.string(field);
    const SDL_Keycode code = SDL_GetKeyFromName(name.c_str());
    if (code == SDLK_UNKNOWN) from.fail(field, "'" + name + "' is not a key name SDL knows (e.g. \"Left\", \"Up\", \"Space\", \"A\", \"Return\")");
    ButtonBinding b;
    b.action = action;
    b.source = ButtonBinding::Source::key;
    b.index = key_slot(m, code, name);
    b.line = line_of(keys, key);
    if (entry) {
      b.mode = read_mode(*entry, action);
      entry->finish();
    }
    m.bindings.push_back(b);
  }
  keys.finish();
}

void read_keyboard(const ConfigTable& root, ControllerMapping& m) {
  const auto t = root.table_if("keyboard");
  if (!t) return;
  KeyboardDef& k = m.keyboard;
  const KeyboardDef d;
  k.enabled = t->boolean("enabled", true);
  const Range rate = Range::between(0.1, 100.0);
  k.steer_rate_per_s = t->real("steer_rate_per_s", rate, d.steer_rate_per_s);
  k.steer_return_per_s = t->real("steer_return_per_s", rate, d.steer_return_per_s);
  k.pedal_rise_per_s = t->real("pedal_rise_per_s", rate, d.pedal_rise_per_s);
  k.pedal_fall_per_s = t->real("pedal_fall_per_s", rate, d.pedal_fall_per_s);
  if (const auto keys = t->table_if("keys")) read_keys(*keys, m);
  t->finish();
}

void read_feedback(const ConfigTable& root, ControllerMapping& m) {
  const auto t = root.table_if("force_feedback");
  if (!t) return;
  FeedbackDef& f = m.feedback;
  const FeedbackDef d;
  f.enabled = t->boolean("enabled", d.enabled);
  f.max_torque_nm = t->real("max_torque_nm", Range::between(0.1, 100.0), d.max_torque_nm);
  f.torque_rate_nm_per_s = t->real("torque_rate_nm_per_s", Range::between(0.1, 10000.0), d.torque_rate_nm_per_s);
  f.gain = t->real("gain", Range::between(0.0, 1.0), d.gain);
  f.invert = t->boolean("invert", d.invert);
  t->finish();
}

void read_axes(const ConfigTable& root, ControllerMapping& m) {
  const auto t = root.table_if("axes");
  if (!t) return;
  const ChannelCalibration bipolar{kSdlAxisMin, kSdlAxisMax, 0.0, 0.02, 1.0, false};
  const ChannelCalibration pedal{kSdlAxisMin, kSdlAxisMax, 0.0, 0.02, 1.0, false};
  if (auto b = read_axis(*t, "steer", true, bipolar)) m.steer = *b;
  if (auto b = read_axis(*t, "throttle", false, pedal)) m.throttle = *b;
  if (auto b = read_axis(*t, "brake", false, pedal)) m.brake = *b;
  if (auto b = read_axis(*t, "clutch", false, pedal)) m.clutch = *b;
  if (auto b = read_axis(*t, "pedals", true, bipolar)) m.pedals = *b;
  if (m.pedals.axis >= 0 && (m.throttle.axis >= 0 || m.brake.axis >= 0))
    t->fail("pedals", "a combined pedal axis replaces [axes.throttle] and [axes.brake]; give one or the other");
  t->finish();
}

}  // namespace

const char* action_name(ControlAction a) { return kActionNames[static_cast<int>(a)]; }
bool is_cab_button(ControlAction a) { return a <= ControlAction::emergency_stop; }
CabButton cab_button_of(ControlAction a) { return static_cast<CabButton>(1u << static_cast<unsigned>(a)); }

bool ControllerMapping::uses_controller() const {
  if (steer.axis >= 0 || throttle.axis >= 0 || brake.axis >= 0 || clutch.axis >= 0 || pedals.axis >= 0) return true;
  return std::any_of(bindings.begin(), bindings.end(), [](const ButtonBinding& b) { return b.source != ButtonBinding::Source::key; });
}

bool ControllerMapping::uses_h_shifter() const {
  return std::any_of(bindings.begin(), bindings.end(), [](const ButtonBinding& b) { return is_h_slot(b.action); });
}

ControllerMapping read_controller_mapping(const TomlDocument& doc) {
  const ConfigTable root = ConfigTable::root(doc);
  ControllerMapping m;
  m.file = doc.file;
  if (const auto d = root.table_if("device")) {
    m.device_name = d->string("name", "");
    d->finish();
  }
  read_axes(root, m);
  read_buttons(root, m);
  read_keyboard(root, m);
  if (const auto g = root.table_if("gears")) {
    m.max_gear = static_cast<int>(g->integer("max_gear", 1, 9, m.max_gear));
    m.start_gear = static_cast<int>(g->integer("start_gear", -1, m.max_gear, m.start_gear));
    g->finish();
  }
  if (const auto s = root.table_if("safe_state")) {
    m.safe_state.brake_ramp_s = s->real("brake_ramp_s", Range::between(0.0, 10.0), m.safe_state.brake_ramp_s);
    m.safe_state.throttle_release = s->real("throttle_release", Range::between(0.0, 0.5), m.safe_state.throttle_release);
    s->finish();
  }
  read_feedback(root, m);
  root.finish();
  if (!m.uses_controller() && !m.keyboard.enabled)
    throw InputError(doc.file, 1, 1, "maps nothing: give [axes]/[buttons] for a controller or [keyboard] keys");
  return m;
}

ControllerMapping load_controller_mapping(const std::filesystem::path& path) {
  return read_controller_mapping(read_toml_file(path));
}

}  // namespace cabsim::cab
