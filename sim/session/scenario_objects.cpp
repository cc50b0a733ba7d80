#include "sim/session/scenario_objects.hpp"

#include <algorithm>
#include <cmath>

#include <btBulletDynamicsCommon.h>

#include "sim/vehicle/physics_world.hpp"

namespace cabsim::session {

namespace {

// A manifold keeps points until they separate by the breaking threshold (a few cm); only those
// at (or within a few mm of) touching count as contact.
constexpr double kTouchDistanceM = 0.005;
// Bullet's default 4 cm collision margin, met at the 1 kHz tick, is a launch: the solver pushes a
// penetration out at erp * depth / dt (0.2 * 0.04 / 0.001 = 8 m/s, seen: cones jumped 3 m). A
// thin margin, and a start just above the ground (the body settles onto it in its first
// milliseconds), keep the objects at rest.
constexpr double kMarginM = 0.005;
constexpr double kStartGapM = 0.01;

btScalar f(double v) { return static_cast<btScalar>(v); }

// The shape, and how far above the base the body's origin (its centre of mass) sits.
std::unique_ptr<btCollisionShape> make_shape(const ObjectDef& d, double* origin_above_base_m,
                                             std::unique_ptr<btCollisionShape>* child) {
  const double h = d.size_m[2];
  switch (d.kind) {
    case ObjectKind::cone: {
      // btConeShapeZ is centred at half height, but a solid cone's centre of mass is at a
      // quarter: the cone sits in a compound, shifted so the body's origin is the true centre
      // of mass (a top-heavy cone would fall over at a touch).
      *child = std::make_unique<btConeShapeZ>(f(0.5 * std::min(d.size_m[0], d.size_m[1])), f(h));
      auto compound = std::make_unique<btCompoundShape>();
      btTransform t;
      t.setIdentity();
      t.setOrigin(btVector3(0, 0, f(0.25 * h)));
      compound->addChildShape(t, child->get());
      *origin_above_base_m = 0.25 * h;
      return compound;
    }
    case ObjectKind::barrel:
    case ObjectKind::post:
      *origin_above_base_m = 0.5 * h;
      return std::make_unique<btCylinderShapeZ>(btVector3(f(0.5 * d.size_m[0]), f(0.5 * d.size_m[1]), f(0.5 * h)));
    case ObjectKind::barrier:
    case ObjectKind::box:
      break;
  }
  *origin_above_base_m = 0.5 * h;
  return std::make_unique<btBoxShape>(btVector3(f(0.5 * d.size_m[0]), f(0.5 * d.size_m[1]), f(0.5 * h)));
}

// The highest ground under the footprint's corners and centre: the object starts resting on
// it, not sunk into a slope.
double ground_under(const terrain::Terrain& terrain, const ObjectDef& d) {
  const double c = std::cos(d.yaw_rad), s = std::sin(d.yaw_rad);
  const double hx = 0.5 * d.size_m[0], hy = 0.5 * d.size_m[1];
  double top = terrain.height(d.x_m, d.y_m);
  for (int i = 0; i < 4; ++i) {
    const double lx = (i & 1) ? hx : -hx, ly = (i & 2) ? hy : -hy;
    top = std::max(top, terrain.height(d.x_m + c * lx - s * ly, d.y_m + s * lx + c * ly));
  }
  return top;
}

}  // namespace

struct ScenarioObjects::Body {
  ObjectDef def;
  std::unique_ptr<btCollisionShape> child;  // the cone inside its compound
  std::unique_ptr<btCollisionShape> shape;
  std::unique_ptr<btDefaultMotionState> motion;
  std::unique_ptr<btRigidBody> body;
  std::unique_ptr<btHingeConstraint> hinge;
  bool in_world = false;
  bool was_hit = false;
  Signal x, y, z, yaw, pitch, roll, touching, hit;
  SignalId enabled = 0;
};

ScenarioObjects::ScenarioObjects(const std::vector<ObjectDef>& defs, vehicle::PhysicsWorld& physics,
                                 btRigidBody& vehicle_body, SignalTable& signals)
    : GameActor("scenario_objects"), physics_(physics), vehicle_body_(vehicle_body) {
  count_ = signals.add("objects/count", {.unit = "", .initial = static_cast<double>(defs.size()),
                                         .description = "scenario objects (object/N/... for N below it)"});
  hit_count_ = signals.add("objects/hit_count", {.description = "objects the vehicle's body has touched"});
  for (std::size_t i = 0; i < defs.size(); ++i) {
    auto b = std::make_unique<Body>();
    b->def = defs[i];
    double above = 0.0;
    b->shape = make_shape(b->def, &above, &b->child);
    if (b->child) b->child->setMargin(f(kMarginM));
    b->shape->setMargin(f(kMarginM));
    btTransform start;
    start.setIdentity();
    start.setRotation(btQuaternion(btVector3(0, 0, 1), f(b->def.yaw_rad)));
    start.setOrigin(btVector3(f(b->def.x_m), f(b->def.y_m), f(ground_under(physics.terrain(), b->def) + kStartGapM + kMarginM + above)));
    b->motion = std::make_unique<btDefaultMotionState>(start);
    btVector3 inertia(0, 0, 0);
    if (b->def.mass_kg > 0.0) b->shape->calculateLocalInertia(f(b->def.mass_kg), inertia);
    btRigidBody::btRigidBodyConstructionInfo info(f(b->def.mass_kg), b->motion.get(), b->shape.get(), inertia);
    info.m_friction = 0.6f;        // plastic or steel on asphalt
    info.m_restitution = 0.1f;
    info.m_rollingFriction = 0.01f;  // a knocked-over barrel or cone rolls to a stop
    b->body = std::make_unique<btRigidBody>(info);
    if (b->def.hinge)  // about the vertical axis through the -x end, fixed to the world
      b->hinge = std::make_unique<btHingeConstraint>(*b->body, btVector3(f(-0.5 * b->def.size_m[0]), 0, 0),
                                                     btVector3(0, 0, 1));
    const std::string p = "object/" + std::to_string(i) + "/";
    b->x = signals.add(p + "x", {.unit = "m"});
    b->y = signals.add(p + "y", {.unit = "m"});
    b->z = signals.add(p + "z", {.unit = "m"});
    b->yaw = signals.add(p + "yaw", {.unit = "rad"});
    b->pitch = signals.add(p + "pitch", {.unit = "rad"});
    b->roll = signals.add(p + "roll", {.unit = "rad"});
    b->touching = signals.add(p + "touching", {.unit = "bool", .kind = SignalKind::boolean});
    b->hit = signals.add(p + "hit", {.unit = "bool", .kind = SignalKind::boolean,
                                     .description = "the vehicle's body has touched it (stays set)"});
    signals.add(p + "enabled", {.unit = "bool", .kind = SignalKind::boolean, .access = SignalAccess::writable,
                                .min = 0, .max = 1, .initial = b->def.enabled ? 1.0 : 0.0,
                                .description = "0: out of the world; 1: in it"});
    b->enabled = signals.resolve(p + "enabled");
    names_.push_back(b->def.name);
    bodies_.push_back(std::move(b));
  }
  for (auto& b : bodies_) set_in_world(*b, b->def.enabled);
  signals_ = &signals;
  publish();
}

ScenarioObjects::~ScenarioObjects() {
  for (auto& b : bodies_) set_in_world(*b, false);
}

bool ScenarioObjects::in_world(std::size_t i) const { return bodies_.at(i)->in_world; }

void ScenarioObjects::set_in_world(Body& b, bool in) {
  if (b.in_world == in) return;
  btDiscreteDynamicsWorld& world = physics_.world();
  if (in) {
    world.addRigidBody(b.body.get());
    if (b.hinge) world.addConstraint(b.hinge.get(), true);
    b.body->activate(true);
  } else {
    if (b.hinge) world.removeConstraint(b.hinge.get());
    world.removeRigidBody(b.body.get());
  }
  b.in_world = in;
}

void ScenarioObjects::synchronize(const TickContext&) {
  for (auto& b : bodies_) set_in_world(*b, signals_->value(b->enabled) != 0.0);
}

void ScenarioObjects::advance(const TickContext&) {
  for (auto& b : bodies_) b->touching.set(0.0);
  btDispatcher& dispatcher = *physics_.world().getDispatcher();
  for (int m = 0; m < dispatcher.getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher.getManifoldByIndexInternal(m);
    const btCollisionObject* a = manifold->getBody0();
    const btCollisionObject* c = manifold->getBody1();
    const btCollisionObject* other = a == &vehicle_body_ ? c : c == &vehicle_body_ ? a : nullptr;
    if (!other) continue;
    bool touching = false;
    for (int p = 0; p < manifold->getNumContacts(); ++p)
      touching = touching || manifold->getContactPoint(p).getDistance() <= kTouchDistanceM;
    if (!touching) continue;
    for (auto& b : bodies_)
      if (b->body.get() == other) b->touching.set(1.0);
  }
  publish();
}

void ScenarioObjects::publish() {
  int hits = 0;
  for (auto& b : bodies_) {
    if (b->touching.get() != 0.0) b->was_hit = true;
    b->hit.set(b->was_hit ? 1.0 : 0.0);
    hits += b->was_hit ? 1 : 0;
    const btTransform& t = b->body->getWorldTransform();
    b->x.set(t.getOrigin().x());
    b->y.set(t.getOrigin().y());
    b->z.set(t.getOrigin().z());
    btScalar yaw, pitch, roll;
    t.getBasis().getEulerZYX(yaw, pitch, roll);
    b->yaw.set(yaw);
    b->pitch.set(pitch);
    b->roll.set(roll);
  }
  hit_count_.set(hits);
}

}  // namespace cabsim::session
