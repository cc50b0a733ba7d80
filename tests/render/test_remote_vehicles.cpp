// The vehicles a session does not simulate (the classroom's other cabs): each drawn from its
// signals with its kind's body and posed wheels, in the driver's channels and the instructor's
// views, not while it is out of the world; rendered headless through EGL. The remote vehicle's
// signals are declared here as its owner (the classroom's peer table) declares them.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <thread>
#include <string>
#include <vector>

#include "calibration/cab.hpp"
#include "render/channel_renderer.hpp"
#include "render/frame_export.hpp"
#include "render/live_display.hpp"
#include "render/scene_state.hpp"
#include "sim/core/error.hpp"
#include "sim/core/game_manager.hpp"
#include "sim/core/signals.hpp"
#include "tests/render/render_fixtures.hpp"

using namespace cabsim;
using namespace cabsim::render;
using Eigen::Vector3d;

namespace {
// The own vehicle at the origin facing east, CG 0.5 m up, its eye 1 m above and 0.5 m ahead.
const Vector3d kEyeOffset(0.5, 0.0, 1.0);
constexpr int kW = 320, kH = 180;

// The light utility vehicle's look (content/vehicles/light_utility_4x4.toml: its body box and
// wheels, CG 0.9 m above the ground) as the render part builds it from the file.
VehicleModel utility_model() {
  VehicleModel m;
  m.wheels = fixtures::utility_wheels();
  m.body.center = Vector3d(0.0, 0.0, 0.35);
  m.body.size = Vector3d(4.6, 2.2, 1.4);
  m.body.color = {0.90f, 0.75f, 0.10f};  // yellow: told apart from the own (red) body, the grass and the sky
  raise_body_above_wheels(m.body, m.wheels);
  return m;
}

// A session's signal table and remote vehicle list, the own vehicle's signals declared as the
// session declares them, and remote vehicles' as the classroom's peer table declares them.
struct World {
  GameManager manager;
  SignalTable& signals = manager.signals();
  std::vector<Signal> own;
  fixtures::SceneInputs scene{signals};
  World() {
    for (const char* n : {"vehicle/x", "vehicle/y", "vehicle/z", "vehicle/roll", "vehicle/pitch", "vehicle/yaw"})
      own.push_back(signals.add_real(n, "m"));
    own[2].set(0.5);
  }
  struct Remote {
    Signal x, y, z, roll, pitch, yaw, stale, in_world;
    std::vector<Signal> steer, spin, travel;
  };
  // PREFIX/* declared (stale, as before a first sample), then the entry appended.
  // With `in_world` also PREFIX/in_world, as the classroom declares it (out of the world at first).
  Remote add(const std::string& prefix, const std::string& kind, bool known, std::size_t wheels, bool in_world = false) {
    Remote r;
    const std::string p = prefix + "/";
    for (auto [s, n] : {std::pair{&r.x, "x"}, {&r.y, "y"}, {&r.z, "z"}, {&r.roll, "roll"}, {&r.pitch, "pitch"}, {&r.yaw, "yaw"}})
      *s = signals.add_real(p + n, "m");
    r.stale = signals.add(p + "stale", {.unit = "bool", .kind = SignalKind::boolean, .initial = 1.0});
    if (in_world) r.in_world = signals.add(p + "in_world", {.unit = "bool", .kind = SignalKind::boolean});
    for (std::size_t w = 0; w < wheels; ++w) {
      const std::string wp = p + "wheel/" + std::to_string(w) + "/";
      r.steer.push_back(signals.add_real(wp + "steer", "rad"));
      r.spin.push_back(signals.add_real(wp + "spin", "rad/s"));
      r.travel.push_back(signals.add_real(wp + "travel", "m"));
    }
    manager.remote_vehicles().add({prefix, kind, wheels, known});
    return r;
  }
};

// Where the remote utility vehicle stands: on the ground (CG 0.9 m up), the tyres at ride.
void place(World::Remote& r, double x, double y, double yaw) {
  r.x.set(x);
  r.y.set(y);
  r.z.set(0.9);
  r.yaw.set(yaw);
  for (Signal& t : r.travel) t.set(0.0858);
  r.stale.set(0.0);
}

VehicleModelSource utility_source(int* loads = nullptr) {
  return [loads](const std::string& kind) -> std::optional<VehicleModel> {
    if (loads) ++*loads;
    if (kind == "light_utility_4x4") return utility_model();
    return std::nullopt;
  };
}

FrameExportOptions options_for(World& w, const std::string& view, int* loads = nullptr) {
  FrameExportOptions o;
  o.view = view;
  o.remote_vehicles = &w.manager.remote_vehicles();
  o.vehicle_models = utility_source(loads);
  o.body.visible = false;  // the own body out of the way: only the remote one is looked at
  return o;
}

// Pixels of a rectangle of `img` (its centre part: half the width, the middle) that differ
// between two images by more than a few levels.
int changed(const ChannelImage& a, const ChannelImage& b, int c0, int c1, int r0, int r1) {
  int n = 0;
  for (int r = r0; r < r1; ++r)
    for (int c = c0; c < c1; ++c) {
      const std::uint8_t *p = a.pixel(c, r), *q = b.pixel(c, r);
      n += std::abs(p[0] - q[0]) + std::abs(p[1] - q[1]) + std::abs(p[2] - q[2]) > 24;
    }
  return n;
}
// Yellow in light or shade: red and green alike, blue far below (grass has more green than red).
bool is_yellow(const std::uint8_t* p) { return p[0] > 50 && p[1] > 0.6 * p[0] && p[0] + 10 > p[1] && p[2] < 0.4 * p[0]; }
int yellow_count(const ChannelImage& img) {
  int n = 0;
  for (int r = 0; r < img.height; ++r)
    for (int c = 0; c < img.width; ++c) n += is_yellow(img.pixel(c, r));
  return n;
}
bool is_dark(const std::uint8_t* p) { return p[0] < 40 && p[1] < 40 && p[2] < 40; }
int dark_count(const ChannelImage& img, int c0, int c1, int r0, int r1) {
  int n = 0;
  for (int r = r0; r < r1; ++r)
    for (int c = c0; c < c1; ++c) n += is_dark(img.pixel(c, r));
  return n;
}

std::filesystem::path out_dir() {
  const std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / "cabsim_render_test";
  std::filesystem::create_directories(dir);
  return dir;
}

// A world point in the cab's frame: the cab file's eye moved to the driver's (CG 0.5 m up at
// the origin: the eye at world (0.5, 0, 1.5)).
Vector3d cab_of(const calibration::CabDef& cab, const Vector3d& world) { return world - (Vector3d(0.5, 0.0, 1.5) - cab.eye); }
}  // namespace

