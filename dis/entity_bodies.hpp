#pragma once
// The DIS entities as bodies in the cab's physics: each one in the world is a kinematic Bullet
// box (its vehicle file's collision box when its type is a shipped kind, else a 4.6 x 2.1 x 1.2 m
// box) that the cab's body can hit, posed before every physics tick where its dead reckoning has
// it. Bullet derives a kinematic body's velocity from its motion, so a moving entity pushes.
// An entity that appears overlapping the cab is a ghost until the two are apart (as the
// classroom's peers: Bullet's push apart would fling the cab). Part of cabsim_dis_part: it
// needs the vehicle room's physics world.
#include <memory>
#include <vector>

#include "sim/core/game_manager.hpp"

class btRigidBody;

namespace cabsim::vehicle {
class PhysicsWorld;
}

namespace cabsim::dis {

class EntityTable;

class EntityBodies final : public GameActor {
public:
  EntityBodies(const EntityTable& table, vehicle::PhysicsWorld& physics, btRigidBody& own_body);
  ~EntityBodies() override;
  void synchronize(const TickContext& ctx) override;
  void advance(const TickContext&) override {}
  std::size_t in_world() const;

private:
  struct Body;
  void add_body();
  const EntityTable& table_;
  vehicle::PhysicsWorld& physics_;
  btRigidBody& own_body_;
  std::vector<std::unique_ptr<Body>> bodies_;
};

}  // namespace cabsim::dis
