// Latency from the last byte of a $CABIN line leaving the cab's end to the frame being visible to
// the simulation thread (CabLink::latest()), over loopback UDP and a pseudo-terminal. Prints JSON
// with median and p99 in microseconds. The session samples its input once per external step, so
// the input is applied at the next sample after this.
#include <pty.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "cab_io/cab_link.hpp"

using namespace cabsim::cab;
using Clock = std::chrono::steady_clock;

namespace {

struct Figures {
  double median_us, p99_us, max_us;
  int samples;
};

Figures measure(CabLink& link, const std::function<void(const std::string&)>& write, int samples) {
  std::vector<double> us;
  us.reserve(static_cast<std::size_t>(samples));
  for (int i = 0; i < samples + 50; ++i) {
    const auto seq = static_cast<std::uint16_t>(i);
    const std::string line = encode_cabin({seq, i % 10000, 0, 0, 0, 1, 0}) + "\r\n";
    write(line);
    const auto t0 = Clock::now();
    while (link.latest().frame.seq != seq || !link.latest().has_frame) {
      if (Clock::now() - t0 > std::chrono::seconds(1)) break;  // a lost datagram: count it as 1 s
    }
    const double d = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    if (i >= 50) us.push_back(d);  // the first lines warm caches and threads up
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  std::sort(us.begin(), us.end());
  return {us[us.size() / 2], us[us.size() * 99 / 100], us.back(), samples};
}

void print(const char* name, const Figures& f, bool last) {
  std::printf("  \"%s\": {\"samples\": %d, \"median_us\": %.1f, \"p99_us\": %.1f, \"max_us\": %.1f}%s\n", name,
              f.samples, f.median_us, f.p99_us, f.max_us, last ? "" : ",");
}

}  // namespace

int main() {
  const int samples = 2000;
  CabLink udp_link(parse_link_uri("udp:127.0.0.1:0"));
  LinkTransport udp_cab(parse_link_uri("udp:127.0.0.1:" + std::to_string(udp_link.local_port())),
                        TransportDef{UdpRole::connect}, {});
  udp_cab.start();
  // The cab's send goes through its own I/O thread; the clock starts when send() is called,
  // so this includes that hand-over too (an upper bound on the cab side).
  const Figures udp = measure(udp_link, [&](const std::string& s) { udp_cab.send(s); }, samples);

  int master = -1, slave = -1;
  char name[128];
  if (openpty(&master, &slave, name, nullptr, nullptr) != 0) return 1;
  CabLink serial_link(parse_link_uri(std::string("serial:") + name + "@115200"));
  const Figures serial = measure(serial_link, [&](const std::string& s) {
    if (::write(master, s.data(), s.size()) != static_cast<ssize_t>(s.size())) std::perror("write");
  }, samples);
  ::close(master);
  ::close(slave);

  std::printf("{\n");
  print("udp_loopback", udp, false);
  print("serial_pty", serial, true);
  std::printf("}\n");
  return 0;
}
