#include "dis/entity_bodies.hpp"

#include <array>
#include <filesystem>
#include <iostream>

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletDynamics/Dynamics/btDiscreteDynamicsWorld.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <LinearMath/btAabbUtil2.h>
#include <LinearMath/btDefaultMotionState.h>

#include "dis/entities.hpp"
#include "sim/core/config.hpp"
#include "sim/core/error.hpp"
#include "sim/core/paths.hpp"
#include "sim/vehicle/physics_world.hpp"
#include "sim/vehicle/vehicle_def.hpp"

namespace cabsim::dis {

namespace {
btScalar f(double v) { return static_cast<btScalar>(v); }

struct Box {
  std::array<double, 3> size_m = {4.6, 2.1, 1.2};
  std::array<double, 3> offset_m = {0.0, 0.0, 0.4};  // box centre from the reference point
};

// The collision box of a shipped kind from this installation's vehicle file ("" or a file that
// does not load: the default box).
Box box_of(const std::string& kind) {
  Box box;
  if (kind.empty()) return box;
  try {
    const std::filesystem::path file = resolve_content_path("content/vehicles/" + kind + ".toml");
    if (!std::filesystem::is_regular_file(file)) return box;
    const vehicle::VehicleDef def = vehicle::load_vehicle_def(read_toml_file(file));
    box.size_m = def.chassis.body_size_m;
    box.offset_m = def.chassis.body_offset_m;
  } catch (const InputError& e) {
    std::cerr << "cabsim: dis: " << e.what() << "; the entity is the default box\n";
  }
  return box;
}
}  // namespace

struct EntityBodies::Body {
  std::unique_ptr<btBoxShape> box;
  std::unique_ptr<btCompoundShape> shape;
  std::unique_ptr<btDefaultMotionState> motion;
  std::unique_ptr<btRigidBody> body;
  bool in_world = false;
  bool ghost = false;
};

EntityBodies::EntityBodies(const EntityTable& table, vehicle::PhysicsWorld& physics, btRigidBody& own_body)
    : GameActor("dis_entity_bodies"), table_(table), physics_(physics), own_body_(own_body) {}

EntityBodies::~EntityBodies() {
  for (auto& b : bodies_)
    if (b->in_world) physics_.world().removeRigidBody(b->body.get());
}

std::size_t EntityBodies::in_world() const {
  std::size_t n = 0;
  for (const auto& b : bodies_) n += b->in_world ? 1 : 0;
  return n;
}

void EntityBodies::add_body() {
  const Box box = box_of(table_.vehicle_kind(bodies_.size()));
  auto b = std::make_unique<Body>();
  b->box = std::make_unique<btBoxShape>(btVector3(f(0.5 * box.size_m[0]), f(0.5 * box.size_m[1]), f(0.5 * box.size_m[2])));
  b->shape = std::make_unique<btCompoundShape>();
  btTransform local;
  local.setIdentity();
  local.setOrigin(btVector3(f(box.offset_m[0]), f(box.offset_m[1]), f(box.offset_m[2])));
  b->shape->addChildShape(local, b->box.get());
  b->motion = std::make_unique<btDefaultMotionState>(btTransform::getIdentity());
  // Mass 0 and the kinematic flag: Bullet moves it where the motion state says each step.
  btRigidBody::btRigidBodyConstructionInfo info(0.0f, b->motion.get(), b->shape.get(), btVector3(0, 0, 0));
  info.m_friction = 0.5f;  // steel on steel
  info.m_restitution = 0.1f;
  b->body = std::make_unique<btRigidBody>(info);
  b->body->setCollisionFlags(b->body->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
  b->body->setActivationState(DISABLE_DEACTIVATION);
  bodies_.push_back(std::move(b));
}

void EntityBodies::synchronize(const TickContext& ctx) {
  while (bodies_.size() < table_.size()) add_body();
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    Body& b = *bodies_[i];
    const std::optional<std::array<double, 6>> pose = table_.pose_at(i, ctx.time_s);
    const bool entering = pose && !b.in_world;
    if (pose.has_value() != b.in_world) {
      if (pose)
        physics_.world().addRigidBody(b.body.get());
      else
        physics_.world().removeRigidBody(b.body.get());
      b.in_world = pose.has_value();
    }
    if (!pose) continue;
    const auto& p = *pose;
    btMatrix3x3 attitude;  // Bullet's setEulerZYX takes (x, y, z) angles and builds Rz Ry Rx
    attitude.setEulerZYX(f(p[3]), f(p[4]), f(p[5]));
    const btTransform t(attitude, btVector3(f(p[0]), f(p[1]), f(p[2])));
    b.motion->setWorldTransform(t);
    b.body->setWorldTransform(t);
    btVector3 own_min, own_max, min, max;
    own_body_.getCollisionShape()->getAabb(own_body_.getWorldTransform(), own_min, own_max);
    b.shape->getAabb(t, min, max);
    const bool ghost = TestAabbAgainstAabb2(own_min, own_max, min, max) && (entering || b.ghost);
    if (ghost == b.ghost) continue;
    b.ghost = ghost;
    const int flags = b.body->getCollisionFlags();
    b.body->setCollisionFlags(ghost ? flags | btCollisionObject::CF_NO_CONTACT_RESPONSE
                                    : flags & ~btCollisionObject::CF_NO_CONTACT_RESPONSE);
  }
}

}  // namespace cabsim::dis
