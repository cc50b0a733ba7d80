#pragma once
// The game manager: actors, components, the signal table and the clock.
//
// Run order of one internal tick (the only place it is decided):
//   1. synchronize(ctx) on every game actor, in the order they were added: each reads the inputs
//      it needs from others' published state (Chrono::Vehicle's synchronize);
//   2. advance(ctx) on every game actor, in the same order: each integrates its own state;
//   3. the clock moves on by one tick.
// After every ticks_per_step ticks (one external step) every component gets on_external_step(),
// in the order components were added (end_external_step(); step_external() does both, a session
// that samples a live input before every tick calls tick() itself, then end_external_step()).
// Components see a consistent state: no actor runs while they do.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sim/core/clock.hpp"
#include "sim/core/remote_vehicles.hpp"
#include "sim/core/signals.hpp"

namespace cabsim {

struct TickContext {
  std::int64_t tick = 0;   // index of the tick being computed
  double time_s = 0.0;     // time at the start of the tick
  double dt_s = 0.001;
};

struct StepContext {
  std::int64_t step = 0;   // index of the external step just completed
  double time_s = 0.0;     // simulation time at its end
  double dt_s = 0.01;
};

class GameActor {
public:
  explicit GameActor(std::string name) : name_(std::move(name)) {}
  virtual ~GameActor() = default;
  GameActor(const GameActor&) = delete;
  GameActor& operator=(const GameActor&) = delete;
  const std::string& name() const { return name_; }
  virtual void synchronize(const TickContext&) {}
  virtual void advance(const TickContext& ctx) = 0;

private:
  std::string name_;
};

class Component {
public:
  virtual ~Component() = default;
  virtual void on_external_step(const StepContext& ctx) = 0;
  // Called instead, about every external step of wall time, while the session is paused and
  // simulation time stands still (a console keeps showing the state; a logger logs nothing).
  virtual void on_paused(const StepContext&) {}
  // Called instead, once per external step of wall time, after a session has ended on a failure
  // (diverged physics), until every component returns true: what drives hardware that must not
  // be left where it was (the motion platform) brings it to rest here. Time goes on from the
  // last step's; nothing is simulated or logged.
  virtual bool on_safe_stop(const StepContext&) { return true; }
};

class GameManager {
public:
  explicit GameManager(const ClockDef& clock = {}) : clock_(clock) {}
  // Components and actors go in the reverse order of their addition: a later one may hold on to
  // an earlier one (the vehicle to the physics world it is part of), never the other way round.
  ~GameManager();

  template <class T, class... Args>
  T& add_game_actor(Args&&... args) {
    auto owned = std::make_unique<T>(std::forward<Args>(args)...);
    T& ref = *owned;
    game_actors_.push_back(std::move(owned));
    return ref;
  }
  template <class T, class... Args>
  T& add_component(Args&&... args) {
    auto owned = std::make_unique<T>(std::forward<Args>(args)...);
    T& ref = *owned;
    components_.push_back(std::move(owned));
    return ref;
  }

  void tick();
  // Runs ticks_per_step ticks, then the components. Returns the step just completed.
  StepContext step_external();
  // The components' part of an external step: call after the step's ticks_per_step ticks.
  StepContext end_external_step();

  // While paused: components get on_paused() with the current time; no actor runs.
  void paused_step();
  // After a failure: the n-th (1, 2, …) step of bringing the components to rest. True once
  // every component is at rest.
  bool safe_stop_step(std::int64_t n);

  SignalTable& signals() { return signals_; }
  const SignalTable& signals() const { return signals_; }
  const Clock& clock() const { return clock_; }
  // The vehicles in the world this session does not simulate (remote_vehicles.hpp).
  RemoteVehicles& remote_vehicles() { return remote_vehicles_; }
  const RemoteVehicles& remote_vehicles() const { return remote_vehicles_; }
  std::int64_t external_steps() const { return steps_; }
  std::size_t game_actor_count() const { return game_actors_.size(); }

private:
  Clock clock_;
  SignalTable signals_;
  RemoteVehicles remote_vehicles_;
  std::vector<std::unique_ptr<GameActor>> game_actors_;
  std::vector<std::unique_ptr<Component>> components_;
  std::int64_t steps_ = 0;
};

}  // namespace cabsim
