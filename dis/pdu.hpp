#pragma once
// The Entity State PDU of IEEE 1278.1-2012 (DIS protocol version 7), clause 7.2.2 / 5.3.2: 144
// bytes, big-endian, plus 16 bytes per variable parameter record (articulated parts; cabsim sends
// none and skips those it receives). Field by field, with the byte offsets of the standard:
//    0 header: protocol version (7), exercise id, PDU type (1 entity state), protocol family
//      (1 entity information/interaction), timestamp (4), length (2), PDU status, padding
//   12 entity id: site, application, entity (3 x 2)
//   18 force id, 19 number of variable parameter records
//   20 entity type, 28 alternative entity type: kind, domain, country (2), category,
//      subcategory, specific, extra
//   36 linear velocity (3 x float32, m/s, world: ECEF)
//   48 location (3 x float64, m, ECEF)
//   72 orientation psi, theta, phi (3 x float32, rad)
//   84 appearance (32 bits)
//   88 dead reckoning: algorithm, 15 octets of other parameters, linear acceleration (3 x float32,
//      m/s^2), angular velocity (3 x float32, rad/s, body axes)
//  128 marking: character set (1 ASCII), 11 characters
//  140 capabilities (32 bits)
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace cabsim::dis {

constexpr std::uint8_t kProtocolVersion7 = 7;
constexpr std::uint8_t kPduTypeEntityState = 1;
constexpr std::uint8_t kFamilyEntityInformation = 1;
constexpr std::size_t kEntityStateBytes = 144;
constexpr std::size_t kVariableParameterBytes = 16;
constexpr std::size_t kMarkingChars = 11;

struct EntityId {
  std::uint16_t site = 0, application = 0, entity = 0;
  bool operator==(const EntityId&) const = default;
  auto operator<=>(const EntityId&) const = default;
};

struct EntityType {
  std::uint8_t kind = 0, domain = 0;
  std::uint16_t country = 0;
  std::uint8_t category = 0, subcategory = 0, specific = 0, extra = 0;
  bool operator==(const EntityType&) const = default;
};

// SISO-REF-010 force id: 0 other, 1 friendly, 2 opposing, 3 neutral.
enum class Force : std::uint8_t { other = 0, friendly = 1, opposing = 2, neutral = 3 };

struct EntityStatePdu {
  std::uint8_t exercise = 1;
  std::uint32_t timestamp = 0;  // as on the wire (see dis_timestamp)
  EntityId id;
  std::uint8_t force = static_cast<std::uint8_t>(Force::friendly);
  std::uint8_t variable_parameters = 0;  // received ones are skipped, not kept
  EntityType type, alternative_type;
  std::array<float, 3> velocity_mps{};
  std::array<double, 3> location_m{};
  std::array<float, 3> orientation_rad{};  // psi, theta, phi
  std::uint32_t appearance = 0;
  std::uint8_t dead_reckoning = 4;         // DRM(R,V,W)
  std::array<std::uint8_t, 15> dead_reckoning_other{};
  std::array<float, 3> acceleration_mps2{};
  std::array<float, 3> angular_velocity_rad_s{};
  std::uint8_t marking_charset = 1;        // ASCII
  std::string marking;                     // up to 11 characters
  std::uint32_t capabilities = 0;
};

// The 144 bytes (no variable parameter records). The marking is cut to 11 characters.
std::vector<std::uint8_t> encode(const EntityStatePdu& pdu);

// Why a datagram was not taken; `none` for a good Entity State PDU.
enum class Rejection {
  none,
  truncated,        // shorter than a PDU header, or than its length field says
  length_mismatch,  // length field not 144 + 16 x records, or the datagram longer than it
  wrong_version,    // not protocol version 7
  not_entity_state, // another PDU type or family (counted apart: legal DIS, not for us)
  implausible,      // not finite, off the Earth, faster than anything, or no such algorithm
};
const char* describe(Rejection r);

struct Decoded {
  std::optional<EntityStatePdu> pdu;
  Rejection rejection = Rejection::none;
};
// Never throws, never reads past `size`.
Decoded decode(const std::uint8_t* data, std::size_t size);

// DIS timestamp (1278.1 6.2.88): the time past the hour in units of 3600 s / 2^31, shifted left
// by one, the low bit 0 for a relative timestamp (cabsim's clocks are not synchronized).
std::uint32_t dis_timestamp(double seconds);

}  // namespace cabsim::dis
