#include <bit>
#include <chrono>
#include <cstring>
#include <thread>

#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <utility>  // Boost 1.74 Asio uses std::exchange without including it (C++20)

#include <boost/asio.hpp>
#include <gtest/gtest.h>

#include "motion/link.hpp"
#include "motion/link_protocol.hpp"
#include "sim/core/crc32.hpp"
#include "sim/core/error.hpp"

using namespace cabsim::motion;

namespace {
template <class U>
U le(const Datagram& d, std::size_t at) {
  U v = 0;
  for (std::size_t i = 0; i < sizeof(U); ++i) v = static_cast<U>(v | static_cast<U>(static_cast<U>(d[at + i]) << (8 * i)));
  return v;
}

LinkRecord sample_record() {
  LinkRecord r;
  r.state = 2;
  r.sequence = 0x01020304;
  r.time_s = 12.5;
  r.pose = {0.1f, -0.2f, 0.05f, 0.01f, -0.02f, 0.03f};
  r.lengths = {1.0f, 1.1f, 1.2f, 1.3f, 1.4f, 1.5f};
  r.velocities = {-0.5f, -0.25f, 0.0f, 0.125f, 0.25f, 0.5f};
  return r;
}
}  // namespace

TEST(Link, Crc32IsIeee8023) {
  EXPECT_EQ(cabsim::crc32_ieee("123456789", 9), 0xCBF43926u);  // the standard check value
}

TEST(Link, DatagramIsByteExactAgainstTheContractTable) {
  const Datagram d = encode(sample_record());
  ASSERT_EQ(d.size(), 96u);
  EXPECT_EQ(std::memcmp(d.data(), "CBMP", 4), 0);
  EXPECT_EQ(d[4], 1);  // version 1, little-endian u16
  EXPECT_EQ(d[5], 0);
  EXPECT_EQ(d[6], 2);  // state engaged
  EXPECT_EQ(d[7], 0);
  EXPECT_EQ(d[8], 0x04);  // sequence, least significant byte first
  EXPECT_EQ(d[9], 0x03);
  EXPECT_EQ(d[10], 0x02);
  EXPECT_EQ(d[11], 0x01);
  // 12.5 as an IEEE-754 double is 0x4029000000000000.
  EXPECT_EQ(le<std::uint64_t>(d, 12), 0x4029000000000000ull);
  EXPECT_EQ(d[19], 0x40);
  EXPECT_EQ(d[18], 0x29);
  // 1.0f = 0x3F800000 at offset 44 (first length), 0.5f = 0x3F000000 at 88 (last velocity),
  // -0.5f = 0xBF000000 at 68 (first velocity).
  EXPECT_EQ(le<std::uint32_t>(d, 44), 0x3F800000u);
  EXPECT_EQ(le<std::uint32_t>(d, 68), 0xBF000000u);
  EXPECT_EQ(le<std::uint32_t>(d, 88), 0x3F000000u);
  EXPECT_EQ(le<std::uint32_t>(d, 20), std::bit_cast<std::uint32_t>(0.1f));
  EXPECT_EQ(le<std::uint32_t>(d, 40), std::bit_cast<std::uint32_t>(0.03f));
  EXPECT_EQ(le<std::uint32_t>(d, 92), cabsim::crc32_ieee(d.data(), 92));
}

TEST(Link, DecodeRoundTripsAndRefusesDamage) {
  const LinkRecord r = sample_record();
  Datagram d = encode(r);
  DecodeError e;
  const auto back = decode(d, e);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->sequence, r.sequence);
  EXPECT_EQ(back->time_s, r.time_s);
  EXPECT_EQ(back->lengths, r.lengths);
  EXPECT_EQ(back->velocities, r.velocities);
  EXPECT_EQ(back->pose, r.pose);

  Datagram flipped = d;
  flipped[50] ^= 0x10;
  EXPECT_FALSE(decode(flipped, e));
  EXPECT_EQ(e, DecodeError::crc);
  EXPECT_FALSE(decode(std::span<const std::uint8_t>(d.data(), 95), e));
  EXPECT_EQ(e, DecodeError::size);
  Datagram magic = d;
  magic[0] = 'X';
  EXPECT_FALSE(decode(magic, e));
  EXPECT_EQ(e, DecodeError::magic);
  LinkRecord bad_version = r;
  bad_version.version = 2;
  EXPECT_FALSE(decode(encode(bad_version), e));
  EXPECT_EQ(e, DecodeError::version);
  LinkRecord bad_state = r;
  bad_state.state = 9;
  EXPECT_FALSE(decode(encode(bad_state), e));
  EXPECT_EQ(e, DecodeError::state);
}

