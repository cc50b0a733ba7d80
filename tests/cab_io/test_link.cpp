// The cab link with real sockets and a pseudo-terminal as the serial cable, in real time:
// UDP and serial reception, the link timeout, $CABOUT going back, a serial device that vanishes
// and returns, and the whole chain sender -> CabLink -> CabInputSource through a lost link.
#include <gtest/gtest.h>

#include <pty.h>
#include <unistd.h>

#include <fcntl.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "cab_io/cab_input_source.hpp"
#include "cab_io/cab_link.hpp"
#include "sim/core/error.hpp"
#include "tests/support/test_support.hpp"

using cabsim::test::wait_until;

using namespace cabsim;
using namespace cabsim::cab;
using namespace std::chrono_literals;

namespace {

// A pty pair: the test holds the master (the cab's end of the cable) and keeps the slave open so
// the master never reads EIO while the link re-opens the slave.
struct Pty {
  int master = -1, slave = -1;
  std::string name;
  Pty() {
    char buffer[128];
    if (openpty(&master, &slave, buffer, nullptr, nullptr) != 0) throw std::runtime_error("openpty failed");
    name = buffer;
    ::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK);  // the test polls it
  }
  ~Pty() { close_both(); }
  void close_both() {
    if (master >= 0) ::close(master);
    if (slave >= 0) ::close(slave);
    master = slave = -1;
  }
  void write_all(const std::string& s) const {
    std::size_t at = 0;
    while (at < s.size()) {
      const ssize_t n = ::write(master, s.data() + at, s.size() - at);
      if (n <= 0) throw std::runtime_error("pty write failed");
      at += static_cast<std::size_t>(n);
    }
  }
};

// What `cabsim cab-sim --to udp:...` does: a connecting transport that sends $CABIN lines and
// collects what comes back.
struct UdpCab {
  explicit UdpCab(std::uint16_t port)
      : transport(parse_link_uri("udp:127.0.0.1:" + std::to_string(port)), TransportDef{UdpRole::connect},
                  [this](const char* d, std::size_t n) {
                    std::lock_guard lock(mutex);
                    received.append(d, n);
                  }) {
    transport.start();
  }
  void send(const CabInFrame& f) { transport.send(encode_cabin(f) + "\r\n"); }
  std::string text() {
    std::lock_guard lock(mutex);
    return received;
  }
  std::mutex mutex;
  std::string received;
  LinkTransport transport;
};

}  // namespace

TEST(LinkUri, ParsesContractForms) {
  const LinkUri u = parse_link_uri("udp:127.0.0.1:5005");
  EXPECT_EQ(u.kind, LinkUri::Kind::udp);
  EXPECT_EQ(u.host, "127.0.0.1");
  EXPECT_EQ(u.port, 5005);
  const LinkUri s = parse_link_uri("serial:/dev/ttyUSB0");
  EXPECT_EQ(s.kind, LinkUri::Kind::serial);
  EXPECT_EQ(s.device, "/dev/ttyUSB0");
  EXPECT_EQ(s.baud, 115200u);
  EXPECT_EQ(parse_link_uri("serial:/dev/ttyS1@9600").baud, 9600u);
  for (const char* bad : {"tcp:1.2.3.4:5", "udp:host", "udp::5", "udp:h:70000", "serial:", "serial:/dev/x@fast",
                          "serial:/dev/x@0"})
    EXPECT_THROW(parse_link_uri(bad), InputError) << bad;
}

TEST(CabLink, SerialDeviceThatDoesNotExistIsAnInputError) {
  EXPECT_THROW(CabLink(parse_link_uri("serial:/dev/cabsim-no-such-port")), InputError);
}

