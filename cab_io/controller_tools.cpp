#include "cab_io/controller_tools.hpp"

#include <chrono>
#include <cstdio>
#include <ostream>
#include <string>
#include <thread>

#include "cab_io/controller_input_source.hpp"
#include "sim/core/error.hpp"

namespace cabsim::cab {

using SteadyClock = std::chrono::steady_clock;

void print_devices(const std::vector<DeviceInfo>& devices, std::ostream& out) {
  if (devices.empty()) out << "# no game controller or wheel found (plugged in? permission on /dev/input/event*?)\n";
  for (const DeviceInfo& d : devices) {
    out << "# device " << d.index << ": '" << d.name << "'  " << d.axes << " axes, " << d.buttons << " buttons, " << d.hats
        << " hats; force feedback: "
        << (d.haptic_constant ? "haptic constant force" : d.haptic ? "haptic (no constant effect)" : d.rumble ? "rumble" : "none")
        << '\n';
  }
}

std::string live_line(const ControllerSnapshot& s, const DriverInput& m) {
  std::string line = s.connected ? "ok  " : "gone";
  char text[96];
  line += " | axes";
  for (int i = 0; i < std::min(s.axis_count, ControllerSnapshot::kMaxAxes); ++i) {
    std::snprintf(text, sizeof text, " %d:%+6d", i, s.axes[static_cast<std::size_t>(i)]);
    line += text;
  }
  line += " | buttons";
  for (int i = 0; i < std::min(s.button_count, 128); ++i)
    if (s.button(i)) line += " " + std::to_string(i);
  line += " | hats";
  for (int i = 0; i < std::min(s.hat_count, ControllerSnapshot::kMaxHats); ++i) {
    std::snprintf(text, sizeof text, " %d:%X", i, s.hats[static_cast<std::size_t>(i)]);
    line += text;
  }
  if (s.keyboard_available) {
    std::snprintf(text, sizeof text, " | keys %llX", static_cast<unsigned long long>(s.keys_down));
    line += text;
  }
  std::snprintf(text, sizeof text, " | steer %+6.3f thr %5.3f brk %5.3f clu %5.3f gear %d buttons %X", m.steer,
                m.throttle, m.brake, m.clutch, m.gear, m.buttons);
  line += text;
  return line;
}

void run_calibrate_controller(const CalibrateControllerOptions& options, std::ostream& out) {
  if (!(options.rate_hz >= 0.5 && options.rate_hz <= 100.0)) throw InputError("--rate must be in [0.5, 100] per second");
  if (!(options.duration_s >= 0.0)) throw InputError("--duration must be >= 0 s");
  const ControllerMapping mapping = load_controller_mapping(options.mapping);
  ControllerLinkDef def;
  def.allow_window = options.allow_window;
  ControllerLink link(mapping, def);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the devices present at start arrive as events
  print_devices(link.devices(), out);
  if (options.list_only) return;
  ControllerMapper mapper(mapping);
  out << "# live raw values | mapped with " << options.mapping.string()
      << (mapping.device_name.empty() ? "" : " (device name containing '" + mapping.device_name + "')") << '\n';
  const auto period = std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(1.0 / options.rate_hz));
  const auto start = SteadyClock::now();
  for (auto next = start + period;; next += period) {
    std::this_thread::sleep_until(next);
    const double t = std::chrono::duration<double>(next - start).count();
    const ControllerSnapshot& s = link.latest();
    out << live_line(s, mapper.map(s, t)) << '\n' << std::flush;
    if (options.duration_s > 0.0 && t >= options.duration_s) return;
  }
}

}  // namespace cabsim::cab
