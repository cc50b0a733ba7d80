#include "dis/entities.hpp"

#include <algorithm>
#include <cmath>

#include "dis/entity_types.hpp"
#include "dis/sender.hpp"

namespace cabsim::dis {

std::string signal_key(const EntityId& id) {
  return std::to_string(id.site) + "_" + std::to_string(id.application) + "_" + std::to_string(id.entity);
}

struct EntityTable::Entity {
  EntityId id;
  std::string kind, marking;
  std::uint64_t pdus = 0;
  KinematicState state;  // of its latest PDU
  double received_s = 0.0;
  bool stale = false, in_world = true;
  std::array<double, 6> pose{};
  Signal x, y, z, roll, pitch, yaw, speed, age, stale_signal, in_world_signal;
};

EntityTable::EntityTable(const EntityTableDef& def, const LocalFrame& frame, SignalTable& signals, RemoteVehicles& remote)
    : GameActor("dis_entities"), def_(def), frame_(frame), signals_(signals), remote_(remote) {
  live_ = signals.add("dis/entities", {.unit = "", .kind = SignalKind::integer,
                                       .description = "entities live over DIS now (a PDU within 6 s)"});
  received_ = signals.add("dis/pdus_received", {.unit = "", .kind = SignalKind::integer,
                                                .description = "entity state PDUs of other simulators applied so far"});
  dropped_signal_ = signals.add("dis/pdus_dropped", {.unit = "", .kind = SignalKind::integer,
                                                     .description = "datagrams dropped so far (bad or not entity state)"});
}

EntityTable::~EntityTable() = default;

EntityTable::Entity& EntityTable::entity(const EntityStatePdu& pdu) {
  if (const auto at = index_.find(pdu.id); at != index_.end()) return *entities_[at->second];
  auto e = std::make_unique<Entity>();
  e->id = pdu.id;
  const std::string kind = vehicle_kind_of(pdu.type);
  e->kind = kind;
  const std::string n = "dis/" + signal_key(pdu.id) + "/";
  const SignalSpec metres{.unit = "m", .logged = false};
  e->x = signals_.add(n + "x", metres);
  e->y = signals_.add(n + "y", metres);
  e->z = signals_.add(n + "z", metres);
  e->roll = signals_.add(n + "roll", {.unit = "rad", .logged = false});
  e->pitch = signals_.add(n + "pitch", {.unit = "rad", .logged = false});
  e->yaw = signals_.add(n + "yaw", {.unit = "rad", .logged = false});
  e->speed = signals_.add(n + "speed", {.unit = "m/s", .description = "speed over ground", .logged = false});
  e->age = signals_.add(n + "age_s", {.unit = "s", .description = "since its latest PDU", .logged = false});
  e->stale_signal = signals_.add(n + "stale", {.unit = "bool", .kind = SignalKind::boolean,
                                               .description = "no PDU for 6 s (a heartbeat missed)", .logged = false});
  e->in_world_signal = signals_.add(n + "in_world", {.unit = "bool", .kind = SignalKind::boolean, .initial = 1.0,
                                                     .description = "in this cab's world (a PDU within 12 s)", .logged = false});
  // What the remote-vehicle readers look for and DIS does not carry: a still engine, lamps off.
  signals_.add(n + "length_m", {.unit = "m", .description = "its body's length (unknown: 0)", .logged = false});
  signals_.add(n + "engine_rpm", {.unit = "rpm", .description = "not in an entity state PDU: 0", .logged = false});
  signals_.add(n + "throttle", {.unit = "", .description = "not in an entity state PDU: 0", .logged = false});
  const SignalSpec lamp{.unit = "bool", .kind = SignalKind::boolean, .logged = false};
  signals_.add(n + "lamp/brake", lamp);
  signals_.add(n + "lamp/indicator_left", lamp);
  signals_.add(n + "lamp/indicator_right", lamp);
  index_[pdu.id] = entities_.size();
  entities_.push_back(std::move(e));
  remote_.add({"dis/" + signal_key(pdu.id), kind, 0, !kind.empty()});
  return *entities_.back();
}

void EntityTable::apply_datagram(const std::uint8_t* data, std::size_t size, double now_s) {
  const Decoded d = decode(data, size);
  switch (d.rejection) {
    case Rejection::none: break;
    case Rejection::truncated: ++dropped_.truncated; break;
    case Rejection::length_mismatch: ++dropped_.length_mismatch; break;
    case Rejection::wrong_version: ++dropped_.wrong_version; break;
    case Rejection::not_entity_state: ++dropped_.not_entity_state; break;
    case Rejection::implausible: ++dropped_.implausible; break;
  }
  dropped_signal_.set(static_cast<double>(dropped_.total()));
  if (!d.pdu) return;
  if (d.pdu->id == def_.own || d.pdu->exercise != def_.exercise) {
    ++ignored_;
    return;
  }
  Entity& e = entity(*d.pdu);
  e.state = kinematics_of(*d.pdu);
  e.marking = d.pdu->marking;
  ++e.pdus;
  e.received_s = now_s;
  ++applied_;
  received_.set(static_cast<double>(applied_));
  publish(e, now_s);
}

void EntityTable::advance(const TickContext& ctx) {
  const double now_s = ctx.time_s + ctx.dt_s;
  int live = 0;
  for (auto& e : entities_) {
    publish(*e, now_s);
    live += e->stale ? 0 : 1;
  }
  live_.set(live);
}

std::array<double, 6> EntityTable::local_pose(const Entity& e, double now_s) const {
  // A stale entity is held where its dead reckoning had it when it went stale.
  const Extrapolated at = dead_reckon(e.state, std::clamp(now_s - e.received_s, 0.0, def_.stale_after_s));
  const Eigen::Vector3d p = frame_.to_local(at.position_m);
  const Eigen::Vector3d rpy = frame_.attitude_from_dis(euler_of(at.body_to_world));
  return {p.x(), p.y(), p.z(), rpy.x(), rpy.y(), rpy.z()};
}

const std::string& EntityTable::vehicle_kind(std::size_t i) const { return entities_.at(i)->kind; }

std::optional<std::array<double, 6>> EntityTable::pose_at(std::size_t i, double t_s) const {
  const Entity& e = *entities_.at(i);
  if (t_s - e.received_s > def_.remove_after_s) return std::nullopt;
  return local_pose(e, t_s);
}

void EntityTable::publish(Entity& e, double now_s) {
  const double age = now_s - e.received_s;
  e.stale = age > def_.stale_after_s;
  e.in_world = age <= def_.remove_after_s;
  e.pose = local_pose(e, now_s);
  e.x.set(e.pose[0]);
  e.y.set(e.pose[1]);
  e.z.set(e.pose[2]);
  e.roll.set(e.pose[3]);
  e.pitch.set(e.pose[4]);
  e.yaw.set(e.pose[5]);
  const Eigen::Vector3d v = frame_.vector_to_local(e.state.velocity_mps);
  e.speed.set(e.stale ? 0.0 : std::hypot(v.x(), v.y()));
  e.age.set(age);
  e.stale_signal.set(e.stale ? 1.0 : 0.0);
  e.in_world_signal.set(e.in_world ? 1.0 : 0.0);
}

std::array<double, 6> EntityTable::pose(const EntityId& id) const { return entities_.at(index_.at(id))->pose; }

std::vector<EntityReport> EntityTable::report() const {
  std::vector<EntityReport> out;
  for (const auto& e : entities_) out.push_back({e->id, e->kind, e->marking, e->pose, e->in_world, e->pdus});
  return out;
}

bool EntityTable::in_world(const EntityId& id) const {
  const auto at = index_.find(id);
  return at != index_.end() && entities_[at->second]->in_world;
}

}  // namespace cabsim::dis
