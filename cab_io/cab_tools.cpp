#include "cab_io/cab_tools.hpp"

#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <istream>
#include <mutex>
#include <ostream>
#include <sstream>
#include <thread>

#include "cab_io/cab_link.hpp"
#include "cab_io/link_transport.hpp"
#include "sim/core/driver_input.hpp"
#include "sim/core/error.hpp"
#include "sim/core/mailbox.hpp"
#include "sim/core/scripted_inputs.hpp"

namespace cabsim::cab {

namespace {

using SteadyClock = std::chrono::steady_clock;

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ' || s.back() == '\t')) s.pop_back();
  std::size_t start = 0;
  while (start < s.size() && (s[start] == ' ' || s[start] == '\t')) ++start;
  return s.substr(start);
}

int counts(double v, int full) { return static_cast<int>(std::lround(v * full)); }

// The DriverInput a cab would send as raw counts (the inverse of an identity calibration).
CabInFrame to_frame(const DriverInput& in) {
  CabInFrame f;
  f.steer = counts(in.steer, kSteerRawMax);
  f.throttle = counts(in.throttle, kPedalRawMax);
  f.brake = counts(in.brake, kPedalRawMax);
  f.clutch = counts(in.clutch, kPedalRawMax);
  f.gear = in.gear;
  f.buttons = in.buttons;
  return f;
}

struct ButtonName {
  const char* name;
  CabButton button;
};
constexpr ButtonName kButtons[] = {
    {"handbrake", CabButton::handbrake},           {"ignition", CabButton::ignition},
    {"starter", CabButton::starter},               {"horn", CabButton::horn},
    {"indicator_left", CabButton::indicator_left}, {"indicator_right", CabButton::indicator_right},
    {"headlights", CabButton::headlights},         {"differential_lock", CabButton::differential_lock},
    {"low_range", CabButton::low_range},           {"emergency_stop", CabButton::emergency_stop},
};

// Prints each $CABOUT line as it arrives, marking the ones that fail to parse.
class CaboutPrinter {
public:
  explicit CaboutPrinter(std::ostream& out) : out_(out) {}
  void feed(const char* d, std::size_t n) {
    assembler_.feed(
        d, n,
        [&](std::string_view line) {
          CabOutFrame f;
          const LineError e = parse_cabout(line, f);
          out_ << line;
          if (e != LineError::none) out_ << "  # bad: " << describe(e);
          out_ << '\n' << std::flush;
        },
        [&](LineError e) { out_ << "# bad: " << describe(e) << '\n' << std::flush; });
  }

private:
  std::ostream& out_;
  LineAssembler assembler_;
};

TransportDef cab_end() {
  TransportDef def;
  def.udp_role = UdpRole::connect;
  return def;
}

void send_frame(LinkTransport& link, CabInFrame f, std::uint16_t& seq) {
  f.seq = seq++;
  link.send(encode_cabin(f) + "\r\n");
}

// One typed command; returns false for `quit`. Errors go to `err` and change nothing.
bool apply_command(const std::string& line, DriverInput& state, std::ostream& err) {
  std::istringstream words(line);
  std::string cmd, arg;
  words >> cmd >> arg;
  if (cmd.empty() || cmd[0] == '#') return true;
  if (cmd == "quit" || cmd == "exit") return false;
  auto number = [&](double lo, double hi, double& out) {
    double v = 0.0;
    const auto [p, ec] = std::from_chars(arg.data(), arg.data() + arg.size(), v);
    if (arg.empty() || ec != std::errc() || p != arg.data() + arg.size() || !std::isfinite(v) || v < lo || v > hi) {
      err << "cab-sim: '" << cmd << "' takes a number in [" << lo << ", " << hi << "], got '" << arg << "'\n";
      return;
    }
    out = v;
  };
  if (cmd == "steer") return number(-1.0, 1.0, state.steer), true;
  if (cmd == "throttle") return number(0.0, 1.0, state.throttle), true;
  if (cmd == "brake") return number(0.0, 1.0, state.brake), true;
  if (cmd == "clutch") return number(0.0, 1.0, state.clutch), true;
  if (cmd == "gear") {
    double g = state.gear;
    number(-1.0, 9.0, g);
    if (g == std::floor(g)) state.gear = static_cast<int>(g);
    return true;
  }
  if (cmd == "press" || cmd == "release" || cmd == "toggle") {
    for (const auto& b : kButtons)
      if (arg == b.name) {
        state.set(b.button, cmd == "press" || (cmd == "toggle" && !state.pressed(b.button)));
        return true;
      }
    std::vector<std::string> names;
    for (const auto& b : kButtons) names.emplace_back(b.name);
    err << "cab-sim: unknown button '" << arg << "'" << did_you_mean(arg, names) << '\n';
    return true;
  }
  err << "cab-sim: unknown command '" << cmd
      << "' (steer X, throttle X, brake X, clutch X, gear N, press|release|toggle BUTTON, quit)\n";
  return true;
}

std::uint64_t run_script(const std::vector<ScriptRow>& rows, LinkTransport& link, double rate_hz) {
  const auto period = std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
  const auto start = SteadyClock::now();
  std::uint16_t seq = 0;
  std::uint64_t sent = 0;
  std::size_t row = 0;
  for (auto next = start;; next += period) {
    std::this_thread::sleep_until(next);
    const double t = std::chrono::duration<double>(next - start).count();
    while (row + 1 < rows.size() && rows[row + 1].t <= t) ++row;  // values hold until the next row
    send_frame(link, rows[row].frame, seq);
    ++sent;
    if (t >= rows.back().t) return sent;
  }
}

std::uint64_t run_interactive(LinkTransport& link, double rate_hz, std::istream& in, std::ostream& err) {
  LatestMailbox<CabInFrame> latest;
  DriverInput state;
  state.gear = 0;
  latest.publish(to_frame(state));
  std::atomic<bool> running{true};
  std::atomic<std::uint64_t> sent{0};
  std::uint16_t seq = 0;  // the sender thread's until it is joined
  std::thread sender([&] {
    const auto period = std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
    CabInFrame frame;
    for (auto next = SteadyClock::now(); running; next += period) {
      latest.take(frame);
      send_frame(link, frame, seq);
      ++sent;
      std::this_thread::sleep_until(next + period);
    }
  });
  err << "cab-sim: sending; commands: steer X, throttle X, brake X, clutch X, gear N, press|release|toggle BUTTON, quit\n";
  for (std::string line; std::getline(in, line);) {
    if (!apply_command(trim(line), state, err)) break;
    latest.publish(to_frame(state));
  }
  running = false;
  sender.join();
  send_frame(link, to_frame(state), seq);  // the last command typed always goes out
  return sent + 1;
}

}  // namespace