TEST(CabLink, UdpLinesArriveCountAndTimeOut) {
  CabLink link(parse_link_uri("udp:127.0.0.1:0"));
  ASSERT_NE(link.local_port(), 0);
  EXPECT_FALSE(link.latest().link_ok);
  UdpCab cab(link.local_port());
  cab.send({7, -2500, 1000, 0, 0, 1, 0x2});
  cab.transport.send("$CABIN,8,0,0,0,0,1,2*00\r\n");  // bad checksum
  cab.send({10, 0, 0, 0, 0, 1, 0x2});                 // 7 -> 10 is a gap
  ASSERT_TRUE(wait_until([&] { return link.latest().stats.lines_ok == 2 && link.latest().stats.lines_bad == 1; }));
  const CabLinkSnapshot& s = link.latest();
  EXPECT_TRUE(s.link_ok);
  EXPECT_EQ(s.frame.seq, 10);
  EXPECT_EQ(s.stats.seq_gaps, 1u);

  // Nothing more: the I/O side declares the link lost after link_timeout (0.1 s).
  const auto last = std::chrono::steady_clock::now();
  ASSERT_TRUE(wait_until([&] { return !link.latest().link_ok; }));
  EXPECT_GE(std::chrono::steady_clock::now() - last, 90ms);

  // $CABOUT goes back to the peer that sent.
  link.send_line(encode_cabout({1, 500, 900, 1, 0, 0}));
  ASSERT_TRUE(wait_until([&] { return cab.text().find("\r\n") != std::string::npos; }));
  CabOutFrame out;
  EXPECT_EQ(parse_cabout(cab.text().substr(0, cab.text().find('\r')), out), LineError::none);
  EXPECT_EQ(out.rpm, 900);
}

TEST(CabLink, SerialOnAPseudoTerminalBothWays) {
  Pty pty;
  CabLink link(parse_link_uri("serial:" + pty.name + "@115200"));
  // a line written in three pieces, as a slow UART delivers it
  const std::string line = encode_cabin({3, 10000, 10000, 0, 0, -1, 0x200}) + "\r\n";
  pty.write_all(line.substr(0, 5));
  std::this_thread::sleep_for(5ms);
  pty.write_all(line.substr(5, 20));
  std::this_thread::sleep_for(5ms);
  pty.write_all(line.substr(25));
  ASSERT_TRUE(wait_until([&] { return link.latest().has_frame; }));
  EXPECT_EQ(link.latest().frame, (CabInFrame{3, 10000, 10000, 0, 0, -1, 0x200}));
  EXPECT_TRUE(link.latest().link_ok);

  link.send_line(encode_cabout({2, 0, 0, 0, 0x40, 1500}));
  std::string got;
  ASSERT_TRUE(wait_until([&] {
    char buf[256];
    const ssize_t n = ::read(pty.master, buf, sizeof buf);
    if (n > 0) got.append(buf, static_cast<std::size_t>(n));
    return got.find("\r\n") != std::string::npos;
  }));
  CabOutFrame out;
  EXPECT_EQ(parse_cabout(got.substr(0, got.find('\r')), out), LineError::none) << got;
  EXPECT_EQ(out.steer_torque_mnm, 1500);
}

