#include "sim/vehicle/physics_world.hpp"

#include <btBulletDynamicsCommon.h>
#include <BulletCollision/CollisionShapes/btHeightfieldTerrainShape.h>

#include "sim/core/constants.hpp"

namespace cabsim::vehicle {

PhysicsWorld::PhysicsWorld(terrain::Terrain& terrain)
    : GameActor("physics"),
      terrain_(terrain),
      config_(std::make_unique<btDefaultCollisionConfiguration>()),
      dispatcher_(std::make_unique<btCollisionDispatcher>(config_.get())),
      broadphase_(std::make_unique<btDbvtBroadphase>()),
      solver_(std::make_unique<btSequentialImpulseConstraintSolver>()),
      world_(std::make_unique<btDiscreteDynamicsWorld>(dispatcher_.get(), broadphase_.get(), solver_.get(), config_.get())) {
  // Through float, as the world has always had it (-9.81f): the logs stay what they were.
  world_->setGravity(btVector3(0, 0, static_cast<float>(-gravity_mps2)));
  terrain::Heightmap& h = terrain_.heightmap_for_edit();
  // Bullet keeps a pointer to the heights: edits by the soil model are seen by contacts at once.
  const double lo = h.min_height_m() - 5.0, hi = h.max_height_m() + 5.0;
  ground_shape_ = std::make_unique<btHeightfieldTerrainShape>(h.columns(), h.rows(), h.heights().data(), 1.0f,
                                                              static_cast<btScalar>(lo), static_cast<btScalar>(hi), 2,
                                                              PHY_FLOAT, true);
  // The shape is centred on its bounding box; the grid's own triangles split (i,j)-(i+1,j+1),
  // which is Bullet's flipped quad edge.
  ground_shape_->setLocalScaling(btVector3(static_cast<btScalar>(h.cell_m()), static_cast<btScalar>(h.cell_m()), 1));
  btTransform t;
  t.setIdentity();
  t.setOrigin(btVector3(static_cast<btScalar>(h.def().origin_x_m + 0.5 * h.size_x_m()),
                        static_cast<btScalar>(h.def().origin_y_m + 0.5 * h.size_y_m()), static_cast<btScalar>(0.5 * (lo + hi))));
  ground_motion_ = std::make_unique<btDefaultMotionState>(t);
  btRigidBody::btRigidBodyConstructionInfo info(0.0f, ground_motion_.get(), ground_shape_.get());
  info.m_friction = 0.8f;
  ground_ = std::make_unique<btRigidBody>(info);
  world_->addRigidBody(ground_.get());
  add_static_surface_bodies();
}

void PhysicsWorld::add_static_surface_bodies() {
  // Bullet's BVH over the same triangles the terrain query answers from: the query stays
  // Bullet-free for the wheel rays, Bullet needs its own shape for body contacts.
  for (const terrain::PlacedStaticSurface& placed : terrain_.static_surfaces()) {
    const terrain::SurfaceMesh& mesh = placed.surface->mesh();
    if (mesh.triangles.empty()) continue;
    StaticBody sb;
    sb.triangles = std::make_unique<btTriangleMesh>(true, false);
    auto vertex = [&](std::uint32_t k) {
      const auto& v = mesh.vertices[k];
      return btVector3(static_cast<btScalar>(v[0]), static_cast<btScalar>(v[1]), static_cast<btScalar>(v[2]));
    };
    for (const auto& t : mesh.triangles) sb.triangles->addTriangle(vertex(t[0]), vertex(t[1]), vertex(t[2]), false);
    sb.shape = std::make_unique<btBvhTriangleMeshShape>(sb.triangles.get(), true);
    btRigidBody::btRigidBodyConstructionInfo info(0.0f, nullptr, sb.shape.get());
    info.m_friction = 0.8f;
    sb.body = std::make_unique<btRigidBody>(info);
    world_->addRigidBody(sb.body.get());
    statics_.push_back(std::move(sb));
  }
}

PhysicsWorld::~PhysicsWorld() {
  for (StaticBody& sb : statics_) world_->removeRigidBody(sb.body.get());
  world_->removeRigidBody(ground_.get());
}

void PhysicsWorld::advance(const TickContext& ctx) {
  // maxSubSteps = 0: one step of exactly dt, no interpolation, no accumulated remainder.
  world_->stepSimulation(static_cast<btScalar>(ctx.dt_s), 0, static_cast<btScalar>(ctx.dt_s));
}

}  // namespace cabsim::vehicle
