#include "motion/link_protocol.hpp"

#include <bit>
#include <charconv>
#include <cstring>

#include "sim/core/crc32.hpp"
#include "sim/core/error.hpp"

namespace cabsim::motion {

namespace {
template <class U>
void put(Datagram& d, std::size_t at, U v) {
  for (std::size_t i = 0; i < sizeof(U); ++i) d[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
template <class U>
U get(std::span<const std::uint8_t> d, std::size_t at) {
  U v = 0;
  for (std::size_t i = 0; i < sizeof(U); ++i) v = static_cast<U>(v | static_cast<U>(static_cast<U>(d[at + i]) << (8 * i)));
  return v;
}
void put_floats(Datagram& d, std::size_t at, const std::array<float, 6>& v) {
  for (std::size_t i = 0; i < 6; ++i) put(d, at + 4 * i, std::bit_cast<std::uint32_t>(v[i]));
}
std::array<float, 6> get_floats(std::span<const std::uint8_t> d, std::size_t at) {
  std::array<float, 6> v{};
  for (std::size_t i = 0; i < 6; ++i) v[i] = std::bit_cast<float>(get<std::uint32_t>(d, at + 4 * i));
  return v;
}
}  // namespace

LinkRecord to_record(const MotionFrame& f, std::uint32_t sequence) {
  LinkRecord r;
  r.state = static_cast<std::uint16_t>(f.state);
  r.sequence = sequence;
  r.time_s = f.time_s;
  const auto p = f.pose.vector();
  for (std::size_t i = 0; i < 6; ++i) {
    r.pose[i] = static_cast<float>(p[static_cast<Eigen::Index>(i)]);
    r.lengths[i] = static_cast<float>(f.lengths[i]);
    r.velocities[i] = static_cast<float>(f.velocities[i]);
  }
  return r;
}

Datagram encode(const LinkRecord& r) {
  Datagram d{};
  std::memcpy(d.data(), "CBMP", 4);
  put(d, 4, r.version);
  put(d, 6, r.state);
  put(d, 8, r.sequence);
  put(d, 12, std::bit_cast<std::uint64_t>(r.time_s));
  put_floats(d, 20, r.pose);
  put_floats(d, 44, r.lengths);
  put_floats(d, 68, r.velocities);
  put(d, 92, crc32_ieee(d.data(), 92));
  return d;
}

const char* decode_error_name(DecodeError e) {
  switch (e) {
    case DecodeError::none: return "none";
    case DecodeError::size: return "size";
    case DecodeError::magic: return "magic";
    case DecodeError::version: return "version";
    case DecodeError::state: return "state";
    case DecodeError::crc: return "crc";
  }
  return "?";
}

std::optional<LinkRecord> decode(std::span<const std::uint8_t> d, DecodeError& error) {
  error = DecodeError::none;
  if (d.size() != kDatagramSize) error = DecodeError::size;
  else if (std::memcmp(d.data(), "CBMP", 4) != 0) error = DecodeError::magic;
  else if (get<std::uint32_t>(d, 92) != crc32_ieee(d.data(), 92)) error = DecodeError::crc;
  else if (get<std::uint16_t>(d, 4) != 1) error = DecodeError::version;
  else if (get<std::uint16_t>(d, 6) > 5) error = DecodeError::state;
  if (error != DecodeError::none) return std::nullopt;
  LinkRecord r;
  r.version = get<std::uint16_t>(d, 4);
  r.state = get<std::uint16_t>(d, 6);
  r.sequence = get<std::uint32_t>(d, 8);
  r.time_s = std::bit_cast<double>(get<std::uint64_t>(d, 12));
  r.pose = get_floats(d, 20);
  r.lengths = get_floats(d, 44);
  r.velocities = get_floats(d, 68);
  return r;
}

std::vector<std::uint8_t> slip_encode(std::span<const std::uint8_t> bytes) {
  std::vector<std::uint8_t> out;
  out.reserve(bytes.size() + 8);
  out.push_back(SlipDecoder::kEnd);  // flushes any line noise before the frame
  for (std::uint8_t b : bytes) {
    if (b == SlipDecoder::kEnd) out.insert(out.end(), {SlipDecoder::kEsc, SlipDecoder::kEscEnd});
    else if (b == SlipDecoder::kEsc) out.insert(out.end(), {SlipDecoder::kEsc, SlipDecoder::kEscEsc});
    else out.push_back(b);
  }
  out.push_back(SlipDecoder::kEnd);
  return out;
}

LinkUri parse_link_uri(const std::string& uri) {
  LinkUri u;
  const auto bad = [&](const std::string& why) {
    return InputError("link URI '" + uri + "': " + why + " (expected udp:HOST:PORT, serial:DEVICE[@BAUD] or moog:HOST[:PORT])");
  };
  const bool moog = uri.rfind("moog:", 0) == 0;
  if (moog && uri.find(':', 5) == std::string::npos) {
    u.kind = LinkUri::Kind::moog;
    u.host = uri.substr(5);
    u.port = 991;
    if (u.host.empty()) throw bad("missing host");
    return u;
  }
  if (uri.rfind("udp:", 0) == 0 || moog) {
    if (moog) u.kind = LinkUri::Kind::moog;
    const std::string rest = uri.substr(moog ? 5 : 4);
    const std::size_t colon = rest.rfind(':');
    if (colon == std::string::npos || colon == 0) throw bad("missing host or port");
    u.host = rest.substr(0, colon);
    const std::string port = rest.substr(colon + 1);
    unsigned v = 0;
    const auto [p, ec] = std::from_chars(port.data(), port.data() + port.size(), v);
    if (port.empty() || ec != std::errc() || p != port.data() + port.size() || v == 0 || v > 65535)
      throw bad("port '" + port + "' is not in [1, 65535]");
    u.port = static_cast<std::uint16_t>(v);
    return u;
  }
  if (uri.rfind("serial:", 0) == 0) {
    u.kind = LinkUri::Kind::serial;
    std::string rest = uri.substr(7);
    const std::size_t at = rest.rfind('@');
    if (at != std::string::npos) {
      const std::string baud = rest.substr(at + 1);
      unsigned v = 0;
      const auto [p, ec] = std::from_chars(baud.data(), baud.data() + baud.size(), v);
      if (baud.empty() || ec != std::errc() || p != baud.data() + baud.size() || v < 50 || v > 4000000)
        throw bad("baud '" + baud + "' is not in [50, 4000000]");
      u.baud = v;
      rest = rest.substr(0, at);
    }
    if (rest.empty()) throw bad("missing device");
    u.device = rest;
    return u;
  }
  throw bad("unknown scheme");
}

}  // namespace cabsim::motion
