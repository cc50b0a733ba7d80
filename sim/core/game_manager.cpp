#include "sim/core/game_manager.hpp"

namespace cabsim {

GameManager::~GameManager() {
  while (!components_.empty()) components_.pop_back();
  while (!game_actors_.empty()) game_actors_.pop_back();
}

void GameManager::tick() {
  const TickContext ctx{clock_.tick_count(), clock_.time_s(), clock_.tick_s()};
  for (auto& a : game_actors_) a->synchronize(ctx);
  for (auto& a : game_actors_) a->advance(ctx);
  clock_.advance_tick();
}

StepContext GameManager::step_external() {
  for (std::int64_t i = 0; i < clock_.ticks_per_step(); ++i) tick();
  return end_external_step();
}

StepContext GameManager::end_external_step() {
  const StepContext ctx{steps_, clock_.time_s(), clock_.external_step_s()};
  ++steps_;
  for (auto& c : components_) c->on_external_step(ctx);
  return ctx;
}

void GameManager::paused_step() {
  const StepContext ctx{steps_ - 1, clock_.time_s(), 0.0};
  for (auto& c : components_) c->on_paused(ctx);
}

bool GameManager::safe_stop_step(std::int64_t n) {
  const double dt = clock_.external_step_s();
  const StepContext ctx{steps_ - 1 + n, clock_.time_s() + static_cast<double>(n) * dt, dt};
  bool at_rest = true;
  for (auto& c : components_) at_rest = c->on_safe_stop(ctx) && at_rest;
  return at_rest;
}

}  // namespace cabsim
