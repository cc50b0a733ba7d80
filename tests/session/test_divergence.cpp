// A diverging vehicle ends the session (issue 22): NaN forced into the chassis through Bullet,
// as a blown-up solver leaves it. The session stops at the step it happens in, says why in the
// summary, keeps every step's log row (none of them NaN) and a complete recording, and gives
// the components their steps to come to rest before it finishes; a healthy one never does.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <BulletDynamics/Dynamics/btRigidBody.h>

#include "sim/session/recording.hpp"
#include "sim/session/session.hpp"

using namespace cabsim;
using namespace cabsim::session;
namespace fs = std::filesystem;

namespace {
fs::path temp(const std::string& name) { return fs::temp_directory_path() / ("cabsim_divergence_test_" + name); }

SessionOptions options(double duration, const fs::path& log = {}, const fs::path& record = {}) {
  SessionOptions o;
  o.duration_s = duration;
  o.fast = true;
  o.quiet = true;
  o.log_csv = log;
  o.record_file = record;
  return o;
}

std::vector<std::vector<std::string>> csv_rows(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream cells_in(line);
    for (std::string cell; std::getline(cells_in, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

// After step `at_step`, puts NaN into the chassis' velocity (the next tick's Bullet step carries
// it into the pose); afterwards takes `rest_steps` safe-stop steps to come to rest, noting each.
class NanAndRest final : public Component {
public:
  NanAndRest(vehicle::Vehicle& v, std::int64_t at_step, int rest_steps) : vehicle_(v), at_(at_step), rest_steps_(rest_steps) {}
  void on_external_step(const StepContext& ctx) override {
    if (ctx.step == at_) vehicle_.chassis().setLinearVelocity(btVector3(std::numeric_limits<btScalar>::quiet_NaN(), 0, 0));
  }
  bool on_safe_stop(const StepContext& ctx) override {
    rest_times.push_back(ctx.time_s);
    return static_cast<int>(rest_times.size()) >= rest_steps_;
  }
  std::vector<double> rest_times;

private:
  vehicle::Vehicle& vehicle_;
  std::int64_t at_;
  int rest_steps_;
};
}  // namespace

TEST(Divergence, ForcedNanStopsTheSessionAtThatStep) {
  const fs::path log = temp("nan.csv"), record = temp("nan.cbrec");
  Session s(options(10.0, log, record));
  auto& nan = s.manager().add_component<NanAndRest>(s.vehicle(), 150, 3);
  const auto start = std::chrono::steady_clock::now();
  const nlohmann::json summary = s.run();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  EXPECT_FALSE(summary["physics_ok"].get<bool>());
  const std::string stopped = summary.value("stopped", "");
  EXPECT_NE(stopped.find("vehicle physics diverged at t = 1.51"), std::string::npos) << summary.dump();
  EXPECT_EQ(summary["failure"], stopped);
  EXPECT_EQ(summary["steps"].get<int>(), 152) << "the step the NaN reached the physics in is the last";
  EXPECT_DOUBLE_EQ(summary["sim_time_s"].get<double>(), 1.52);
  for (const char* k : {"x", "y", "z", "roll", "pitch", "yaw"})
    EXPECT_TRUE(std::isfinite(summary["final_pose"][k].get<double>())) << "final_pose." << k << " is the last finite pose";

  const auto rows = csv_rows(log);
  ASSERT_EQ(rows.size(), 153u) << "header and one row per step, up to the stop";
  EXPECT_EQ(std::stod(rows.back()[0]), 1.52);
  for (std::size_t r = 1; r < rows.size(); ++r)
    for (std::size_t c = 0; c < rows[r].size(); ++c)
      ASSERT_TRUE(std::isfinite(std::stod(rows[r][c]))) << rows[0][c] << " at row " << r << ": " << rows[r][c];

  const Recording rec = read_recording(record);
  EXPECT_TRUE(rec.complete) << rec.damage;
  EXPECT_EQ(rec.inputs.size(), 152u);
  EXPECT_EQ(rec.end.value("steps", 0), 152);

  // Brought to rest after the stop, one external step each, time going on, paced in real time
  // (a live link sees each frame), however fast the session itself ran.
  ASSERT_EQ(nan.rest_times.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(nan.rest_times[i], 1.52 + 0.01 * static_cast<double>(i + 1), 1e-9);
  EXPECT_GE(wall_s, 0.03) << "three paced safe-stop steps take at least three steps of wall time";
  EXPECT_DOUBLE_EQ(s.signals().value(s.signals().resolve("session/safe_state")), 1.0);
  EXPECT_DOUBLE_EQ(s.signals().value(s.signals().resolve("vehicle/physics_ok")), 0.0);
}

TEST(Divergence, AHealthySessionIsNeverBroughtToRest) {
  Session s(options(2.0));
  auto& never = s.manager().add_component<NanAndRest>(s.vehicle(), -1, 1);
  const nlohmann::json summary = s.run();
  EXPECT_TRUE(summary["physics_ok"].get<bool>());
  EXPECT_FALSE(summary.contains("stopped"));
  EXPECT_EQ(summary["steps"].get<int>(), 200);
  EXPECT_TRUE(never.rest_times.empty());
}
