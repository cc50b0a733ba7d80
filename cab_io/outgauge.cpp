#include "cab_io/outgauge.hpp"

#include <algorithm>
#include <bit>

namespace cabsim::cab {

namespace {

// Writes little-endian whatever the host's order is.
class Writer {
public:
  explicit Writer(std::array<std::uint8_t, kOutGaugeSize>& out) : out_(out) {}
  void u8(std::uint8_t v) { out_[at_++] = v; }
  void u16(std::uint16_t v) {
    u8(static_cast<std::uint8_t>(v));
    u8(static_cast<std::uint8_t>(v >> 8));
  }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void f32(float v) { u32(std::bit_cast<std::uint32_t>(v)); }
  // Fixed-size text field, zero-padded; the last byte stays 0 when `terminated`.
  void text(const std::string& s, std::size_t size, bool terminated) {
    const std::size_t n = std::min(s.size(), terminated ? size - 1 : size);
    for (std::size_t i = 0; i < size; ++i) u8(i < n ? static_cast<std::uint8_t>(s[i]) : 0);
  }
  std::size_t at() const { return at_; }

private:
  std::array<std::uint8_t, kOutGaugeSize>& out_;
  std::size_t at_ = 0;
};

}  // namespace

std::array<std::uint8_t, kOutGaugeSize> encode_outgauge(const OutGaugeData& d) {
  std::array<std::uint8_t, kOutGaugeSize> out{};
  Writer w(out);
  w.u32(d.time_ms);
  w.text(d.car, 4, false);
  w.u16(d.flags);
  w.u8(static_cast<std::uint8_t>(std::clamp(d.gear + 1, 0, 255)));  // LFS: 0 reverse, 1 neutral, 2 first
  w.u8(0);                                                           // plid
  w.f32(d.speed_mps);
  w.f32(d.rpm);
  w.f32(d.turbo_bar);
  w.f32(d.eng_temp_c);
  w.f32(d.fuel);
  w.f32(d.oil_pressure_bar);
  w.f32(d.oil_temp_c);
  w.u32(d.dash_lights);
  w.u32(d.show_lights);
  w.f32(d.throttle);
  w.f32(d.brake);
  w.f32(d.clutch);
  w.text(d.display1, 16, true);
  w.text(d.display2, 16, true);
  return out;
}

}  // namespace cabsim::cab
