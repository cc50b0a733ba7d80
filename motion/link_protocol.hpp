#pragma once
// cabsim's own motion link (CONTRACT "Motion platform link"): a 96-byte little-endian datagram,
// sent as is over UDP or SLIP-framed (RFC 1055) on a serial line.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "motion/cueing.hpp"

namespace cabsim::motion {

inline constexpr std::size_t kDatagramSize = 96;
using Datagram = std::array<std::uint8_t, kDatagramSize>;

struct LinkRecord {
  std::uint16_t version = 1;
  std::uint16_t state = 0;
  std::uint32_t sequence = 0;
  double time_s = 0;
  std::array<float, 6> pose{};
  std::array<float, 6> lengths{};
  std::array<float, 6> velocities{};
};

LinkRecord to_record(const MotionFrame& frame, std::uint32_t sequence);
Datagram encode(const LinkRecord& r);

enum class DecodeError { none, size, magic, version, state, crc };
const char* decode_error_name(DecodeError e);
// Decodes and checks one datagram; `error` says why when it returns nothing.
std::optional<LinkRecord> decode(std::span<const std::uint8_t> bytes, DecodeError& error);

// SLIP: END, the escaped bytes, END.
std::vector<std::uint8_t> slip_encode(std::span<const std::uint8_t> bytes);

// Incremental SLIP reader for a byte stream that may start mid-frame or carry garbage.
class SlipDecoder {
public:
  // Feeds bytes; calls `frame(bytes)` for each complete frame. Frames with a bad escape are
  // dropped and counted.
  template <class F>
  void feed(std::span<const std::uint8_t> bytes, F&& frame) {
    for (std::uint8_t b : bytes) {
      if (b == kEnd) {
        if (!bad_ && !buffer_.empty()) frame(std::span<const std::uint8_t>(buffer_));
        if (bad_) ++dropped_;
        buffer_.clear();
        bad_ = escaped_ = false;
      } else if (escaped_) {
        escaped_ = false;
        if (b == kEscEnd) append(kEnd);
        else if (b == kEscEsc) append(kEsc);
        else bad_ = true;
      } else if (b == kEsc) {
        escaped_ = true;
      } else {
        append(b);
      }
    }
  }
  std::uint64_t dropped() const { return dropped_; }

  static constexpr std::uint8_t kEnd = 0xC0, kEsc = 0xDB, kEscEnd = 0xDC, kEscEsc = 0xDD;

private:
  // Escaped bytes count too: a stream of escapes must not grow the frame without bound.
  void append(std::uint8_t b) {
    if (buffer_.size() < kMaxFrame) buffer_.push_back(b);
    else bad_ = true;  // runaway frame, dropped at its END
  }

  static constexpr std::size_t kMaxFrame = 1024;
  std::vector<std::uint8_t> buffer_;
  bool escaped_ = false, bad_ = false;
  std::uint64_t dropped_ = 0;
};

// "udp:HOST:PORT", "serial:DEVICE", "serial:DEVICE@BAUD" (default 115200), and for a Moog
// 6DOF2000E base "moog:HOST" or "moog:HOST:PORT" (default 991). Throws InputError.
struct LinkUri {
  enum class Kind { udp, serial, moog } kind = Kind::udp;
  std::string host;     // udp
  std::uint16_t port = 0;
  std::string device;   // serial
  unsigned baud = 115200;
};
LinkUri parse_link_uri(const std::string& uri);

}  // namespace cabsim::motion