TEST(RemoteVehicles, OneFifteenMetresAheadIsDrawnInTheDriversChannelsWithItsWheelsAndNotWhenStale) {
  World w;
  const calibration::CabDef cab = calibration::load_cab(calibration::default_cab_path());
  const terrain::Heightmap ground = fixtures::flat_ground(257);
  int loads = 0;
  // Made before the remote vehicle appears: the reader picks it up as it appears.
  // Frames written (the export draws only what it writes), PNGs of each channel.
  FrameExportComponent with(w.signals, ground, cab, out_dir() / "remote_with", 1, kW, kH, kEyeOffset, options_for(w, "driver", &loads));
  FrameExportOptions none = options_for(w, "driver");
  none.remote_vehicles = nullptr;
  FrameExportComponent without(w.signals, ground, cab, out_dir() / "remote_without", 1, kW, kH, kEyeOffset, none);
  World::Remote r = w.add("peer/cab2", "light_utility_4x4", true, 4);
  // 15 m ahead of the driver, 3 m to the left (inside one channel: straight ahead is the joint
  // of the two front screens), facing the same way, on the ground.
  place(r, 15.0, 3.0, 0.0);

  StepContext ctx{0, 0.01, 0.01};
  with.on_external_step(ctx);
  without.on_external_step(ctx);
  EXPECT_EQ(with.renderer().remote_vehicles_drawn(), 1u);
  // The channel and pixel of its body's rear centre, and of its rear wheels' bottom.
  const Vector3d rear(15.0 - 2.3, 3.0, 0.9 + 0.35), tyres(15.0 - 1.689, 3.0, 0.15);
  int channel = -1, column = 0, row = 0, tyre_row = 0;
  for (std::size_t i = 0; i < with.renderer().frusta().size(); ++i) {
    const Vector3d ndc = calibration::project_ndc(with.renderer().frusta()[i], cab_of(cab, rear));
    if (std::abs(ndc.x()) < 0.8 && std::abs(ndc.y()) < 0.8 && ndc.z() > -1 && ndc.z() < 1) {
      channel = static_cast<int>(i);
      column = static_cast<int>((ndc.x() + 1) / 2 * kW);
      row = static_cast<int>((1 - ndc.y()) / 2 * kH);
      tyre_row = static_cast<int>((1 - calibration::project_ndc(with.renderer().frusta()[i], cab_of(cab, tyres)).y()) / 2 * kH);
    }
  }
  ASSERT_GE(channel, 0);
  const ChannelImage& seen = with.renderer().images()[channel];
  const ChannelImage& empty = without.renderer().images()[channel];
  EXPECT_GT(changed(seen, empty, column - 30, column + 30, row - 20, tyre_row + 4), 600)
      << "a vehicle ahead covers the middle of its channel";
  EXPECT_GT(yellow_count(seen), 300) << "its own kind's body (yellow), not the own vehicle's";
  EXPECT_EQ(yellow_count(empty), 0);
  // Its tyres below the body: dark pixels just above where they touch the ground, none without it.
  EXPECT_GT(dark_count(seen, column - 30, column + 30, tyre_row - 8, tyre_row + 2), 40);
  EXPECT_EQ(dark_count(empty, column - 30, column + 30, tyre_row - 8, tyre_row + 2), 0);
  // No other channel sees it (they look to the sides).
  for (std::size_t i = 0; i < with.renderer().images().size(); ++i)
    if (static_cast<int>(i) != channel) {
      EXPECT_EQ(changed(with.renderer().images()[i], without.renderer().images()[i], 0, kW, 0, kH), 0) << i;
    }
  write_png(out_dir() / "remote_ahead.png", with.renderer().mosaic());
  EXPECT_EQ(loads, 1);

  // Stale (no sample, or out of the world): not drawn; the image is the one without it.
  r.stale.set(1.0);
  with.on_external_step(StepContext{1, 0.02, 0.01});
  without.on_external_step(StepContext{1, 0.02, 0.01});
  EXPECT_EQ(with.renderer().remote_vehicles_drawn(), 0u);
  EXPECT_EQ(changed(seen, empty, 0, kW, 0, kH), 0);
  // Back in the world.
  r.stale.set(0.0);
  with.on_external_step(StepContext{2, 0.03, 0.01});
  EXPECT_GT(yellow_count(seen), 300);
  EXPECT_EQ(loads, 1) << "a kind's model is loaded once";
}

