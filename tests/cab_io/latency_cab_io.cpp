// Latency from the last byte of a $CABIN line leaving the cab's end to the input being applied:
// a simulation loop paced at 1 kHz by the session's own RealTimePacer samples the cab's
// InputSource before every tick, as a session with a cab does (InputSource::sampled_every_tick),
// and a line counts as applied at the first tick whose sample carries it. The loop runs at the
// session's real-time priority (SCHED_FIFO 20) when it may, as a real-time session does, and on
// the ordinary scheduler: both are printed, measured in the same run. The cab's end writes
// lines at random moments (1 to 4 ms apart, unrelated to the ticks), over loopback UDP and over a
// pseudo-terminal. Prints JSON: median, p99 and max in microseconds, the goal (one tick + 1 ms),
// and the pacing loop's own wake-up lateness (the part the operating system adds).
#include <pty.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "cab_io/cab_input_source.hpp"
#include "cab_io/cab_link.hpp"
#include "sim/core/pacer.hpp"

using namespace cabsim;
using namespace cabsim::cab;
using Clock = std::chrono::steady_clock;

namespace {

constexpr double kTickS = 0.001;

struct Figures {
  double median_us = 0, p99_us = 0, max_us = 0;
  int samples = 0, lost = 0;
  LatenessFigures pacing;
  bool realtime_priority = false;
};

// The simulation side: samples before every tick; notes when each sequence number first shows.
void simulate(CabLink& link, std::vector<Clock::time_point>& applied, std::atomic<bool>& stop, Figures& f, int priority_level) {
  std::optional<RealTimePriority> priority;
  if (priority_level > 0) priority.emplace(priority_level);
  f.realtime_priority = priority && priority->active();
  CabInputSource source(link, CabInputCalibration{});
  RealTimePacer pacer;
  int last_seq = -1;
  for (std::int64_t tick = 0; !stop.load(std::memory_order_relaxed); ++tick) {
    pacer.wait_until(static_cast<double>(tick) * kTickS);
    source.sample(static_cast<double>(tick) * kTickS);
    const CabLinkSnapshot& s = source.last_snapshot();
    if (s.has_frame && s.frame.seq != last_seq) {
      last_seq = s.frame.seq;
      if (static_cast<std::size_t>(last_seq) < applied.size() && applied[last_seq] == Clock::time_point{})
        applied[last_seq] = Clock::now();
    }
  }
  f.pacing = pacer.lateness();
}

Figures measure(CabLink& link, const std::function<void(const std::string&)>& write, int samples, int priority) {
  const int warm_up = 50, total = samples + warm_up;
  std::vector<Clock::time_point> written(total), applied(total);
  std::atomic<bool> stop{false};
  Figures f;
  std::thread sim([&] { simulate(link, applied, stop, f, priority); });
  std::mt19937 random(12345);
  std::uniform_int_distribution<int> gap_us(1000, 4000);
  for (int i = 0; i < total; ++i) {
    const std::string line = encode_cabin({static_cast<std::uint16_t>(i), i % 10000, 0, 0, 0, 1, 0}) + "\r\n";
    write(line);
    written[i] = Clock::now();  // the write has returned: the last byte has left the cab's end
    std::this_thread::sleep_for(std::chrono::microseconds(gap_us(random)));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  stop = true;
  sim.join();
  std::vector<double> us;
  for (int i = warm_up; i < total; ++i) {
    if (applied[i] == Clock::time_point{}) {  // overtaken by the next line before a tick saw it, or lost
      ++f.lost;
      continue;
    }
    us.push_back(std::max(0.0, std::chrono::duration<double, std::micro>(applied[i] - written[i]).count()));
  }
  std::sort(us.begin(), us.end());
  f.samples = static_cast<int>(us.size());
  if (us.empty()) return f;
  f.median_us = us[us.size() / 2];
  f.p99_us = us[us.size() * 99 / 100];
  f.max_us = us.back();
  return f;
}

void print(const char* name, const Figures& f, bool last) {
  std::printf(
      "  \"%s\": {\"samples\": %d, \"not_applied\": %d, \"median_us\": %.1f, \"p99_us\": %.1f, \"max_us\": %.1f, "
      "\"tick_wake_p99_us\": %.1f, \"tick_wake_max_us\": %.1f, \"realtime_priority\": %s}%s\n",
      name, f.samples, f.lost, f.median_us, f.p99_us, f.max_us, f.pacing.p99_ms * 1e3, f.pacing.max_ms * 1e3,
      f.realtime_priority ? "true" : "false", last ? "" : ",");
}

}  // namespace

int main(int argc, char** argv) {
  const int samples = argc > 1 ? std::max(100, std::atoi(argv[1])) : 2000;
  std::printf("{\n  \"tick_s\": %.3f,\n  \"goal_us\": %.0f,\n", kTickS, (kTickS + 1e-3) * 1e6);
  for (int priority : {0, 20}) {
    const std::string suffix = priority > 0 ? "_realtime_priority" : "_ordinary_scheduler";
    CabLink udp_link(parse_link_uri("udp:127.0.0.1:0"));
    LinkTransport udp_cab(parse_link_uri("udp:127.0.0.1:" + std::to_string(udp_link.local_port())),
                          TransportDef{UdpRole::connect}, {});
    udp_cab.start();
    // The cab's send goes through its own I/O thread, and the clock starts when send() returns,
    // so this includes that hand-over too (an upper bound on the cab side).
    const Figures udp = measure(udp_link, [&](const std::string& s) { udp_cab.send(s); }, samples, priority);

    int master = -1, slave = -1;
    char name[128];
    if (openpty(&master, &slave, name, nullptr, nullptr) != 0) return 1;
    CabLink serial_link(parse_link_uri(std::string("serial:") + name + "@115200"));
    const Figures serial = measure(serial_link, [&](const std::string& s) {
      if (::write(master, s.data(), s.size()) != static_cast<ssize_t>(s.size())) std::perror("write");
    }, samples, priority);
    ::close(master);
    ::close(slave);
    print(("udp_loopback" + suffix).c_str(), udp, false);
    print(("serial_pty" + suffix).c_str(), serial, priority > 0);
  }
  std::printf("}\n");
  return 0;
}