TEST(Link, SlipEscapesAndResynchronises) {
  LinkRecord r = sample_record();
  r.sequence = 0xC0DBC0DB;  // forces both escapes
  const Datagram d = encode(r);
  const auto framed = slip_encode(d);
  EXPECT_EQ(framed.front(), 0xC0);
  EXPECT_EQ(framed.back(), 0xC0);
  for (std::size_t i = 1; i + 1 < framed.size(); ++i) EXPECT_NE(framed[i], 0xC0);
  // Garbage, a frame with a bad escape, then two good frames split at an awkward point.
  std::vector<std::uint8_t> stream{0x12, 0x34, 0xC0, 0x01, 0xDB, 0x99, 0x02, 0xC0};
  stream.insert(stream.end(), framed.begin(), framed.end());
  stream.insert(stream.end(), framed.begin(), framed.end());
  SlipDecoder slip;
  std::vector<std::vector<std::uint8_t>> frames;
  const auto sink = [&](std::span<const std::uint8_t> f) { frames.emplace_back(f.begin(), f.end()); };
  slip.feed(std::span(stream.data(), 50), sink);
  slip.feed(std::span(stream.data() + 50, stream.size() - 50), sink);
  ASSERT_EQ(frames.size(), 3u);  // the garbage before the first END arrives as a (bad-size) frame
  DecodeError e;
  EXPECT_FALSE(decode(frames[0], e));
  EXPECT_EQ(slip.dropped(), 1u);
  for (int k = 1; k < 3; ++k) {
    const auto back = decode(frames[static_cast<std::size_t>(k)], e);
    ASSERT_TRUE(back);
    EXPECT_EQ(back->sequence, 0xC0DBC0DBu);
  }
}

// Regression (issue 22): escaped bytes bypassed the frame limit, so a stream of escapes grew
// the buffer without bound and came out as one huge frame.
TEST(Link, SlipFrameOfEscapedBytesIsBoundedAndDropped) {
  std::vector<std::uint8_t> stream{0xC0};
  for (int i = 0; i < 100000; ++i) stream.insert(stream.end(), {0xDB, 0xDC});
  stream.push_back(0xC0);
  SlipDecoder slip;
  std::size_t frames = 0, largest = 0;
  slip.feed(stream, [&](std::span<const std::uint8_t> f) {
    ++frames;
    largest = std::max(largest, f.size());
  });
  EXPECT_EQ(frames, 0u) << "a frame of " << largest << " bytes came through";
  EXPECT_EQ(slip.dropped(), 1u);
  const LinkRecord r = sample_record();
  const auto framed = slip_encode(encode(r));
  slip.feed(framed, [&](std::span<const std::uint8_t> f) { frames += f.size() == encode(r).size(); });
  EXPECT_EQ(frames, 1u) << "the next good frame is read";
}

TEST(Link, UriParsing) {
  EXPECT_EQ(parse_link_uri("udp:127.0.0.1:5600").port, 5600);
  const LinkUri s = parse_link_uri("serial:/dev/ttyS0@57600");
  EXPECT_EQ(s.kind, LinkUri::Kind::serial);
  EXPECT_EQ(s.device, "/dev/ttyS0");
  EXPECT_EQ(s.baud, 57600u);
  EXPECT_EQ(parse_link_uri("serial:/dev/ttyUSB0").baud, 115200u);
  EXPECT_THROW(parse_link_uri("udp:127.0.0.1:0"), cabsim::InputError);
  EXPECT_THROW(parse_link_uri("udp:127.0.0.1"), cabsim::InputError);
  EXPECT_THROW(parse_link_uri("tcp:1.2.3.4:5"), cabsim::InputError);
  EXPECT_THROW(parse_link_uri("serial:/dev/x@fast"), cabsim::InputError);
}

