#pragma once
// The other cabs of the classroom inside one cab's session: each is a kinematic Bullet body (its
// own vehicle's collision box) that the cab's body can hit, posed every tick by dead reckoning
// from its latest sample, and a set of signals (CONTRACT "Classroom"):
//   classroom/peers        remote cabs live now (a sample within the last stale_after_s)
//   classroom/collision    bool: this cab's body touches another cab's (or did within 1 s)
//   classroom/collisions   collisions with other cabs so far (contacts 1 s apart are one)
//   classroom/slot         this cab's place in the column (0: the lead)
//   classroom/own_length_m this cab's body length (the exercises' gap_to)
//   peer/ID/x, y, z, yaw, pitch, roll, speed, age_s, stale, contact, in_world, length_m
//   peer/ID/wheel/N/steer, spin, travel   (the render poses the remote cab's wheels)
//   peer/ID/engine_rpm, throttle (the sound), peer/ID/lamp/brake, indicator_left, indicator_right
// declared when a cab is first seen (not in the log's standard columns: --log-signals peer/*).
// A cab with no sample for stale_after_s is stale (held where it was), after remove_after_s it
// leaves the world (its signals stay, stale); a new sample brings it back. A cab that enters the
// world inside this one (two cabs on one start) is a ghost until they are apart.
//
// It is fed only through apply() with the JSON bodies the classroom part polls (and the session
// records), so a replay, fed the recorded bodies at the same steps, moves the bodies and the
// signals identically without a network.
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "classroom/dead_reckoning.hpp"
#include "sim/core/game_manager.hpp"
#include "sim/core/remote_vehicles.hpp"
#include "sim/core/signals.hpp"

class btRigidBody;

namespace cabsim::vehicle {
class PhysicsWorld;
}

namespace cabsim::classroom {

struct PeerTableDef {
  std::string own_id;          // this cab's id (another cab's contact report names it)
  int slot = 0;                // this cab's place in the column (--classroom-slot)
  // A contact another cab reports is applied here only if this cab's own physics has not touched
  // that cab for this long (else both physics would push: twice the impulse).
  double own_contact_memory_s = 0.2;
  double stale_after_s = 1.0;
  double remove_after_s = 5.0;
  DeadReckoningDef dead_reckoning;
};

// The size of a remote cab's body, from its vehicle file (recorded with its first sample).
struct PeerBody {
  std::array<double, 3> size_m = {4.6, 2.1, 1.2};
  std::array<double, 3> offset_m = {0.0, 0.0, 0.4};  // box centre from the CG
  std::size_t wheels = 4;
  bool known_kind = false;  // sized from this installation's file of that vehicle (else the default box)
};

class PeerTable final : public GameActor {
public:
  // Each cab seen is also entered in `remote` (the render draws it from there).
  PeerTable(const PeerTableDef& def, vehicle::PhysicsWorld& physics, btRigidBody& own_body, SignalTable& signals,
            RemoteVehicles& remote);
  ~PeerTable() override;

  // One step's arrivals: {"new": [{"id", "vehicle", "size", "offset", "wheels"}], "states":
  // [EntityState as JSON, with "age_s"], "dropped": N}. Throws nlohmann::json::exception on a
  // malformed body (a damaged recording).
  void apply(const nlohmann::json& body, double now_s);
  // Declares a cab's signals and body before any sample of it (a replay's first step, or the cabs
  // found before the session began).
  void add_peer(const std::string& id, const std::string& vehicle_kind, const PeerBody& body);

  void synchronize(const TickContext& ctx) override;
  void advance(const TickContext& ctx) override;

  bool knows(const std::string& id) const { return index_.count(id) != 0; }
  std::vector<std::string> ids() const;
  bool in_world(const std::string& id) const;  // its body is in the physics world now
  std::uint64_t samples_applied() const { return samples_applied_; }
  std::uint64_t samples_dropped() const { return samples_dropped_; }
  std::uint64_t collisions() const { return collisions_; }
  // The contact of the step just done, for this cab's entity state: the cab its body touched
  // hardest ("" none) and the impulse its body got from it (N s, world); then starts anew.
  std::pair<std::string, Vec3> take_contact();
  // The samples' age at arrival, publish to applied (s), of every sample applied so far.
  const std::vector<double>& arrival_ages_s() const { return ages_s_; }

private:
  struct Peer;
  void set_in_world(Peer& p, bool in);
  void publish(Peer& p, double now_s);
  void update_ghost(Peer& p, bool entering);

  PeerTableDef def_;
  vehicle::PhysicsWorld& physics_;
  btRigidBody& own_body_;
  SignalTable& signals_;
  RemoteVehicles& remote_;
  std::vector<std::unique_ptr<Peer>> peers_;
  std::map<std::string, std::size_t> index_;
  Signal live_, collision_, collisions_signal_;
  std::uint64_t samples_applied_ = 0, samples_dropped_ = 0, collisions_ = 0;
  double last_contact_s_ = -1e9;  // this cab's body last touched another cab (or was told so)
  Vec3 pending_impulse_ns_;   // reported by other cabs, applied to this cab's body at the next tick
  double reported_at_s_ = -1e9;  // when another cab last reported a contact with this one
  std::vector<double> ages_s_;
};

}  // namespace cabsim::classroom
