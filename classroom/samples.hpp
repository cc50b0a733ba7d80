#pragma once
// What cabs and the instructor station tell each other, as plain C++ values: the mirrors of the
// IDL types in classroom.idl (only dds_link.cpp sees Cyclone's generated C types), their checks
// and their JSON form (a cab's recording keeps what arrived as JSON, so a replay needs no network).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace cabsim::classroom {

// The version of the topics' types this build speaks (classroom.idl's kTypeVersion).
inline constexpr std::uint32_t kTypeVersion = 3;
// The most scenario objects an entity state carries (the IDL's sequence bound).
inline constexpr std::size_t kMaxObjects = 256;
// The longest cab id (the IDL's string<32>).
inline constexpr std::size_t kMaxCabIdLength = 32;
// A pose farther than this from the map's origin is out of any training ground (a garbled sample).
inline constexpr double kMaxWorldExtent_m = 1.0e6;

struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;
};

struct WheelPose {
  double steer_rad = 0.0;   // road wheel angle, + left
  double spin_rad_s = 0.0;  // about the axle, + rolling forward
  double travel_m = 0.0;    // suspension compression
};

// A scenario object as the cab's physics has it (object/N/x, y, z, roll, pitch, yaw, enabled).
struct ObjectPose {
  Vec3 position_m, attitude_rad;  // roll, pitch, yaw
  bool enabled = true;
};

enum LampBits : std::uint32_t { kLampBrake = 1, kLampIndicatorLeft = 2, kLampIndicatorRight = 4, kLampHeadlights = 8 };

// One cab's motion at one of its external steps.
struct EntityState {
  std::string cab_id;
  std::uint32_t type_version = kTypeVersion;
  std::uint64_t sample_number = 0;
  std::string vehicle_kind;
  double time_s = 0.0;            // the sender's simulation time of this pose
  std::int64_t sent_unix_ns = 0;  // the sender's wall clock when it published
  Vec3 position_m, attitude_rad, velocity_mps, angular_velocity_rad_s, acceleration_mps2;
  std::vector<WheelPose> wheels;
  std::uint32_t lamps = 0;
  double engine_rpm = 0.0;  // what the others hear
  double throttle = 0.0;    // 0..1
  // A contact with another cab during the step (that cab's id, "" none) and the impulse this
  // cab's body got from it (N s, world): the other cab applies the opposite one if its own
  // physics did not see the contact (DIS's Collision PDU, in the state).
  std::string contact_with;
  Vec3 contact_impulse_ns;
  // The conditions the cab draws (weather/visibility_m, weather/time_of_day_h): an image
  // generator draws the same fog and sun. Not in the recording's form (the peers do not use them).
  double visibility_m = 3000.0;  // 1 .. 100000
  double time_of_day_h = 12.0;   // 0 .. 24
  // The scenario's objects, in its order (at most kMaxObjects): an image generator draws them
  // where the cab's physics has them. Not in the recording's form either.
  std::vector<ObjectPose> objects;
};

// One cab's session, as the instructor station lists it.
struct SessionRecord {
  std::string cab_id;
  std::uint32_t type_version = kTypeVersion;
  std::string trainee, vehicle_kind, exercise;
  std::string state = "running";  // running, paused, safe_state, estop, ended
  double time_s = 0.0, x_m = 0.0, y_m = 0.0, yaw_rad = 0.0, speed_mps = 0.0;
  double score = 0.0;
  std::vector<std::string> alarms;  // stuck, off_route, speeding, collision, estop, link_lost
  std::string console_url;          // the cab's own console, without its token; "" when none
  std::string scenario;             // the scenario file the cab runs, as it named it ("" unknown)
};

struct ScoringEvent {
  std::string cab_id;
  std::uint32_t type_version = kTypeVersion;
  double time_s = 0.0, x_m = 0.0, y_m = 0.0;
  std::string criterion, what;
  double penalty = 0.0;
};

// From the station: pause, resume or estop, to one cab or to "*" (every cab).
struct Command {
  std::string target;
  std::uint32_t type_version = kTypeVersion;
  std::uint64_t command_number = 0;
  std::string action;
};

// A sample as a reader got it: which writer sent it (two writers of one cab id are two cabs
// claiming it) and when it arrived.
template <class T>
struct Received {
  T sample;
  std::uint64_t writer = 0;
  std::int64_t received_unix_ns = 0;
};

// Why a sample must be dropped ("" when it may be used): a foreign type version, an empty or
// overlong id, a non-finite number, a pose out of the world.
std::string check(const EntityState& s);
std::string check(const SessionRecord& r);
std::string check(const Command& c);

// A cab id as the command line gives it: 1..32 of [A-Za-z0-9_-] (it becomes part of signal names,
// peer/ID/x). Returns the reason it is not, "" when it is.
std::string check_cab_id(const std::string& id);

// The recording's form: what a receiver uses (the pose in doubles, the rest to a float's
// precision; not the vehicle kind, which the cab's announcement carries, nor the send time).
nlohmann::json to_json(const EntityState& s);
// The recording's form back; throws nlohmann::json::exception on a malformed body.
EntityState entity_state_from_json(const nlohmann::json& j);
nlohmann::json to_json(const SessionRecord& r);

}  // namespace cabsim::classroom