TEST(Link, CheckerFindsGapsJumpsAndLimitViolations) {
  LinkCheckLimits limits;
  limits.geometry = default_geometry();
  LinkChecker c(limits);
  LinkRecord r = sample_record();
  r.lengths.fill(1.25f);
  r.velocities.fill(0.0f);
  for (std::uint32_t k = 0; k < 10; ++k) {
    r.sequence = k;
    r.time_s = k * 0.01;
    c.check(encode(r), k * 0.01);
  }
  EXPECT_EQ(c.report().valid, 10u);
  EXPECT_EQ(c.report().sequence_gaps + c.report().jumps + c.report().length_violations, 0u);
  r.sequence = 13;  // three lost
  r.time_s = 0.13;
  c.check(encode(r), 0.13);
  EXPECT_EQ(c.report().sequence_gaps, 1u);
  EXPECT_EQ(c.report().lost, 3u);
  EXPECT_EQ(c.report().late, 1u);
  r.sequence = 14;
  r.time_s = 0.14;
  r.lengths[2] = 1.35f;  // 0.1 m in 10 ms: beyond 0.6 m/s
  c.check(encode(r), 0.14);
  EXPECT_EQ(c.report().jumps, 1u);
  r.sequence = 15;
  r.time_s = 0.15;
  r.lengths.fill(1.6f);
  r.velocities[0] = 2.0f;
  c.check(encode(r), 0.15);
  EXPECT_EQ(c.report().length_violations, 1u);
  EXPECT_EQ(c.report().speed_violations, 1u);
  Datagram broken = encode(r);
  broken[30] ^= 1;
  c.check(broken, 0.16);
  EXPECT_EQ(c.report().bad_crc, 1u);
  EXPECT_EQ(c.report().received, 14u);
}

// The sender on its io_context thread against a receiving socket on loopback.
TEST(Link, UdpSenderDeliversNumberedDatagrams) {
  namespace asio = boost::asio;
  asio::io_context ctx;
  asio::ip::udp::socket rx(ctx, asio::ip::udp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
  const auto port = rx.local_endpoint().port();
  PlatformLink link("udp:127.0.0.1:" + std::to_string(port), 0.01);
  MotionSettings s;
  MotionCueing cue(s, 0.01);
  LinkCheckLimits limits;
  limits.geometry = s.geometry;
  LinkChecker checker(limits);
  std::array<std::uint8_t, 256> buf{};
  for (int k = 0; k < 20; ++k) {
    link.publish(cue.step(k * 0.01, {}));
    // Wait for it: the test checks content, never timing.
    for (int tries = 0; tries < 2000 && rx.available() == 0; ++tries)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    while (rx.available() > 0) {
      const std::size_t n = rx.receive(asio::buffer(buf));
      checker.check(std::span<const std::uint8_t>(buf.data(), n), k * 0.01);
    }
  }
  const LinkReport& r = checker.report();
  EXPECT_EQ(r.valid, 20u);
  EXPECT_EQ(r.received, 20u);
  EXPECT_EQ(r.sequence_gaps, 0u);
  EXPECT_EQ(r.length_violations + r.speed_violations + r.jumps + r.bad_crc, 0u);
  EXPECT_EQ(r.last_sequence, 19u);
  EXPECT_EQ(r.last_state, 0);
  EXPECT_EQ(link.sent(), 20u);
}

// SLIP on a serial line: the sender writes to a pseudo-terminal, the test reads the other end.
TEST(Link, SerialSenderWritesSlipFrames) {
  int master = -1, slave = -1;
  char name[128] = {};
  ASSERT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0);
  termios raw{};
  tcgetattr(slave, &raw);
  cfmakeraw(&raw);
  tcsetattr(slave, TCSANOW, &raw);
  tcgetattr(master, &raw);
  cfmakeraw(&raw);
  tcsetattr(master, TCSANOW, &raw);
  {
    PlatformLink link(std::string("serial:") + name + "@115200", 0.01);
    MotionSettings s;
    MotionCueing cue(s, 0.01);
    SlipDecoder slip;
    std::vector<LinkRecord> got;
    std::array<std::uint8_t, 512> buf{};
    for (int k = 0; k < 10; ++k) {
      link.publish(cue.step(k * 0.01, {}));
      const std::size_t before = got.size();
      for (int tries = 0; tries < 2000 && got.size() == before; ++tries) {
        pollfd p{master, POLLIN, 0};
        if (poll(&p, 1, 1) > 0) {
          const ssize_t n = read(master, buf.data(), buf.size());
          if (n <= 0) break;
          slip.feed(std::span<const std::uint8_t>(buf.data(), static_cast<std::size_t>(n)),
                    [&](std::span<const std::uint8_t> f) {
                      DecodeError e;
                      if (auto r = decode(f, e)) got.push_back(*r);
                    });
        }
      }
    }
    ASSERT_EQ(got.size(), 10u);
    for (std::uint32_t k = 0; k < 10; ++k) EXPECT_EQ(got[k].sequence, k);
    EXPECT_EQ(slip.dropped(), 0u);
  }
  close(slave);
  close(master);
}
