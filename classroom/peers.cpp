#include "classroom/peers.hpp"

#include <algorithm>
#include <cmath>

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletDynamics/Dynamics/btDiscreteDynamicsWorld.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <LinearMath/btAabbUtil2.h>
#include <LinearMath/btDefaultMotionState.h>

#include "sim/core/json_number.hpp"
#include "sim/vehicle/physics_world.hpp"

namespace cabsim::classroom {

namespace {
btScalar f(double v) { return static_cast<btScalar>(v); }
// Within this gap Bullet's contact point counts as touching (as the scenario objects count it).
constexpr double kTouchDistanceM = 0.01;
// Contacts closer together than this are one collision (classroom/collision stays 1 meanwhile).
constexpr double kIncidentGapS = 1.0;

btTransform transform_of(const Pose& p) {
  btMatrix3x3 attitude;  // Bullet's setEulerZYX takes (x, y, z) angles and builds Rz Ry Rx
  attitude.setEulerZYX(f(p.attitude_rad.x), f(p.attitude_rad.y), f(p.attitude_rad.z));
  return btTransform(attitude, btVector3(f(p.position_m.x), f(p.position_m.y), f(p.position_m.z)));
}

std::array<double, 3> triple(const nlohmann::json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}
}  // namespace

struct PeerTable::Peer {
  std::string id, vehicle_kind;
  PeerBody body_def;
  DeadReckoning reckoning;
  std::unique_ptr<btBoxShape> box;
  std::unique_ptr<btCompoundShape> shape;
  std::unique_ptr<btDefaultMotionState> motion;
  std::unique_ptr<btRigidBody> body;
  bool in_world = false;
  bool stale = true;      // no sample yet, or none for stale_after_s
  bool touching = false;
  bool ghost = false;     // appeared overlapping this cab: no contact until the two are apart
  double last_own_contact_s = -1e9;  // when this cab's physics last touched it
  Vec3 impulse_ns;        // on this cab's body from it, this step so far
  Signal x, y, z, yaw, pitch, roll, speed, age, stale_signal, contact, in_world_signal;
  Signal engine_rpm, throttle, brake_lamp, indicator_left, indicator_right, headlights;
  struct Wheel {
    Signal steer, spin, travel;
  };
  std::vector<Wheel> wheels;
};

PeerTable::PeerTable(const PeerTableDef& def, vehicle::PhysicsWorld& physics, btRigidBody& own_body, SignalTable& signals,
                     RemoteVehicles& remote)
    : GameActor("classroom_peers"), def_(def), physics_(physics), own_body_(own_body), signals_(signals), remote_(remote) {
  live_ = signals.add("classroom/peers", {.unit = "", .kind = SignalKind::integer,
                                          .description = "other cabs of the classroom live now (a sample within 1 s)"});
  collision_ = signals.add("classroom/collision", {.unit = "bool", .kind = SignalKind::boolean,
                                                   .description = "this cab's body touches another cab's (or did within 1 s)"});
  collisions_signal_ = signals.add("classroom/collisions", {.unit = "", .kind = SignalKind::integer,
                                                            .description = "collisions with other cabs so far (contacts 1 s apart are one)"});
  signals.add("classroom/slot", {.unit = "index", .kind = SignalKind::integer, .initial = static_cast<double>(def.slot),
                                 .description = "this cab's place in the column (0: the lead)"});
  btVector3 min, max;
  own_body.getCollisionShape()->getAabb(btTransform::getIdentity(), min, max);
  signals.add("classroom/own_length_m", {.unit = "m", .initial = static_cast<double>(max.x() - min.x()),
                                         .description = "this cab's body length"});
}

PeerTable::~PeerTable() {
  for (auto& p : peers_) set_in_world(*p, false);
}

std::vector<std::string> PeerTable::ids() const {
  std::vector<std::string> out;
  for (const auto& p : peers_) out.push_back(p->id);
  return out;
}

bool PeerTable::in_world(const std::string& id) const {
  const auto at = index_.find(id);
  return at != index_.end() && peers_[at->second]->in_world;
}

void PeerTable::add_peer(const std::string& id, const std::string& vehicle_kind, const PeerBody& body) {
  if (knows(id)) return;
  auto p = std::make_unique<Peer>();
  p->id = id;
  p->vehicle_kind = vehicle_kind;
  p->body_def = body;
  p->reckoning = DeadReckoning(def_.dead_reckoning);
  p->box = std::make_unique<btBoxShape>(btVector3(f(0.5 * body.size_m[0]), f(0.5 * body.size_m[1]), f(0.5 * body.size_m[2])));
  p->shape = std::make_unique<btCompoundShape>();
  btTransform local;
  local.setIdentity();
  local.setOrigin(btVector3(f(body.offset_m[0]), f(body.offset_m[1]), f(body.offset_m[2])));
  p->shape->addChildShape(local, p->box.get());
  btTransform start;
  start.setIdentity();
  p->motion = std::make_unique<btDefaultMotionState>(start);
  // Mass 0 and the kinematic flag: Bullet moves it where the motion state says each step and
  // derives its velocity from the motion, so this cab feels the impact of a moving cab.
  btRigidBody::btRigidBodyConstructionInfo info(0.0f, p->motion.get(), p->shape.get(), btVector3(0, 0, 0));
  info.m_friction = 0.5f;     // steel body on steel body
  info.m_restitution = 0.1f;
  p->body = std::make_unique<btRigidBody>(info);
  p->body->setCollisionFlags(p->body->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
  p->body->setActivationState(DISABLE_DEACTIVATION);

  const std::string n = "peer/" + id + "/";
  const SignalSpec metres{.unit = "m", .logged = false};  // logged when asked: --log-signals peer/*
  signals_.add(n + "length_m", {.unit = "m", .initial = body.size_m[0], .description = "its body's length", .logged = false});
  p->x = signals_.add(n + "x", metres);
  p->y = signals_.add(n + "y", metres);
  p->z = signals_.add(n + "z", metres);
  p->yaw = signals_.add(n + "yaw", {.unit = "rad", .logged = false});
  p->pitch = signals_.add(n + "pitch", {.unit = "rad", .logged = false});
  p->roll = signals_.add(n + "roll", {.unit = "rad", .logged = false});
  p->speed = signals_.add(n + "speed", {.unit = "m/s", .description = "speed over ground", .logged = false});
  p->age = signals_.add(n + "age_s", {.unit = "s", .description = "age of the latest sample's pose", .logged = false});
  p->stale_signal = signals_.add(n + "stale", {.unit = "bool", .kind = SignalKind::boolean, .initial = 1.0,
                                               .description = "no sample for 1 s", .logged = false});
  p->contact = signals_.add(n + "contact", {.unit = "bool", .kind = SignalKind::boolean,
                                            .description = "this cab's body touches it now", .logged = false});
  p->in_world_signal = signals_.add(n + "in_world", {.unit = "bool", .kind = SignalKind::boolean,
                                                     .description = "its body is in this cab's world (seen within 5 s)", .logged = false});
  p->engine_rpm = signals_.add(n + "engine_rpm", {.unit = "rpm", .description = "its engine, as heard", .logged = false});
  p->throttle = signals_.add(n + "throttle", {.unit = "", .description = "its engine's load, 0..1", .logged = false});
  const SignalSpec lamp{.unit = "bool", .kind = SignalKind::boolean, .logged = false};
  p->brake_lamp = signals_.add(n + "lamp/brake", lamp);
  p->indicator_left = signals_.add(n + "lamp/indicator_left", lamp);
  p->indicator_right = signals_.add(n + "lamp/indicator_right", lamp);
  p->headlights = signals_.add(n + "lamp/headlights", lamp);
  for (std::size_t w = 0; w < body.wheels; ++w) {
    const std::string wn = n + "wheel/" + std::to_string(w) + "/";
    p->wheels.push_back({signals_.add(wn + "steer", {.unit = "rad", .logged = false}), signals_.add(wn + "spin", {.unit = "rad/s", .logged = false}),
                         signals_.add(wn + "travel", {.unit = "m", .logged = false})});
  }
  index_[id] = peers_.size();
  peers_.push_back(std::move(p));
  remote_.add({"peer/" + id, vehicle_kind, body.wheels, body.known_kind});
}

void PeerTable::set_in_world(Peer& p, bool in) {
  if (p.in_world == in) return;
  if (in)
    physics_.world().addRigidBody(p.body.get());
  else
    physics_.world().removeRigidBody(p.body.get());
  p.in_world = in;
}

void PeerTable::apply(const nlohmann::json& body, double now_s) {
  for (const auto& n : body.value("new", nlohmann::json::array())) {
    PeerBody b;
    b.size_m = triple(n.at("size"));
    b.offset_m = triple(n.at("offset"));
    b.wheels = std::min<std::size_t>(16, json_integer<std::size_t>(n.at("wheels")));
    b.known_kind = n.value("known", false);
    add_peer(n.at("id").get<std::string>(), n.at("vehicle").get<std::string>(), b);
  }
  for (const auto& j : body.value("states", nlohmann::json::array())) {
    const EntityState s = entity_state_from_json(j);
    const auto at = index_.find(s.cab_id);
    if (at == index_.end()) continue;  // announced in "new" first, always
    Peer& p = *peers_[at->second];
    const double age_s = j.at("age_s").get<double>();
    p.reckoning.correct(s, age_s, now_s);
    ages_s_.push_back(age_s);
    ++samples_applied_;
    for (std::size_t w = 0; w < p.wheels.size() && w < s.wheels.size(); ++w) {
      p.wheels[w].steer.set(s.wheels[w].steer_rad);
      p.wheels[w].spin.set(s.wheels[w].spin_rad_s);
      p.wheels[w].travel.set(s.wheels[w].travel_m);
    }
    p.speed.set(std::hypot(s.velocity_mps.x, s.velocity_mps.y));
    p.engine_rpm.set(s.engine_rpm);
    p.throttle.set(s.throttle);
    p.brake_lamp.set((s.lamps & kLampBrake) ? 1.0 : 0.0);
    p.indicator_left.set((s.lamps & kLampIndicatorLeft) ? 1.0 : 0.0);
    p.indicator_right.set((s.lamps & kLampIndicatorRight) ? 1.0 : 0.0);
    p.headlights.set((s.lamps & kLampHeadlights) ? 1.0 : 0.0);
    // It touched this cab in its physics; if this cab's did not, this cab takes the opposite
    // impulse itself (at the next tick) and counts the contact.
    if (s.contact_with == def_.own_id && now_s - p.last_own_contact_s > def_.own_contact_memory_s) {
      pending_impulse_ns_.x -= s.contact_impulse_ns.x;
      pending_impulse_ns_.y -= s.contact_impulse_ns.y;
      pending_impulse_ns_.z -= s.contact_impulse_ns.z;
      reported_at_s_ = now_s;
    }
  }
  if (body.contains("dropped")) samples_dropped_ += json_integer<std::uint64_t>(body["dropped"]);
}

// Before the physics step: each live cab where dead reckoning has it at this tick.
void PeerTable::synchronize(const TickContext& ctx) {
  if (pending_impulse_ns_.x != 0.0 || pending_impulse_ns_.y != 0.0 || pending_impulse_ns_.z != 0.0) {
    own_body_.activate(true);
    own_body_.applyCentralImpulse(btVector3(f(pending_impulse_ns_.x), f(pending_impulse_ns_.y), f(pending_impulse_ns_.z)));
    pending_impulse_ns_ = {};
  }
  int live = 0;
  for (auto& pp : peers_) {
    Peer& p = *pp;
    if (!p.reckoning.has_sample()) continue;
    const double age = p.reckoning.age_at(ctx.time_s);
    p.stale = age > def_.stale_after_s;
    const bool entering = !p.in_world && age <= def_.remove_after_s;
    set_in_world(p, age <= def_.remove_after_s);
    live += p.stale ? 0 : 1;
    if (!p.in_world) continue;
    const btTransform t = transform_of(p.reckoning.pose_at(ctx.time_s));
    p.motion->setWorldTransform(t);
    p.body->setWorldTransform(t);
    update_ghost(p, entering);
  }
  live_.set(live);
}

// Two cabs started on one spot (the same scenario's start, no slot) or one that reappears where
// this one now is would meet inside each other, and Bullet's push apart would fling this cab's
// body (its physics diverges). A cab that enters the world overlapping this one is a ghost:
// nothing touches it until their boxes are apart, then it is solid.
void PeerTable::update_ghost(Peer& p, bool entering) {
  btVector3 own_min, own_max, min, max;
  own_body_.getCollisionShape()->getAabb(own_body_.getWorldTransform(), own_min, own_max);
  p.shape->getAabb(p.body->getWorldTransform(), min, max);
  const bool overlap = TestAabbAgainstAabb2(own_min, own_max, min, max);
  const bool ghost = overlap && (entering || p.ghost);
  if (ghost == p.ghost) return;
  p.ghost = ghost;
  const int flags = p.body->getCollisionFlags();
  p.body->setCollisionFlags(ghost ? flags | btCollisionObject::CF_NO_CONTACT_RESPONSE
                                  : flags & ~btCollisionObject::CF_NO_CONTACT_RESPONSE);
}

// After it: who touches whom (Bullet's contact manifolds of this cab's body), and the signals.
void PeerTable::advance(const TickContext& ctx) {
  const double now_s = ctx.time_s + ctx.dt_s;
  for (auto& p : peers_) p->touching = false;
  btCollisionDispatcher& dispatcher = *static_cast<btCollisionDispatcher*>(physics_.world().getDispatcher());
  for (int m = 0; m < dispatcher.getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher.getManifoldByIndexInternal(m);
    const btCollisionObject* a = manifold->getBody0();
    const btCollisionObject* c = manifold->getBody1();
    const btCollisionObject* other = a == &own_body_ ? c : c == &own_body_ ? a : nullptr;
    if (!other) continue;
    Peer* peer = nullptr;
    for (auto& p : peers_)
      if (p->body.get() == other && !p->ghost) peer = p.get();
    if (!peer) continue;
    // The impulse on this cab's body: Bullet's normal points from body 1 to body 0.
    const double sign = a == &own_body_ ? 1.0 : -1.0;
    for (int k = 0; k < manifold->getNumContacts(); ++k) {
      const btManifoldPoint& pt = manifold->getContactPoint(k);
      if (pt.getDistance() > kTouchDistanceM) continue;
      peer->touching = true;
      const btVector3 j = pt.m_normalWorldOnB * pt.getAppliedImpulse();
      peer->impulse_ns.x += sign * j.x();
      peer->impulse_ns.y += sign * j.y();
      peer->impulse_ns.z += sign * j.z();
    }
    if (peer->touching) peer->last_own_contact_s = now_s;
  }
  // A reported contact counts as touching for a moment, as a contact of this cab's own would.
  bool any = now_s - reported_at_s_ <= def_.own_contact_memory_s;
  for (auto& p : peers_) {
    any = any || p->touching;
    publish(*p, now_s);
  }
  // One collision is the contacts of one incident: a push that flickers on and off (a follower
  // pushing a braked cab) is one, until the cabs have been apart for kIncidentGapS.
  if (any && now_s - last_contact_s_ > kIncidentGapS) ++collisions_;
  if (any) last_contact_s_ = now_s;
  collision_.set(now_s - last_contact_s_ <= kIncidentGapS ? 1.0 : 0.0);
  collisions_signal_.set(static_cast<double>(collisions_));
}

std::pair<std::string, Vec3> PeerTable::take_contact() {
  std::pair<std::string, Vec3> out;
  double hardest = 0.0;
  for (auto& p : peers_) {
    const double size = std::hypot(p->impulse_ns.x, p->impulse_ns.y, p->impulse_ns.z);
    if (size > hardest) {
      hardest = size;
      out = {p->id, p->impulse_ns};
    }
    p->impulse_ns = {};
  }
  return out;
}

void PeerTable::publish(Peer& p, double now_s) {
  p.stale_signal.set(p.stale ? 1.0 : 0.0);
  p.contact.set(p.touching ? 1.0 : 0.0);
  p.in_world_signal.set(p.in_world ? 1.0 : 0.0);
  if (!p.reckoning.has_sample()) return;
  p.age.set(p.reckoning.age_at(now_s));
  const Pose pose = p.reckoning.pose_at(now_s);
  p.x.set(pose.position_m.x);
  p.y.set(pose.position_m.y);
  p.z.set(pose.position_m.z);
  p.roll.set(pose.attitude_rad.x);
  p.pitch.set(pose.attitude_rad.y);
  p.yaw.set(pose.attitude_rad.z);
}

}  // namespace cabsim::classroom
