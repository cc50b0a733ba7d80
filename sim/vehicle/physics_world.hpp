#pragma once
// The Bullet world: gravity, the terrain as a static heightfield (for the chassis and free
// objects; the wheels ask the terrain query instead), and the fixed-step integration. A game
// actor whose advance() is one Bullet step of exactly one tick: Bullet calls the vehicles'
// btActionInterface::updateAction inside it, so tyre forces are computed on the state at the
// start of the tick and integrated by Bullet in the same step. Imported static surfaces (roads,
// VRML terrain) that the terrain holds when the world is made become static triangle-mesh bodies,
// so the chassis and objects collide with them as with the height map.
#include <memory>
#include <vector>

#include "sim/core/game_manager.hpp"
#include "sim/terrain/terrain.hpp"

class btDefaultCollisionConfiguration;
class btCollisionDispatcher;
class btBroadphaseInterface;
class btSequentialImpulseConstraintSolver;
class btDiscreteDynamicsWorld;
class btHeightfieldTerrainShape;
class btRigidBody;
class btTriangleMesh;
class btBvhTriangleMeshShape;
class btDefaultMotionState;

namespace cabsim::vehicle {

class PhysicsWorld final : public GameActor {
public:
  explicit PhysicsWorld(terrain::Terrain& terrain);
  ~PhysicsWorld() override;
  void advance(const TickContext& ctx) override;

  btDiscreteDynamicsWorld& world() { return *world_; }
  terrain::Terrain& terrain() { return terrain_; }

private:
  terrain::Terrain& terrain_;
  std::unique_ptr<btDefaultCollisionConfiguration> config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btBroadphaseInterface> broadphase_;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver_;
  std::unique_ptr<btDiscreteDynamicsWorld> world_;
  std::unique_ptr<btHeightfieldTerrainShape> ground_shape_;
  std::unique_ptr<btDefaultMotionState> ground_motion_;
  std::unique_ptr<btRigidBody> ground_;

  struct StaticBody {
    std::unique_ptr<btTriangleMesh> triangles;
    std::unique_ptr<btBvhTriangleMeshShape> shape;
    std::unique_ptr<btRigidBody> body;
  };
  std::vector<StaticBody> statics_;
  void add_static_surface_bodies();
};

}  // namespace cabsim::vehicle