TEST(RemoteVehicles, ChaseViewShowsItsWheelsSteerAndTwoKindsEachWithItsShape) {
  World w;
  const calibration::CabDef cab = calibration::load_cab(calibration::default_cab_path());
  const terrain::Heightmap ground = fixtures::flat_ground(257);
  int loads = 0;
  FrameExportComponent chase(w.signals, ground, cab, out_dir() / "remote_chase", 1, kW, kH, kEyeOffset, options_for(w, "chase", &loads));
  // Broadside to the chase camera (9 m behind, 3 m up), 12 m ahead of the own vehicle: the
  // front wheels' steer shows as their turn out of the body's side.
  World::Remote r = w.add("peer/cab2", "light_utility_4x4", true, 4);
  place(r, 12.0, 0.0, M_PI / 2);
  chase.on_external_step(StepContext{0, 0.01, 0.01});
  const ChannelImage straight = chase.renderer().images()[0];
  write_png(out_dir() / "remote_chase_straight.png", straight);
  for (int k : {0, 1}) r.steer[k].set(0.5);
  chase.on_external_step(StepContext{1, 0.02, 0.01});
  const ChannelImage steered = chase.renderer().images()[0];
  write_png(out_dir() / "remote_chase_steered.png", steered);
  EXPECT_GT(changed(straight, steered, 0, 2 * kW, 0, 2 * kH), 30) << "the steered front wheels look otherwise";

  // Spin integrated from PREFIX/wheel/N/spin: a quarter of a spoke's pitch turns the spokes.
  for (int k : {0, 1}) r.steer[k].set(0.0);
  for (Signal& s : r.spin) s.set(0.2 * M_PI / 0.01 / 2);  // 0.1 pi a step
  chase.on_external_step(StepContext{2, 0.03, 0.01});
  EXPECT_GT(changed(straight, chase.renderer().images()[0], 0, 2 * kW, 0, 2 * kH), 10) << "the spokes turned";
  for (Signal& s : r.spin) s.set(0.0);

  // A second cab of a kind this installation does not have: the plain 4.6 x 2.1 x 1.2 m box,
  // no model asked for; and a third of the known kind, which shares the loaded model.
  World::Remote box = w.add("peer/cab3", "hovercraft", false, 4);
  place(box, 20.0, 8.0, 0.0);
  box.z.set(0.2);  // the box's centre 0.4 m above the CG: its bottom on the ground
  World::Remote third = w.add("peer/cab4", "light_utility_4x4", true, 4);
  place(third, 20.0, -8.0, 0.0);
  chase.on_external_step(StepContext{3, 0.04, 0.01});
  EXPECT_EQ(chase.renderer().remote_vehicles_drawn(), 3u);
  EXPECT_EQ(loads, 1);
  write_png(out_dir() / "remote_chase_three.png", chase.renderer().images()[0]);
}