TEST(CabLink, SerialDeviceThatVanishesIsReopened) {
  // The device path is a symlink, like a udev name for a USB adapter: pulling the adapter closes
  // its pty; plugging it back makes a new pty behind the same name.
  const auto dir = std::filesystem::temp_directory_path() / ("cabsim_cab_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto device = dir / "ttyCAB";
  std::filesystem::remove(device);
  auto first = std::make_unique<Pty>();
  std::filesystem::create_symlink(first->name, device);
  CabLink link(parse_link_uri("serial:" + device.string()), CabLinkDef{0.1, 0.05});
  first->write_all(encode_cabin({1, 0, 0, 0, 0, 1, 0}) + "\r\n");
  ASSERT_TRUE(wait_until([&] { return link.latest().link_ok; }));

  first.reset();  // pulled
  std::filesystem::remove(device);
  ASSERT_TRUE(wait_until([&] { return !link.latest().port_open; }));
  EXPECT_TRUE(wait_until([&] { return !link.latest().link_ok; }));

  Pty second;  // plugged back
  std::filesystem::create_symlink(second.name, device);
  ASSERT_TRUE(wait_until([&] { return link.latest().port_open; }));
  EXPECT_EQ(link.latest().reopens, 1u);
  second.write_all(encode_cabin({500, 0, 0, 0, 0, 1, 0}) + "\r\n");
  ASSERT_TRUE(wait_until([&] { return link.latest().link_ok && link.latest().frame.seq == 500; }));
  EXPECT_EQ(link.latest().stats.seq_gaps, 0u) << "a re-opened port starts a new sequence";
  std::filesystem::remove_all(dir);
}

TEST(CabEndToEnd, LostLinkEntersAndLeavesTheSafeState) {
  CabInputCalibration cal = load_cab_input_calibration(CABSIM_CALIBRATION_DIR "/cab_inputs.toml");
  CabLink link(parse_link_uri("udp:127.0.0.1:0"), CabLinkDef{cal.safe_state.link_timeout_s, 0.5});
  CabInputSource source(link, cal);
  UdpCab cab(link.local_port());

  // The cab sends at 100 Hz from its own thread, like the real one; the test is the simulation
  // thread sampling every 10 ms.
  std::atomic<int> throttle_raw{0};
  std::atomic<bool> sending{true}, running{true};
  std::thread sender([&] {
    std::uint16_t seq = 0;
    while (running) {
      if (sending) cab.send({seq++, 5000, static_cast<int>(throttle_raw), 0, 0, 1, 0x2});
      std::this_thread::sleep_for(10ms);
    }
  });
  double t = 0.0;
  auto step = [&] {
    std::this_thread::sleep_for(10ms);
    t += 0.01;
    return source.sample(t);
  };
  auto run_until = [&](const std::function<bool(const DriverInput&)>& ok) {
    for (int i = 0; i < 300; ++i)
      if (ok(step())) return true;
    return false;
  };

  // Released throttle while lines flow: out of the safe state (it starts in it).
  ASSERT_TRUE(run_until([&](const DriverInput&) { return source.link_ok(); }));
  throttle_raw = 6000;
  ASSERT_TRUE(run_until([&](const DriverInput& in) { return in.throttle > 0.5; }));
  EXPECT_NEAR(step().steer, (0.5 - 0.01) / (1 - 0.01), 1e-12) << "half left through the shipped 1 % dead zone";

  // The cable is cut.
  sending = false;
  ASSERT_TRUE(run_until([&](const DriverInput&) { return !source.link_ok(); }));
  EXPECT_FALSE(source.last_snapshot().link_ok);
  const double entered = t;
  DriverInput in = step();
  EXPECT_EQ(in.throttle, 0.0);
  ASSERT_TRUE(run_until([&](const DriverInput& d) { return d.brake >= 1.0; }));
  EXPECT_NEAR(t - entered, cal.safe_state.brake_ramp_s, 0.03) << "the brake ramps over brake_ramp_s of sim time";

  // Lines return with the pedal still down: the link is ok again, the safe state holds.
  sending = true;
  for (int i = 0; i < 30; ++i) {
    in = step();
    EXPECT_EQ(in.throttle, 0.0);
    EXPECT_FALSE(source.link_ok());
  }
  EXPECT_TRUE(source.last_snapshot().link_ok);
  EXPECT_EQ(in.brake, 1.0);

  // The driver lets go: normal driving.
  throttle_raw = 0;
  ASSERT_TRUE(run_until([&](const DriverInput&) { return source.link_ok(); }));
  in = step();
  EXPECT_EQ(in.brake, 0.0);
  throttle_raw = 3000;
  ASSERT_TRUE(run_until([&](const DriverInput& d) { return d.throttle > 0.2; }));

  running = false;
  sender.join();
  EXPECT_GT(source.last_snapshot().stats.lines_ok, 20u);
  EXPECT_EQ(source.last_snapshot().stats.lines_bad, 0u);
}
