#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "sim/core/game_manager.hpp"

using namespace cabsim;

namespace {
struct Collision { int id; };
struct Fault { std::string what; };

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
  void subscribe(MessageQueue& q) override {
    q.subscribe<Collision>([this](const Collision& c) { log_.push_back("component.collision " + std::to_string(c.id)); });
  }
  void on_external_step(const StepContext& ctx) override { log_.push_back("component.step " + std::to_string(ctx.step)); }
private:
  std::vector<std::string>& log_;
};
}  // namespace

TEST(MessageQueue, DeliversInPostingOrderAcrossTypes) {
  MessageQueue q;
  std::vector<std::string> seen;
  q.subscribe<Collision>([&](const Collision& c) { seen.push_back("c" + std::to_string(c.id)); });
  q.subscribe<Fault>([&](const Fault& f) { seen.push_back("f" + f.what); });
  q.post(Collision{1});
  q.post(Fault{"a"});
  q.post(Collision{2});
  q.post(Fault{"b"});
  EXPECT_TRUE(seen.empty()) << "delivery is deferred";
  q.deliver();
  EXPECT_EQ(seen, (std::vector<std::string>{"c1", "fa", "c2", "fb"}));
  EXPECT_EQ(q.pending(), 0u);
}

TEST(MessageQueue, SubscribersInSubscriptionOrder) {
  MessageQueue q;
  std::vector<int> seen;
  q.subscribe<Collision>([&](const Collision&) { seen.push_back(1); });
  q.subscribe<Collision>([&](const Collision&) { seen.push_back(2); });
  q.subscribe<Collision>([&](const Collision&) { seen.push_back(3); });
  q.post(Collision{0});
  q.deliver();
  EXPECT_EQ(seen, (std::vector<int>{1, 2, 3}));
}

TEST(MessageQueue, PostedDuringDeliveryWaitsForNextDelivery) {
  MessageQueue q;
  std::vector<int> seen;
  q.subscribe<Collision>([&](const Collision& c) {
    seen.push_back(c.id);
    if (c.id < 3) q.post(Collision{c.id + 1});  // a chain must not run away within one delivery
  });
  q.post(Collision{1});
  q.deliver();
  EXPECT_EQ(seen, (std::vector<int>{1}));
  q.deliver();
  EXPECT_EQ(seen, (std::vector<int>{1, 2}));
  q.deliver();
  q.deliver();
  EXPECT_EQ(seen, (std::vector<int>{1, 2, 3}));
}

TEST(GameManager, TickOrderIsDeliverSynchronizeAdvanceThenComponents) {
  std::vector<std::string> log;
  GameManager gm(ClockDef{0.001, 0.002});
  gm.add_game_actor<Recorder>("a", log);
  gm.add_game_actor<Recorder>("b", log);
  gm.add_component<StepCounter>(log);
  gm.messages().post(Collision{7});
  gm.step_external();
  const std::vector<std::string> expected = {
      "component.collision 7", "a.sync@0", "b.sync@0", "a.advance@0", "b.advance@0",
      "a.sync@1", "b.sync@1", "a.advance@1", "b.advance@1", "component.step 0"};
  EXPECT_EQ(log, expected);
  EXPECT_DOUBLE_EQ(gm.clock().time_s(), 0.002);
}

TEST(GameManager, NonGameActorsAreFoundButNeverTicked) {
  std::vector<std::string> log;
  GameManager gm;
  gm.add_actor<Recorder>("scenery", log);
  gm.add_game_actor<Recorder>("vehicle", log);
  gm.tick();
  EXPECT_NE(gm.find_actor("scenery"), nullptr);
  EXPECT_EQ(gm.find_actor("nobody"), nullptr);
  for (const auto& line : log) EXPECT_EQ(line.rfind("vehicle", 0), 0u) << line;
}
