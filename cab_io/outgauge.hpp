#pragma once
// Live for Speed OutGauge datagrams (PROTOCOLS-EXTERNAL), so dashboard software and shift-light
// hardware a school already owns read cabsim unchanged. 92 bytes, little-endian, no trailing ID.
#include <array>
#include <cstdint>
#include <string>

namespace cabsim::cab {

// Light bits of dash_lights / show_lights.
namespace outgauge_light {
inline constexpr std::uint32_t handbrake = 1u << 2;
inline constexpr std::uint32_t signal_left = 1u << 5;
inline constexpr std::uint32_t signal_right = 1u << 6;
inline constexpr std::uint32_t signal_any = 1u << 7;
inline constexpr std::uint32_t oil_warning = 1u << 8;
inline constexpr std::uint32_t abs = 1u << 10;
inline constexpr std::uint32_t engine_damage = 1u << 11;
inline constexpr std::uint32_t dipped_beam = 1u << 14;
}  // namespace outgauge_light

inline constexpr std::uint16_t kOutGaugeMetric = 16384;  // km units
inline constexpr std::uint16_t kOutGaugeBar = 32768;     // pressures in bar

struct OutGaugeData {
  std::uint32_t time_ms = 0;
  std::string car = "CABS";       // first four characters are sent
  std::uint16_t flags = kOutGaugeMetric | kOutGaugeBar;
  int gear = 0;                   // cabsim's: -1 reverse, 0 neutral, 1.. forward
  float speed_mps = 0.0f;         // magnitude
  float rpm = 0.0f;
  float turbo_bar = 0.0f, eng_temp_c = 0.0f, fuel = 0.0f, oil_pressure_bar = 0.0f, oil_temp_c = 0.0f;
  std::uint32_t dash_lights = 0;  // lights this dashboard is driven for
  std::uint32_t show_lights = 0;  // lights on now
  float throttle = 0.0f, brake = 0.0f, clutch = 0.0f;
  std::string display1, display2;  // up to 15 characters each
};

inline constexpr std::size_t kOutGaugeSize = 92;
std::array<std::uint8_t, kOutGaugeSize> encode_outgauge(const OutGaugeData& d);

}  // namespace cabsim::cab