TEST(RemoteVehicles, OneStaleButHeldInTheWorldIsDrawnGreyUntilItLeavesTheWorld) {
  World w;
  const calibration::CabDef cab = calibration::load_cab(calibration::default_cab_path());
  FrameExportComponent chase(w.signals, fixtures::flat_ground(257), cab, out_dir() / "remote_stale", 1, kW, kH, kEyeOffset,
                             options_for(w, "chase"));
  World::Remote r = w.add("peer/cab2", "light_utility_4x4", true, 4, true);
  place(r, 12.0, 0.0, M_PI / 2);
  chase.on_external_step(StepContext{0, 0.01, 0.01});
  EXPECT_EQ(chase.renderer().remote_vehicles_drawn(), 0u) << "stale and not in the world: no sample yet";
  r.in_world.set(1.0);
  chase.on_external_step(StepContext{1, 0.02, 0.01});
  const ChannelImage live = chase.renderer().images()[0];
  EXPECT_EQ(chase.renderer().remote_vehicles_drawn(), 1u);
  EXPECT_GT(yellow_count(live), 1000);
  r.stale.set(1.0);  // no sample for a second: held where it was, grey
  chase.on_external_step(StepContext{2, 0.03, 0.01});
  const ChannelImage stale = chase.renderer().images()[0];
  write_png(out_dir() / "remote_chase_stale.png", stale);
  EXPECT_EQ(chase.renderer().remote_vehicles_drawn(), 1u);
  EXPECT_EQ(yellow_count(stale), 0);
  EXPECT_GT(changed(live, stale, 0, 2 * kW, 0, 2 * kH), 1000) << "its body grey instead of yellow";
  r.in_world.set(0.0);  // removed
  chase.on_external_step(StepContext{3, 0.04, 0.01});
  EXPECT_EQ(chase.renderer().remote_vehicles_drawn(), 0u);
  r.in_world.set(1.0);  // a new sample brings it back, in its colour
  r.stale.set(0.0);
  chase.on_external_step(StepContext{4, 0.05, 0.01});
  EXPECT_EQ(changed(live, chase.renderer().images()[0], 0, 2 * kW, 0, 2 * kH), 0);
}

