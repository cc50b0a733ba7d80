#pragma once
// Adapters for equipment a school may own (shared/design/PROTOCOLS-EXTERNAL.md): the Moog
// 6DOF2000E Ethernet interface and Live for Speed OutSim. Layouts as documented there; check
// signs and offsets against the base's manual before driving real hardware.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "motion/cueing.hpp"

namespace cabsim::motion {

// Moog motion command words.
enum class MoogCommand : std::uint32_t {
  disable = 220, park = 210, low_limit_enable = 200, low_limit_disable = 190, engage = 180, start = 175,
  length_mode = 172, dof_mode = 170, reset = 160, inhibit = 150, mda_mode = 140, new_position = 130,
};

inline constexpr std::uint16_t kMoogPort = 991;
inline constexpr double kMoogPeriod = 1.0 / 60.0;

// Eight big-endian words: MCW, roll, pitch, heave, surge, yaw, lateral (float, DOF mode), spare.
std::array<std::uint8_t, 32> moog_encode_command(MoogCommand mcw, const Pose& pose);

// What the host asks of the base for each of cabsim's platform states: the engage word while
// engaging, new positions while engaged or parking down (the ramp is cabsim's), park otherwise.
MoogCommand moog_command_for(PlatformState state);

struct MoogFeedback {
  std::uint32_t faults = 0, discrete_io = 0, state_word = 0;
  std::array<float, 6> dof{};  // roll, pitch, heave, surge, yaw, lateral
  int machine_state() const { return static_cast<int>(state_word & 0xF); }
  int command_mode() const { return static_cast<int>((state_word >> 5) & 0x3); }
};

// Ten big-endian words; anything else (wrong size, non-finite feedback) is refused.
std::optional<MoogFeedback> moog_decode_response(std::span<const std::uint8_t> bytes);
const char* moog_machine_state_name(int state);
// Fault 1, 2 and 3 (machine states 8, 9, 10): the base has stopped itself and will not move again
// until it is reset; a latched fault bit in another state (a watchdog trip long past) is not.
bool moog_state_is_fault(int state);
// The asserted fault bits by name, comma separated ("" when none).
std::string moog_fault_names(std::uint32_t faults);

// Live for Speed OutSim (64 bytes, 68 with id): the vehicle's motion for motion software that
// does its own washout. Inputs in cabsim's frames: world x east, y north, z up; yaw 0 facing east.
struct OutSimState {
  double time_s = 0;
  Vec3 angular_velocity_world{0, 0, 0};  // rad/s
  double yaw = 0, pitch = 0, roll = 0;    // vehicle attitude, rad (ISO: pitch positive nose down)
  Vec3 acceleration_world{0, 0, 0};      // m/s²
  Vec3 velocity_world{0, 0, 0};          // m/s
  Vec3 position_world{0, 0, 0};          // m
};
std::array<std::uint8_t, 68> outsim_encode(const OutSimState& s, std::optional<std::int32_t> id, std::size_t& size);

}  // namespace cabsim::motion
