#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "sim/core/game_manager.hpp"

using namespace cabsim;

namespace {
class Recorder : public GameActor {
public:
  Recorder(std::string name, std::vector<std::string>& log) : GameActor(std::move(name)), log_(log) {}
  void synchronize(const TickContext& ctx) override { log_.push_back(name() + ".sync@" + std::to_string(ctx.tick)); }
  void advance(const TickContext& ctx) override { log_.push_back(name() + ".advance@" + std::to_string(ctx.tick)); }
private:
  std::vector<std::string>& log_;
};

class StepCounter : public Component {
public:
  explicit StepCounter(std::vector<std::string>& log) : log_(log) {}
  void on_external_step(const StepContext& ctx) override { log_.push_back("component.step " + std::to_string(ctx.step)); }
  void on_paused(const StepContext& ctx) override { log_.push_back("component.paused " + std::to_string(ctx.step)); }
private:
  std::vector<std::string>& log_;
};
}  // namespace

TEST(GameManager, TickOrderIsSynchronizeAdvanceThenComponents) {
  std::vector<std::string> log;
  GameManager gm(ClockDef{0.001, 0.002});
  gm.add_game_actor<Recorder>("a", log);
  gm.add_game_actor<Recorder>("b", log);
  gm.add_component<StepCounter>(log);
  gm.step_external();
  const std::vector<std::string> expected = {
      "a.sync@0", "b.sync@0", "a.advance@0", "b.advance@0",
      "a.sync@1", "b.sync@1", "a.advance@1", "b.advance@1", "component.step 0"};
  EXPECT_EQ(log, expected);
  EXPECT_DOUBLE_EQ(gm.clock().time_s(), 0.002);
}

TEST(GameManager, PausedStepRunsComponentsOnlyAndTimeStandsStill) {
  std::vector<std::string> log;
  GameManager gm(ClockDef{0.001, 0.002});
  gm.add_game_actor<Recorder>("a", log);
  gm.add_component<StepCounter>(log);
  gm.step_external();
  log.clear();
  gm.paused_step();
  EXPECT_EQ(log, (std::vector<std::string>{"component.paused 0"}));
  EXPECT_DOUBLE_EQ(gm.clock().time_s(), 0.002);
  EXPECT_EQ(gm.external_steps(), 1);
}
