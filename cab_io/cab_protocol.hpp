#pragma once
// The cab's ASCII line protocol (CONTRACT "Cab input" / "Cab output"), NMEA style:
//   $CABIN,<seq>,<steer>,<throttle>,<brake>,<clutch>,<gear>,<buttons>*HH\r\n
//   $CABOUT,<seq>,<speed_kmh_x10>,<rpm>,<gear>,<lamps>,<steer_torque_mNm>*HH\r\n
// HH is the XOR of every byte between '$' and '*', two upper-case hex digits.
//
// Bytes arrive in arbitrary pieces (serial reads, UDP datagrams). LineAssembler cuts them into
// lines in a fixed-size buffer, so no input, however long or garbled, makes it allocate; it
// resynchronises at every '$'. The parsers never throw: a bad line is a counted event on a
// cab link, not an error of the session.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace cabsim::cab {

// CONTRACT's raw ranges.
inline constexpr int kSteerRawMax = 10000;   // steer -10000..10000, positive left
inline constexpr int kPedalRawMax = 10000;   // pedals 0..10000
inline constexpr int kGearMin = -1;
inline constexpr int kGearMax = 9;
inline constexpr std::uint16_t kButtonMask = 0x03FF;  // bits 0..9

struct CabInFrame {
  std::uint16_t seq = 0;
  int steer = 0;
  int throttle = 0;
  int brake = 0;
  int clutch = 0;
  int gear = 0;
  std::uint16_t buttons = 0;
  bool operator==(const CabInFrame&) const = default;
};

// Lamp bits of $CABOUT.
enum class CabLamp : std::uint8_t {
  indicator_left = 1u << 0,
  indicator_right = 1u << 1,
  handbrake = 1u << 2,
  abs_active = 1u << 3,
  oil_pressure_low = 1u << 4,
  engine_fault = 1u << 5,
  motion_engaged = 1u << 6,
};

struct CabOutFrame {
  std::uint16_t seq = 0;
  int speed_kmh_x10 = 0;
  int rpm = 0;
  int gear = 0;
  std::uint8_t lamps = 0;
  int steer_torque_mnm = 0;  // signed, positive turns the wheel to the left
  bool operator==(const CabOutFrame&) const = default;
};

enum class LineError : std::uint8_t {
  none,
  too_long,        // longer than the assembler's buffer
  truncated,       // a new '$' arrived before the line's end
  no_checksum,     // no '*HH' at the end
  bad_checksum,    // HH malformed or not the XOR of the payload
  wrong_sentence,  // not the sentence this parser reads ($CABIN or $CABOUT)
  field_count,     // not the expected number of comma-separated fields
  bad_number,      // a field is empty or not a number
  out_of_range,    // a number outside CONTRACT's range
};
inline constexpr std::size_t kLineErrorCount = 9;
const char* describe(LineError e);

// The XOR checksum of `payload` (the bytes between '$' and '*').
std::uint8_t nmea_checksum(std::string_view payload);

// A complete line's text from '$' to the last checksum digit, without the terminator.
std::string encode_cabin(const CabInFrame& f);
std::string encode_cabout(const CabOutFrame& f);

// `line` is what LineAssembler yields: '$' to the end, without "\r\n". Fills `out` only on success.
LineError parse_cabin(std::string_view line, CabInFrame& out);
LineError parse_cabout(std::string_view line, CabOutFrame& out);

// Cuts a byte stream into '$'-started lines ended by '\r' or '\n', in a fixed buffer.
// on_line(std::string_view) gets each complete line; on_error(LineError) each line lost to
// overflow or truncation. Bytes outside a line are noise and only counted.
class LineAssembler {
public:
  static constexpr std::size_t kCapacity = 128;  // a valid line is under 60 bytes

  template <class OnLine, class OnError>
  void feed(const char* data, std::size_t size, OnLine&& on_line, OnError&& on_error);

  std::uint64_t noise_bytes() const { return noise_bytes_; }
  std::size_t buffered() const { return length_; }

private:
  std::array<char, kCapacity> buffer_{};
  std::size_t length_ = 0;
  bool in_line_ = false;
  bool overflowed_ = false;  // drop the rest of an over-long line until the next '$'
  std::uint64_t noise_bytes_ = 0;
};

// Counts of one reader, in the names of the cab/* signals.
struct CabInStats {
  std::uint64_t lines_ok = 0;
  std::uint64_t lines_bad = 0;
  std::uint64_t seq_gaps = 0;  // times a valid line's seq was not its predecessor's + 1 (mod 65536)
  std::array<std::uint64_t, kLineErrorCount> bad_by_reason{};
};

// Reassembles and parses $CABIN lines; on_frame(const CabInFrame&) gets every valid one.
class CabInDecoder {
public:
  template <class OnFrame>
  void feed(const char* data, std::size_t size, OnFrame&& on_frame);
  void feed(std::string_view bytes) {
    feed(bytes.data(), bytes.size(), [](const CabInFrame&) {});
  }

  const CabInStats& stats() const { return stats_; }
  std::uint64_t noise_bytes() const { return assembler_.noise_bytes(); }
  std::size_t buffered() const { return assembler_.buffered(); }
  // Forget the sequence (a re-opened port): the next line is not counted as a gap.
  void reset_sequence() { have_seq_ = false; }

private:
  void count_bad(LineError e) {
    ++stats_.lines_bad;
    ++stats_.bad_by_reason[static_cast<std::size_t>(e)];
  }
  void count_seq(std::uint16_t seq) {
    if (have_seq_ && seq != static_cast<std::uint16_t>(last_seq_ + 1)) ++stats_.seq_gaps;
    have_seq_ = true;
    last_seq_ = seq;
  }

  LineAssembler assembler_;
  CabInStats stats_;
  bool have_seq_ = false;
  std::uint16_t last_seq_ = 0;
};

template <class OnLine, class OnError>
void LineAssembler::feed(const char* data, std::size_t size, OnLine&& on_line, OnError&& on_error) {
  for (std::size_t i = 0; i < size; ++i) {
    const char c = data[i];
    if (c == '$') {
      if (in_line_ && !overflowed_) on_error(LineError::truncated);
      in_line_ = true;
      overflowed_ = false;
      buffer_[0] = c;
      length_ = 1;
    } else if (!in_line_) {
      if (c != '\r' && c != '\n') ++noise_bytes_;
    } else if (c == '\r' || c == '\n') {
      if (!overflowed_) on_line(std::string_view(buffer_.data(), length_));
      in_line_ = false;
      overflowed_ = false;
      length_ = 0;
    } else if (overflowed_) {
      // dropping the tail of an over-long line
    } else if (length_ == kCapacity) {
      on_error(LineError::too_long);
      overflowed_ = true;
      length_ = 0;
    } else {
      buffer_[length_++] = c;
    }
  }
}

template <class OnFrame>
void CabInDecoder::feed(const char* data, std::size_t size, OnFrame&& on_frame) {
  assembler_.feed(
      data, size,
      [&](std::string_view line) {
        CabInFrame frame;
        const LineError e = parse_cabin(line, frame);
        if (e != LineError::none) {
          count_bad(e);
          return;
        }
        ++stats_.lines_ok;
        count_seq(frame.seq);
        on_frame(frame);
      },
      [&](LineError e) { count_bad(e); });
}

}  // namespace cabsim::cab