std::vector<ScriptRow> read_scripted_inputs(const std::filesystem::path& path) {
  std::vector<ScriptRow> rows;
  for (const ScriptedRow& r : load_scripted_inputs(path)) rows.push_back({r.t, to_frame(r.input)});
  return rows;
}

std::uint64_t run_cab_sim(const CabSimOptions& options, std::istream& in, std::ostream& out, std::ostream& err) {
  if (!(options.rate_hz >= 1.0 && options.rate_hz <= 1000.0))
    throw InputError("--rate must be in [1, 1000] lines per second");
  std::vector<ScriptRow> rows;
  if (!options.csv.empty()) rows = read_scripted_inputs(options.csv);  // before opening anything
  CaboutPrinter printer(out);
  LinkTransport link(parse_link_uri(options.to), cab_end(), [&](const char* d, std::size_t n) { printer.feed(d, n); });
  link.start();
  const std::uint64_t sent = rows.empty() ? run_interactive(link, options.rate_hz, in, err) : run_script(rows, link, options.rate_hz);
  std::this_thread::sleep_for(std::chrono::duration<double>(options.linger_s));
  link.stop();
  err << "cab-sim: sent " << sent << " $CABIN lines\n";
  return sent;
}

void run_calibrate_inputs(const CalibrateInputsOptions& options, std::ostream& out) {
  if (!(options.rate_hz >= 0.5 && options.rate_hz <= 100.0)) throw InputError("--rate must be in [0.5, 100] per second");
  if (!(options.duration_s >= 0.0)) throw InputError("--duration must be >= 0 s");
  const CabInputCalibration cal = load_cab_input_calibration(options.calibration);
  CabLink link(parse_link_uri(options.from), CabLinkDef{cal.safe_state.link_timeout_s, 0.5});
  out << "# raw counts from the cab | calibrated with " << options.calibration.string() << '\n'
      << "#  link   seq | steer_raw thr_raw brk_raw clu_raw gear buttons |  steer   thr   brk   clu | ok bad gaps\n";
  const auto period = std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(1.0 / options.rate_hz));
  const auto start = SteadyClock::now();
  for (auto next = start + period;; next += period) {
    std::this_thread::sleep_until(next);
    const CabLinkSnapshot& s = link.latest();
    const DriverInput c = calibrate(cal, s.frame);
    char text[192];
    std::snprintf(text, sizeof text, "%6s %5u | %9d %7d %7d %7d %4d %7X | %+6.3f %5.3f %5.3f %5.3f | %llu %llu %llu",
                  !s.port_open ? "gone" : s.link_ok ? "ok" : s.has_frame ? "lost" : "wait", s.frame.seq, s.frame.steer,
                  s.frame.throttle, s.frame.brake, s.frame.clutch, s.frame.gear, s.frame.buttons, c.steer, c.throttle,
                  c.brake, c.clutch, static_cast<unsigned long long>(s.stats.lines_ok),
                  static_cast<unsigned long long>(s.stats.lines_bad), static_cast<unsigned long long>(s.stats.seq_gaps));
    out << text << '\n' << std::flush;
    if (options.duration_s > 0.0 && std::chrono::duration<double>(next - start).count() >= options.duration_s) return;
  }
}

}  // namespace cabsim::cab
