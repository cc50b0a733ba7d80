#include "dis/pdu.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

namespace cabsim::dis {

namespace {
// Plausibility limits: a location this far from the Earth's centre is within about 120 km of the
// surface (the ellipsoid is 6356.8 to 6378.1 km); no entity of an exercise moves faster than
// this (orbital speed), accelerates harder, or turns faster.
constexpr double kMinRadiusM = 6.25e6, kMaxRadiusM = 6.5e6;
constexpr double kMaxSpeedMps = 8000.0;
constexpr double kMaxAccelerationMps2 = 1000.0;
constexpr double kMaxRateRadS = 100.0;
constexpr double kMaxAngleRad = 7.0;  // a little over 2 pi: senders may not wrap

class Writer {
public:
  explicit Writer(std::vector<std::uint8_t>& out) : out_(out) {}
  void u8(std::uint8_t v) { out_.push_back(v); }
  void u16(std::uint16_t v) {
    u8(static_cast<std::uint8_t>(v >> 8));
    u8(static_cast<std::uint8_t>(v));
  }
  void u32(std::uint32_t v) {
    u16(static_cast<std::uint16_t>(v >> 16));
    u16(static_cast<std::uint16_t>(v));
  }
  void u64(std::uint64_t v) {
    u32(static_cast<std::uint32_t>(v >> 32));
    u32(static_cast<std::uint32_t>(v));
  }
  void f32(float v) { u32(std::bit_cast<std::uint32_t>(v)); }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
  void type(const EntityType& t) {
    u8(t.kind);
    u8(t.domain);
    u16(t.country);
    u8(t.category);
    u8(t.subcategory);
    u8(t.specific);
    u8(t.extra);
  }

private:
  std::vector<std::uint8_t>& out_;
};

class Reader {
public:
  explicit Reader(const std::uint8_t* p) : p_(p) {}
  std::uint8_t u8() { return *p_++; }
  std::uint16_t u16() {
    const std::uint16_t hi = u8();
    return static_cast<std::uint16_t>(hi << 8 | u8());
  }
  std::uint32_t u32() {
    const std::uint32_t hi = u16();
    return hi << 16 | u16();
  }
  std::uint64_t u64() {
    const std::uint64_t hi = u32();
    return hi << 32 | u32();
  }
  float f32() { return std::bit_cast<float>(u32()); }
  double f64() { return std::bit_cast<double>(u64()); }
  EntityType type() {
    EntityType t;
    t.kind = u8();
    t.domain = u8();
    t.country = u16();
    t.category = u8();
    t.subcategory = u8();
    t.specific = u8();
    t.extra = u8();
    return t;
  }

private:
  const std::uint8_t* p_;
};

template <typename T>
bool all_finite_below(const std::array<T, 3>& v, double limit) {
  for (T x : v)
    if (!std::isfinite(x) || std::abs(static_cast<double>(x)) > limit) return false;
  return true;
}

bool plausible(const EntityStatePdu& p) {
  for (double x : p.location_m)
    if (!std::isfinite(x)) return false;
  const double r = std::hypot(p.location_m[0], p.location_m[1], p.location_m[2]);
  return r >= kMinRadiusM && r <= kMaxRadiusM && all_finite_below(p.velocity_mps, kMaxSpeedMps) &&
         all_finite_below(p.acceleration_mps2, kMaxAccelerationMps2) &&
         all_finite_below(p.angular_velocity_rad_s, kMaxRateRadS) && all_finite_below(p.orientation_rad, kMaxAngleRad) &&
         p.dead_reckoning <= 9;  // 0 other, 1 static, 2..9 FPW RPW RVW FVW FPB RPB RVB FVB
}
}  // namespace

std::vector<std::uint8_t> encode(const EntityStatePdu& p) {
  std::vector<std::uint8_t> out;
  out.reserve(kEntityStateBytes);
  Writer w(out);
  w.u8(kProtocolVersion7);
  w.u8(p.exercise);
  w.u8(kPduTypeEntityState);
  w.u8(kFamilyEntityInformation);
  w.u32(p.timestamp);
  w.u16(static_cast<std::uint16_t>(kEntityStateBytes));
  w.u8(0);  // PDU status: no flags for an entity state
  w.u8(0);  // padding
  w.u16(p.id.site);
  w.u16(p.id.application);
  w.u16(p.id.entity);
  w.u8(p.force);
  w.u8(0);  // no variable parameter records
  w.type(p.type);
  w.type(p.alternative_type);
  for (float v : p.velocity_mps) w.f32(v);
  for (double v : p.location_m) w.f64(v);
  for (float v : p.orientation_rad) w.f32(v);
  w.u32(p.appearance);
  w.u8(p.dead_reckoning);
  for (std::uint8_t b : p.dead_reckoning_other) w.u8(b);
  for (float v : p.acceleration_mps2) w.f32(v);
  for (float v : p.angular_velocity_rad_s) w.f32(v);
  w.u8(p.marking_charset);
  for (std::size_t k = 0; k < kMarkingChars; ++k) w.u8(k < p.marking.size() ? static_cast<std::uint8_t>(p.marking[k]) : 0);
  w.u32(p.capabilities);
  return out;
}

const char* describe(Rejection r) {
  switch (r) {
    case Rejection::none: return "good";
    case Rejection::truncated: return "truncated";
    case Rejection::length_mismatch: return "length field does not match";
    case Rejection::wrong_version: return "not DIS protocol version 7";
    case Rejection::not_entity_state: return "not an entity state PDU";
    case Rejection::implausible: return "implausible values (not finite, off the Earth, or too fast)";
  }
  return "?";
}

Decoded decode(const std::uint8_t* data, std::size_t size) {
  constexpr std::size_t kHeaderBytes = 12;
  if (data == nullptr || size < kHeaderBytes) return {std::nullopt, Rejection::truncated};
  if (data[0] != kProtocolVersion7) return {std::nullopt, Rejection::wrong_version};
  if (data[2] != kPduTypeEntityState || data[3] != kFamilyEntityInformation) return {std::nullopt, Rejection::not_entity_state};
  if (size < kEntityStateBytes) return {std::nullopt, Rejection::truncated};
  const std::size_t length = static_cast<std::size_t>(data[8]) << 8 | data[9];
  const std::size_t records = data[19];
  if (length != kEntityStateBytes + records * kVariableParameterBytes) return {std::nullopt, Rejection::length_mismatch};
  if (size < length) return {std::nullopt, Rejection::truncated};
  if (size > length) return {std::nullopt, Rejection::length_mismatch};  // one PDU a datagram here

  Reader r(data + 1);
  EntityStatePdu p;
  p.exercise = r.u8();
  r.u8();
  r.u8();
  p.timestamp = r.u32();
  r.u16();
  r.u8();
  r.u8();
  p.id.site = r.u16();
  p.id.application = r.u16();
  p.id.entity = r.u16();
  p.force = r.u8();
  p.variable_parameters = r.u8();
  p.type = r.type();
  p.alternative_type = r.type();
  for (float& v : p.velocity_mps) v = r.f32();
  for (double& v : p.location_m) v = r.f64();
  for (float& v : p.orientation_rad) v = r.f32();
  p.appearance = r.u32();
  p.dead_reckoning = r.u8();
  for (std::uint8_t& b : p.dead_reckoning_other) b = r.u8();
  for (float& v : p.acceleration_mps2) v = r.f32();
  for (float& v : p.angular_velocity_rad_s) v = r.f32();
  p.marking_charset = r.u8();
  for (std::size_t k = 0; k < kMarkingChars; ++k) {
    const char c = static_cast<char>(r.u8());
    if (c == '\0') break;
    p.marking += c;
  }
  Reader caps(data + 140);
  p.capabilities = caps.u32();
  if (!plausible(p)) return {std::nullopt, Rejection::implausible};
  return {std::move(p), Rejection::none};
}

std::uint32_t dis_timestamp(double seconds) {
  double past_hour = std::fmod(seconds, 3600.0);
  if (!std::isfinite(past_hour) || past_hour < 0.0) past_hour = 0.0;
  const auto units = static_cast<std::uint32_t>(std::min(past_hour / 3600.0 * 2147483648.0, 2147483647.0));
  return units << 1;  // low bit 0: relative
}

}  // namespace cabsim::dis
