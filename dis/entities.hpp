#pragma once
// The entities other simulators announce over DIS, inside a cab's session: each one seen is a
// remote vehicle (sim/core/remote_vehicles.hpp: the render draws it, the sound hears it), posed
// every tick by the dead reckoning its latest PDU names, from where that PDU put it. Signals:
//   dis/entities                     entities live now (a PDU within stale_after_s)
//   dis/pdus_received, dis/pdus_dropped  good PDUs applied; bad ones dropped (all reasons)
//   dis/S_A_E/x, y, z, roll, pitch, yaw, speed, age_s, stale, in_world, length_m,
//   dis/S_A_E/engine_rpm, throttle, lamp/brake, indicator_left, indicator_right
// for the entity site S, application A, entity E (declared when first seen, logged = false:
// --log-signals 'dis/*'). No PDU for stale_after_s: stale, held where it was; after
// remove_after_s it leaves the world (its signals stay); a new PDU brings it back.
//
// Fed only through apply() with the datagrams the DIS part recorded as the step's arrivals, so a
// replay, fed the same bytes at the same steps, moves it identically without a network.
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dis/dead_reckoning.hpp"
#include "dis/geodesy.hpp"
#include "dis/pdu.hpp"
#include "sim/core/game_manager.hpp"
#include "sim/core/remote_vehicles.hpp"
#include "sim/core/signals.hpp"

namespace cabsim::dis {

struct EntityTableDef {
  EntityId own;                 // this cab's id: its own PDUs (looped back) are ignored
  std::uint8_t exercise = 1;    // PDUs of other exercises are ignored
  double stale_after_s = 6.0;   // a heartbeat (5 s) missed
  double remove_after_s = 12.0;
};

// One entity as the summary gives it.
struct EntityReport {
  EntityId id;
  std::string vehicle_kind;  // the shipped kind drawn for its type ("" none: the default body)
  std::string marking;
  std::array<double, 6> pose{};  // x, y, z (m), roll, pitch, yaw (rad) in the session's world, last published
  bool in_world = false;
  std::uint64_t pdus = 0;
};

// How many datagrams were dropped, by reason (describe(Rejection) names them).
struct DropCounts {
  std::uint64_t truncated = 0, length_mismatch = 0, wrong_version = 0, not_entity_state = 0, implausible = 0;
  std::uint64_t total() const { return truncated + length_mismatch + wrong_version + not_entity_state + implausible; }
};

class EntityTable final : public GameActor {
public:
  EntityTable(const EntityTableDef& def, const LocalFrame& frame, SignalTable& signals, RemoteVehicles& remote);
  ~EntityTable() override;

  // One datagram as it arrived: decoded, checked, applied or counted.
  void apply_datagram(const std::uint8_t* data, std::size_t size, double now_s);
  void advance(const TickContext& ctx) override;

  std::uint64_t pdus_applied() const { return applied_; }
  std::uint64_t ignored_own_or_other_exercise() const { return ignored_; }
  const DropCounts& dropped() const { return dropped_; }
  std::size_t entities_seen() const { return entities_.size(); }
  bool knows(const EntityId& id) const { return index_.count(id) != 0; }
  // The entity's pose in the session's world at its last publish: (x, y, z, roll, pitch, yaw).
  std::array<double, 6> pose(const EntityId& id) const;
  bool in_world(const EntityId& id) const;
  std::vector<EntityReport> report() const;
  // The entities by index (the order they were first seen), for the part that gives them bodies:
  // how many, each one's kind, and its pose (x, y, z, roll, pitch, yaw) in the session's world at
  // `t_s` by its dead reckoning, or nullopt when it is out of the world then.
  std::size_t size() const { return entities_.size(); }
  const std::string& vehicle_kind(std::size_t i) const;
  std::optional<std::array<double, 6>> pose_at(std::size_t i, double t_s) const;

private:
  struct Entity;
  Entity& entity(const EntityStatePdu& pdu);
  std::array<double, 6> local_pose(const Entity& e, double now_s) const;
  void publish(Entity& e, double now_s);

  EntityTableDef def_;
  LocalFrame frame_;
  SignalTable& signals_;
  RemoteVehicles& remote_;
  std::vector<std::unique_ptr<Entity>> entities_;
  std::map<EntityId, std::size_t> index_;
  Signal live_, received_, dropped_signal_;
  std::uint64_t applied_ = 0, ignored_ = 0;
  DropCounts dropped_;
};

// "S_A_E": the entity's part of its signal names.
std::string signal_key(const EntityId& id);

}  // namespace cabsim::dis