TEST(RemoteVehicles, ReaderPicksThemUpAndInterpolatesTheirPoses) {
  World w;
  SceneStateReader reader(w.signals, 0, {}, false, w.manager.remote_vehicles(), utility_source());
  SceneState a, b;
  reader.read(0.0, a);
  EXPECT_TRUE(a.remotes.empty());
  EXPECT_EQ(a.remote_models, nullptr);
  World::Remote r = w.add("peer/cab2", "light_utility_4x4", true, 4);
  reader.read(0.0, a);
  ASSERT_EQ(a.remotes.size(), 1u);
  EXPECT_TRUE(a.remotes[0].gone) << "stale until its first sample";
  place(r, 10.0, 0.0, 3.0);
  r.steer[0].set(0.2);
  r.spin[0].set(10.0);  // rad/s
  reader.advance(StepContext{0, 0.01, 0.01});
  reader.read(0.01, a);
  ASSERT_NE(a.remote_models, nullptr);
  ASSERT_EQ(a.remote_models->size(), 2u);  // [0] the unknown kind's box
  EXPECT_EQ(a.remotes[0].kind, 1u);
  EXPECT_FALSE(a.remotes[0].gone);
  ASSERT_EQ(a.remotes[0].wheels.size(), 4u);
  EXPECT_NEAR(a.remotes[0].wheels[0].spin_rad, 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(a.remotes[0].wheels[0].steer_rad, 0.2);
  EXPECT_DOUBLE_EQ(a.remotes[0].wheels[1].compression_m, 0.0858);
  r.x.set(12.0);
  r.yaw.set(-3.0);  // across +-pi
  reader.advance(StepContext{1, 0.02, 0.01});
  reader.read(0.02, b);
  const SceneState mid = interpolate(a, b, 0.015);
  EXPECT_NEAR(mid.remotes[0].pose.x, 11.0, 1e-9);
  EXPECT_NEAR(std::abs(mid.remotes[0].pose.yaw), M_PI, 1e-9) << "the short way round";
  EXPECT_NEAR(mid.remotes[0].wheels[0].spin_rad, 0.15, 1e-9);
  // Out of the world between the two: the nearer snapshot's, no sweep.
  r.stale.set(1.0);
  reader.read(0.02, b);
  EXPECT_FALSE(interpolate(a, b, 0.0125).remotes[0].gone);
  EXPECT_TRUE(interpolate(a, b, 0.0175).remotes[0].gone);
  // One that appears in the later snapshot is drawn from it.
  w.add("peer/cab3", "nothing_here", false, 0);
  reader.read(0.02, b);
  EXPECT_EQ(interpolate(a, b, 0.0125).remotes.size(), 2u);
  EXPECT_EQ(interpolate(a, b, 0.0125).remotes[1].kind, 0u);
  // An owner that did not declare a pose signal: one clear error naming it.
  w.manager.remote_vehicles().add({"peer/ghost", "", 0, false});
  try {
    reader.read(0.03, b);
    FAIL() << "no error for a missing signal";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("peer/ghost/x"), std::string::npos) << e.what();
  }
}

TEST(RemoteVehicles, RendererRefusesAKindOutOfRangeOrAWheelCountThatDiffers) {
  CameraView v;
  v.width = 64;
  v.height = 36;
  ChannelRenderer renderer(v);
  const std::vector<VehicleModel> models = {unknown_vehicle_model(), utility_model()};
  RemotePose p;
  p.kind = 2;
  EXPECT_THROW(renderer.set_remote_vehicles(models, {p}), InputError);
  p.kind = 1;
  p.wheels.resize(3);
  EXPECT_THROW(renderer.set_remote_vehicles(models, {p}), InputError);
  p.wheels.resize(4);
  p.gone = false;
  p.pose.x = std::nan("");
  renderer.set_remote_vehicles(models, {p});
  EXPECT_EQ(renderer.remote_vehicles_drawn(), 0u) << "a pose not finite is not drawn";
}

TEST(RemoteVehicles, TheLiveDisplaysRenderThreadDrawsOneThatAppearsMidSession) {
  World w;
  const calibration::CabDef cab = calibration::load_cab(calibration::default_cab_path());
  LiveDisplayOptions o;
  o.target = DisplayTarget::offscreen;
  o.view = ViewKind::chase;
  o.view_width = 2 * kW;
  o.view_height = 2 * kH;
  o.body.visible = false;
  o.remote_vehicles = &w.manager.remote_vehicles();
  o.vehicle_models = utility_source();
  std::mutex mutex;
  int yellow = -1;
  std::int64_t frames_with_it = 0;
  o.on_frame = [&](const LiveFrame& f) {
    std::lock_guard<std::mutex> lock(mutex);
    yellow = yellow_count(f.renderer->images()[0]);
    frames_with_it += f.renderer->remote_vehicles_drawn() > 0;
  };
  LiveDisplayComponent live(w.signals, fixtures::flat_ground(257), cab, kEyeOffset, o);
  live.on_external_step(StepContext{0, 0.01, 0.01});
  // It appears (its kind loaded on this, the simulation thread) and gets its first sample.
  World::Remote r = w.add("peer/cab2", "light_utility_4x4", true, 4);
  place(r, 12.0, 0.0, M_PI / 2);
  live.on_external_step(StepContext{1, 0.02, 0.01});
  live.on_external_step(StepContext{2, 0.03, 0.01});
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < until) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (frames_with_it >= 2) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_GE(frames_with_it, 2) << "the render thread never drew it";
  EXPECT_GT(yellow, 1000) << "its body in the chase view";
}
