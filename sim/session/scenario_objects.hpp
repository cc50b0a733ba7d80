#pragma once
// The scenario's objects (cones, barrels, barriers, posts, boxes) as Bullet bodies in the
// session's PhysicsWorld, and their state as signals for the recorder, the console, the
// exercise and the render:
//   object/N/x, y, z (m, the body's centre of mass), yaw, pitch, roll (rad, R = Rz Ry Rx),
//   object/N/touching (bool: the vehicle's body touches it now),
//   object/N/hit (bool: the vehicle's body has touched it since the start; stays set),
//   object/N/enabled (writable bool: 0 takes it out of the world, 1 puts it (back) in),
//   objects/count, objects/hit_count (objects hit so far).
// N is the object's index in the scenario file's [[object]] list.
//
// A game actor added after the vehicle: synchronize() (before the physics step) adds or removes
// the bodies whose enabled signal changed; advance() (after it) reads Bullet's contact manifolds
// between the vehicle's chassis and each object and publishes the poses. The wheels are rays to
// the terrain query, not bodies: only the chassis body touches objects (a wheel rolls through a
// cone lower than the body's underside).
//
// The objects are built from the scenario text, so a reset (a new Session) puts them back and a
// replay of the recording rebuilds and moves them identically (Bullet is deterministic for the
// same sequence of steps, and enable writes are recorded set events).
#include <memory>
#include <string>
#include <vector>

#include "sim/core/game_manager.hpp"
#include "sim/core/signals.hpp"
#include "sim/session/scenario.hpp"

class btRigidBody;

namespace cabsim::vehicle {
class PhysicsWorld;
}

namespace cabsim::session {

class ScenarioObjects final : public GameActor {
public:
  ScenarioObjects(const std::vector<ObjectDef>& defs, vehicle::PhysicsWorld& physics, btRigidBody& vehicle_body,
                  SignalTable& signals);
  ~ScenarioObjects() override;

  void synchronize(const TickContext& ctx) override;
  void advance(const TickContext& ctx) override;

  std::size_t size() const { return bodies_.size(); }
  const std::vector<std::string>& names() const { return names_; }
  bool in_world(std::size_t i) const;

private:
  struct Body;
  void set_in_world(Body& b, bool in);
  void publish();

  vehicle::PhysicsWorld& physics_;
  btRigidBody& vehicle_body_;
  SignalTable* signals_ = nullptr;
  std::vector<std::unique_ptr<Body>> bodies_;
  std::vector<std::string> names_;
  Signal count_, hit_count_;
};

}  // namespace cabsim::session
