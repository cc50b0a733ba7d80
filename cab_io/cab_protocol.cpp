#include "cab_io/cab_protocol.hpp"

#include <charconv>
#include <cstdio>

namespace cabsim::cab {

namespace {

constexpr char kHex[] = "0123456789ABCDEF";

int hex_digit_upper(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Splits off the "*HH" and checks it; on success `payload` is the text between '$' and '*'.
LineError check_frame(std::string_view line, std::string_view& payload) {
  if (line.size() < 4 || line.front() != '$') return LineError::no_checksum;
  const std::size_t star = line.size() - 3;
  if (line[star] != '*') return LineError::no_checksum;
  const int hi = hex_digit_upper(line[star + 1]);
  const int lo = hex_digit_upper(line[star + 2]);
  payload = line.substr(1, star - 1);
  if (hi < 0 || lo < 0) return LineError::bad_checksum;
  if (nmea_checksum(payload) != static_cast<std::uint8_t>(hi * 16 + lo)) return LineError::bad_checksum;
  return LineError::none;
}

// Splits `payload` at commas into exactly N fields (the sentence name first).
template <std::size_t N>
bool split_fields(std::string_view payload, std::array<std::string_view, N>& fields) {
  std::size_t count = 0;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = payload.find(',', start);
    if (count == N) return false;
    fields[count++] = payload.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return count == N;
}

// A decimal integer in [lo, hi]: bad_number when it is not one, out_of_range when outside (more
// than seven characters is out of range for every field of these sentences).
LineError decimal(std::string_view text, int lo, int hi, int& out) {
  if (text.empty() || text.size() > 7) return text.empty() ? LineError::bad_number : LineError::out_of_range;
  int v = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || ptr != text.data() + text.size()) return LineError::bad_number;
  if (v < lo || v > hi) return LineError::out_of_range;
  out = v;
  return LineError::none;
}

// A hex bit field of 1..4 digits, either case, with no bit outside `mask`.
LineError hex_bits(std::string_view text, unsigned mask, unsigned& out) {
  if (text.empty() || text.size() > 4) return text.empty() ? LineError::bad_number : LineError::out_of_range;
  unsigned v = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v, 16);
  if (ec != std::errc() || ptr != text.data() + text.size()) return LineError::bad_number;
  if ((v & ~mask) != 0) return LineError::out_of_range;
  out = v;
  return LineError::none;
}

// Appends "*HH" to `text` (which starts with '$') and returns it.
std::string with_checksum(const char* text, int length) {
  std::string line(text, static_cast<std::size_t>(length));
  const std::uint8_t sum = nmea_checksum(std::string_view(line).substr(1));
  line += '*';
  line += kHex[sum >> 4];
  line += kHex[sum & 0xF];
  return line;
}

}  // namespace

const char* describe(LineError e) {
  switch (e) {
    case LineError::none: return "ok";
    case LineError::too_long: return "line too long";
    case LineError::truncated: return "line truncated (new '$' before its end)";
    case LineError::no_checksum: return "no '*HH' checksum";
    case LineError::bad_checksum: return "checksum mismatch";
    case LineError::wrong_sentence: return "wrong sentence";
    case LineError::field_count: return "wrong number of fields";
    case LineError::bad_number: return "field is not a number";
    case LineError::out_of_range: return "field out of range";
  }
  return "unknown";
}

std::uint8_t nmea_checksum(std::string_view payload) {
  std::uint8_t sum = 0;
  for (char c : payload) sum = static_cast<std::uint8_t>(sum ^ static_cast<std::uint8_t>(c));
  return sum;
}

std::string encode_cabin(const CabInFrame& f) {
  char text[96];
  const int n = std::snprintf(text, sizeof text, "$CABIN,%u,%d,%d,%d,%d,%d,%X", static_cast<unsigned>(f.seq), f.steer,
                              f.throttle, f.brake, f.clutch, f.gear, static_cast<unsigned>(f.buttons));
  return with_checksum(text, n);
}

std::string encode_cabout(const CabOutFrame& f) {
  char text[112];
  const int n = std::snprintf(text, sizeof text, "$CABOUT,%u,%d,%d,%d,%X,%d", static_cast<unsigned>(f.seq),
                              f.speed_kmh_x10, f.rpm, f.gear, static_cast<unsigned>(f.lamps), f.steer_torque_mnm);
  return with_checksum(text, n);
}

LineError parse_cabin(std::string_view line, CabInFrame& out) {
  std::string_view payload;
  if (const LineError e = check_frame(line, payload); e != LineError::none) return e;
  if (payload.substr(0, payload.find(',')) != "CABIN") return LineError::wrong_sentence;
  std::array<std::string_view, 8> field;
  if (!split_fields(payload, field)) return LineError::field_count;
  CabInFrame f;
  int seq = 0;
  unsigned buttons = 0;
  LineError e = decimal(field[1], 0, 65535, seq);
  if (e == LineError::none) e = decimal(field[2], -kSteerRawMax, kSteerRawMax, f.steer);
  if (e == LineError::none) e = decimal(field[3], 0, kPedalRawMax, f.throttle);
  if (e == LineError::none) e = decimal(field[4], 0, kPedalRawMax, f.brake);
  if (e == LineError::none) e = decimal(field[5], 0, kPedalRawMax, f.clutch);
  if (e == LineError::none) e = decimal(field[6], kGearMin, kGearMax, f.gear);
  if (e == LineError::none) e = hex_bits(field[7], kButtonMask, buttons);
  if (e != LineError::none) return e;
  f.seq = static_cast<std::uint16_t>(seq);
  f.buttons = static_cast<std::uint16_t>(buttons);
  out = f;
  return LineError::none;
}

LineError parse_cabout(std::string_view line, CabOutFrame& out) {
  std::string_view payload;
  if (const LineError e = check_frame(line, payload); e != LineError::none) return e;
  if (payload.substr(0, payload.find(',')) != "CABOUT") return LineError::wrong_sentence;
  std::array<std::string_view, 7> field;
  if (!split_fields(payload, field)) return LineError::field_count;
  CabOutFrame f;
  int seq = 0;
  unsigned lamps = 0;
  LineError e = decimal(field[1], 0, 65535, seq);
  if (e == LineError::none) e = decimal(field[2], -99999, 99999, f.speed_kmh_x10);
  if (e == LineError::none) e = decimal(field[3], 0, 99999, f.rpm);
  if (e == LineError::none) e = decimal(field[4], kGearMin, kGearMax, f.gear);
  if (e == LineError::none) e = hex_bits(field[5], 0x7F, lamps);
  if (e == LineError::none) e = decimal(field[6], -999999, 999999, f.steer_torque_mnm);
  if (e != LineError::none) return e;
  f.seq = static_cast<std::uint16_t>(seq);
  f.lamps = static_cast<std::uint8_t>(lamps);
  out = f;
  return LineError::none;
}

}  // namespace cabsim::cab
