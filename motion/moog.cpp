#include "motion/moog.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>

namespace cabsim::motion {

namespace {
void put_be(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (24 - 8 * i));
}
std::uint32_t get_be(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}
void put_le(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_le_f(std::uint8_t* p, double v) { put_le(p, std::bit_cast<std::uint32_t>(static_cast<float>(v))); }
}  // namespace

std::array<std::uint8_t, 32> moog_encode_command(MoogCommand mcw, const Pose& pose) {
  std::array<std::uint8_t, 32> d{};
  put_be(d.data(), static_cast<std::uint32_t>(mcw));
  const std::array<double, 6> dof{pose.roll, pose.pitch, pose.z, pose.x, pose.yaw, pose.y};
  for (std::size_t i = 0; i < 6; ++i) put_be(d.data() + 4 + 4 * i, std::bit_cast<std::uint32_t>(static_cast<float>(dof[i])));
  return d;
}

MoogCommand moog_command_for(PlatformState state) {
  switch (state) {
    case PlatformState::engaging: return MoogCommand::engage;
    case PlatformState::engaged:
    case PlatformState::parking: return MoogCommand::new_position;
    default: return MoogCommand::park;
  }
}

std::optional<MoogFeedback> moog_decode_response(std::span<const std::uint8_t> b) {
  if (b.size() != 40) return std::nullopt;
  MoogFeedback f;
  f.faults = get_be(b.data());
  f.discrete_io = get_be(b.data() + 4);
  f.state_word = get_be(b.data() + 8);
  for (std::size_t i = 0; i < 6; ++i) {
    f.dof[i] = std::bit_cast<float>(get_be(b.data() + 12 + 4 * i));
    if (!std::isfinite(f.dof[i]) || std::abs(f.dof[i]) > 100.0f) return std::nullopt;
  }
  return f;
}

const char* moog_machine_state_name(int s) {
  switch (s) {
    case 0: return "power-up";
    case 1: return "idle";
    case 2: return "standby";
    case 3: return "engaged";
    case 7: return "parking";
    case 8: return "fault 1";
    case 9: return "fault 2";
    case 10: return "fault 3";
    case 11: return "disabled";
    case 12: return "inhibited";
    default: return "unknown";
  }
}

bool moog_state_is_fault(int state) { return state >= 8 && state <= 10; }

std::string moog_fault_names(std::uint32_t faults) {
  static const char* names[16] = {"torque monitor", "envelope", "homing", "comm", "amplifier", "drive bus",
                                  "limit switch", "watchdog", "invalid frame", "command range error", "motor thermal",
                                  "low idle rate", "battery", "actuator runaway", "snubber", "e-stop"};
  std::string out;
  for (int bit = 15; bit >= 0; --bit)
    if (faults & (1u << bit)) out += (out.empty() ? "" : ", ") + std::string(names[bit]);
  return out;
}

std::array<std::uint8_t, 68> outsim_encode(const OutSimState& s, std::optional<std::int32_t> id, std::size_t& size) {
  std::array<std::uint8_t, 68> d{};
  put_le(d.data(), static_cast<std::uint32_t>(std::llround(s.time_s * 1000.0)));
  for (int i = 0; i < 3; ++i) put_le_f(d.data() + 4 + 4 * i, s.angular_velocity_world[i]);
  // LFS: heading anticlockwise from above, 0 facing +Y (north); pitch positive nose up.
  put_le_f(d.data() + 16, std::remainder(s.yaw - std::numbers::pi / 2.0, 2.0 * std::numbers::pi));
  put_le_f(d.data() + 20, -s.pitch);
  put_le_f(d.data() + 24, s.roll);
  for (int i = 0; i < 3; ++i) put_le_f(d.data() + 28 + 4 * i, s.acceleration_world[i]);
  for (int i = 0; i < 3; ++i) put_le_f(d.data() + 40 + 4 * i, s.velocity_world[i]);
  for (int i = 0; i < 3; ++i) {
    const double fixed = std::clamp(s.position_world[i] * 65536.0, -2147483648.0, 2147483647.0);
    put_le(d.data() + 52 + 4 * i, static_cast<std::uint32_t>(static_cast<std::int32_t>(std::llround(fixed))));
  }
  size = 64;
  if (id) {
    put_le(d.data() + 64, static_cast<std::uint32_t>(*id));
    size = 68;
  }
  return d;
}

}  // namespace cabsim::motion
