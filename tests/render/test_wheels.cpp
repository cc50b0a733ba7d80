// The vehicle's wheels drawn and posed (steer, spin, suspension travel) and the flashing
// indicator lamps of the instrument overlay, rendered headless through EGL.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>

#include "render/frame_export.hpp"
#include "render/hud.hpp"
#include "render/channel_renderer.hpp"
#include "render/views.hpp"
#include "render/wheel_meshes.hpp"
#include "tests/render/render_fixtures.hpp"
#include "sim/core/error.hpp"
#include "sim/core/signals.hpp"

using namespace cabsim;
using namespace cabsim::render;
using Eigen::Vector3d;
using fixtures::utility_wheels;

namespace {
constexpr double kPi = 3.14159265358979323846;

terrain::Heightmap flat_ground() {  // 400 m square at z = 0 (ROAM)
  terrain::HeightmapDef def;
  def.cell_m = 400.0 / 256;
  def.origin_x_m = -200.0;
  def.origin_y_m = -200.0;
  return terrain::Heightmap(257, 257, std::vector<float>(257 * 257, 0.0f), def);
}

// CG 0.9 m above the ground, facing east: the tyres touch the ground.
const Pose kPose{0.0, 0.0, 0.9, 0.0, 0.0, 0.0};

constexpr int kW = 320, kH = 240;
constexpr double kFovDeg = 45.0;
CameraView camera_view() {
  CameraView v;
  v.width = kW;
  v.height = kH;
  v.vertical_fov_deg = kFovDeg;
  return v;
}

// A world point's pixel (column, row) in the single camera placed by world_from_camera (x
// forward, y left, z up), by the symmetric pinhole the renderer's CameraView is.
Eigen::Vector2d pixel_of(const Eigen::Isometry3d& world_from_camera, const Vector3d& world) {
  const Vector3d c = world_from_camera.inverse() * world;
  const double f = 0.5 * kH / std::tan(kFovDeg * kPi / 360.0);
  return {0.5 * kW - f * c.y() / c.x(), 0.5 * kH - f * c.z() / c.x()};
}

bool is_dark(const std::uint8_t* p) { return p[0] < 32 && p[1] < 32 && p[2] < 32; }
// The rim's grey in the shade (the ground in the sun is brighter, 200 and more).
bool is_rim(const std::uint8_t* p) {
  return p[0] > 40 && p[0] < 110 && std::abs(p[0] - p[2]) < 12 && std::abs(p[0] - p[1]) < 12;
}

struct Blob {
  double column = 0, row = 0;
  double cc = 0, rr = 0, cr = 0;  // second central moments
  int count = 0;
  double axis_rad() const { return 0.5 * std::atan2(2 * cr, cc - rr); }  // major axis, from +column toward +row
};
Blob blob(const ChannelImage& img, const std::function<bool(const std::uint8_t*)>& pick) {
  Blob b;
  for (int r = 0; r < img.height; ++r)
    for (int c = 0; c < img.width; ++c)
      if (pick(img.pixel(c, r))) {
        b.column += c;
        b.row += r;
        ++b.count;
      }
  if (!b.count) return b;
  b.column /= b.count;
  b.row /= b.count;
  for (int r = 0; r < img.height; ++r)
    for (int c = 0; c < img.width; ++c)
      if (pick(img.pixel(c, r))) {
        b.cc += (c - b.column) * (c - b.column);
        b.rr += (r - b.row) * (r - b.row);
        b.cr += (c - b.column) * (r - b.row);
      }
  return b;
}

int differing_pixels(const ChannelImage& a, const ChannelImage& b) {
  int n = 0;
  for (std::size_t i = 0; i < a.rgb.size(); i += 3)
    n += std::abs(a.rgb[i] - b.rgb[i]) + std::abs(a.rgb[i + 1] - b.rgb[i + 1]) + std::abs(a.rgb[i + 2] - b.rgb[i + 2]) > 30;
  return n;
}

void save(const ChannelImage& img, const char* name) {
  const std::filesystem::path out = std::filesystem::path(testing::TempDir()) / "cabsim_wheels";
  std::filesystem::create_directories(out);
  write_png(out / name, img);
}

// A renderer with the ground, the wheels and no body (unless given).
struct Scene {
  ChannelRenderer renderer{camera_view()};
  std::vector<WheelDef> wheels = utility_wheels();
  std::vector<WheelPose> poses;
  explicit Scene(bool body = false) {
    renderer.set_terrain(flat_ground());
    VehicleBody b;
    b.visible = body;
    b.center = Vector3d(0.0, 0.0, 0.25);  // the vehicle file's collision box, raised clear of the wheels
    b.size = Vector3d(4.57, 2.16, 1.1);
    raise_body_above_wheels(b, wheels);
    renderer.set_vehicle_body(b);
    renderer.set_wheels(wheels);
    for (const WheelDef& d : wheels) poses.push_back(ride_pose(d));
  }
  const ChannelImage& draw(const Eigen::Isometry3d& camera) {
    renderer.set_wheel_poses(poses);
    renderer.render_camera(camera, world_from_vehicle(kPose));
    return renderer.images()[0];
  }
  Vector3d world(int wheel, const Vector3d& in_wheel) const {
    return world_from_vehicle(kPose) * vehicle_from_wheel(wheels[wheel], poses[wheel]) * in_wheel;
  }
};

// The left side of the front-left wheel (wheel 0), seen square on from 3 m to its left.
Eigen::Isometry3d side_camera() { return free_camera(1.689, 0.91 + 3.0, 0.47, -kPi / 2, 0.0); }

// Dark and rim pixels inside the projected rim disc of wheel 0 seen by side_camera().
template <class Pick>
Blob in_rim_disc(const Scene& s, const ChannelImage& img, Pick pick) {
  const Eigen::Vector2d c = pixel_of(side_camera(), s.world(0, Vector3d(0, 0, 0)));
  const double radius_px = (pixel_of(side_camera(), s.world(0, Vector3d(0, 0, 0.20955))) - c).norm();
  return blob(img, [&](const std::uint8_t* p) {
    const std::ptrdiff_t i = (p - img.rgb.data()) / 3;
    const double col = static_cast<double>(i % img.width), row = static_cast<double>(i / img.width);
    return std::hypot(col - c.x(), row - c.y()) < 0.85 * radius_px && pick(p);
  });
}
}  // namespace

TEST(Wheels, SpinRollsForwardSteerTurnsLeftTravelLifts) {
  const WheelDef d = utility_wheels()[0];
  const Vector3d top(0, 0, d.radius_m), ahead(d.radius_m, 0, 0);
  WheelPose p = ride_pose(d);
  EXPECT_TRUE((vehicle_from_wheel(d, p).translation() - d.center_m).norm() < 1e-12);
  p.spin_rad = 0.1;  // rolling forward: the top of the wheel moves ahead
  EXPECT_GT((vehicle_from_wheel(d, p) * top).x(), d.center_m.x() + 0.04);
  p = ride_pose(d);
  p.steer_rad = 0.3;  // + left: the front of the wheel turns to +y
  EXPECT_NEAR((vehicle_from_wheel(d, p) * ahead - d.center_m).y(), d.radius_m * std::sin(0.3), 1e-12);
  p = ride_pose(d);
  p.compression_m = d.ride_compression_m + 0.07;
  EXPECT_NEAR(vehicle_from_wheel(d, p).translation().z(), d.center_m.z() + 0.07, 1e-12);
}

TEST(Wheels, BodyBoxIsRaisedClearOfTheWheelsAndBadDefinitionsAreRefused) {
  VehicleBody b;
  b.center = Vector3d(0, 0, 0);
  b.size = Vector3d(4.5, 2.0, 1.0);  // bottom 0.5 m below the CG, below the wheel centres (-0.43)
  raise_body_above_wheels(b, utility_wheels());
  EXPECT_NEAR(b.center.z() - 0.5 * b.size.z(), -0.4302 + 0.3 * 0.4699, 1e-9);
  EXPECT_NEAR(b.center.z() + 0.5 * b.size.z(), 0.5, 1e-12);  // the top stays
  Scene s;
  std::vector<WheelDef> bad = utility_wheels();
  bad[2].radius_m = std::nan("");
  EXPECT_THROW(s.renderer.set_wheels(bad), InputError);
  bad[2].radius_m = 0.3;
  bad[2].rim_radius_m = 0.4;
  EXPECT_THROW(s.renderer.set_wheels(bad), InputError);
  EXPECT_THROW(s.renderer.set_wheel_poses({WheelPose{}}), InputError);
}

TEST(Wheels, ChaseViewShowsTheTyresWhereTheLayoutPutsThem) {
  Scene s(true);
  ViewRig rig;
  const Eigen::Isometry3d camera = chase_camera(kPose, world_from_vehicle(kPose) * Vector3d(0, 0, 0.3), rig);
  const ChannelImage with = s.draw(camera);
  save(with, "chase.png");
  s.renderer.set_wheels({});
  s.poses.clear();
  const ChannelImage without = s.draw(camera);
  EXPECT_EQ(blob(without, is_dark).count, 0);  // nothing else in the scene is that dark

  // Each dark pixel lies inside the projected bounds of a wheel; each rear wheel's lower half
  // (below the body) shows many.
  std::vector<std::array<double, 4>> bounds;  // column min, max, row min, max
  for (int w = 0; w < 4; ++w) {
    std::array<double, 4> b = {1e9, -1e9, 1e9, -1e9};
    for (int k = 0; k < 8; ++k) {
      const WheelDef& d = s.wheels[w];
      const Vector3d corner(k & 1 ? d.radius_m : -d.radius_m, k & 2 ? d.width_m / 2 : -d.width_m / 2, k & 4 ? d.radius_m : -d.radius_m);
      const Eigen::Vector2d p = pixel_of(camera, world_from_vehicle(kPose) * (d.center_m + corner));
      b = {std::min(b[0], p.x()), std::max(b[1], p.x()), std::min(b[2], p.y()), std::max(b[3], p.y())};
    }
    bounds.push_back(b);
  }
  int outside = 0;
  std::array<int, 4> inside{};
  for (int r = 0; r < with.height; ++r)
    for (int c = 0; c < with.width; ++c) {
      if (!is_dark(with.pixel(c, r))) continue;
      bool any = false;
      for (int w = 0; w < 4; ++w)
        if (c >= bounds[w][0] - 1 && c <= bounds[w][1] + 1 && r >= bounds[w][2] - 1 && r <= bounds[w][3] + 1) {
          ++inside[w];
          any = true;
        }
      outside += !any;
    }
  EXPECT_EQ(outside, 0);
  EXPECT_GT(inside[2], 40);  // rear left: on the image's left (x forward, y left)
  EXPECT_GT(inside[3], 40);
  EXPECT_LT(bounds[2][1], bounds[3][0]);
}

TEST(Wheels, SteeringTurnsTheFrontWheelsOutlineSeenFromAbove) {
  Scene s;
  // Straight down onto the front-left wheel from 6 m.
  const Eigen::Isometry3d camera = free_camera(1.689, 0.91, 6.0, 0.0, -kPi / 2);
  auto axis_of_wheel = [&](double steer) {
    s.poses[0].steer_rad = steer;
    const ChannelImage& img = s.draw(camera);
    // Where the wheel's centre and heading are in the image; its dark tread around there
    // (wheel 1 is 1.82 m to the right, about 95 px).
    const Eigen::Vector2d c = pixel_of(camera, s.world(0, Vector3d(0, 0, 0)));
    const Blob b = blob(img, [&](const std::uint8_t* p) {
      const std::ptrdiff_t i = (p - img.rgb.data()) / 3;
      return std::abs(static_cast<double>(i % img.width) - c.x()) < 45 && std::abs(static_cast<double>(i / img.width) - c.y()) < 45 &&
             is_dark(p);
    });
    EXPECT_GT(b.count, 200) << steer;
    const Eigen::Vector2d a = pixel_of(camera, s.world(0, Vector3d(0.4, 0, 0)));
    return std::pair{b.axis_rad(), std::atan2(a.y() - c.y(), a.x() - c.x())};
  };
  auto same_line = [](double a, double b) { return std::abs(std::remainder(a - b, kPi)); };
  const auto [straight, straight_expected] = axis_of_wheel(0.0);
  const auto [steered, steered_expected] = axis_of_wheel(0.45);
  save(s.renderer.images()[0], "steered.png");
  EXPECT_LT(same_line(straight, straight_expected), 0.06);
  EXPECT_LT(same_line(steered, steered_expected), 0.06);
  EXPECT_NEAR(same_line(steered, straight), 0.45, 0.08);
}

TEST(Wheels, SpinTurnsTheSpokesAndTravelLiftsTheWheel) {
  Scene s;
  const ChannelImage ride = s.draw(side_camera());
  save(ride, "side.png");
  const Blob rim = in_rim_disc(s, ride, is_rim), gaps = in_rim_disc(s, ride, is_dark);
  EXPECT_GT(rim.count, 150);  // spokes, lip and hub
  EXPECT_GT(gaps.count, 150);
  // Half a spoke period (72 / 2 degrees): spokes where the gaps were.
  s.poses[0].spin_rad = kPi / 5;
  const ChannelImage half = s.draw(side_camera());
  const int changed = differing_pixels(ride, half);
  EXPECT_GT(changed, gaps.count / 2);
  // A whole spoke period looks as it did at rest: the wheel turned about its own axle.
  s.poses[0].spin_rad = 2 * kPi / 5;
  EXPECT_LT(differing_pixels(ride, s.draw(side_camera())), changed / 10);

  // 8 cm of bump travel lifts the whole wheel by its projection (about 8 px at 3 m).
  s.poses[0].spin_rad = 0.0;
  s.poses[0].compression_m = s.wheels[0].ride_compression_m + 0.08;
  const ChannelImage bump = s.draw(side_camera());
  const double lift_px = pixel_of(side_camera(), s.world(0, Vector3d(0, 0, -0.08))).y() -
                         pixel_of(side_camera(), s.world(0, Vector3d(0, 0, 0))).y();
  EXPECT_GT(lift_px, 6.0);
  const Blob before = blob(ride, is_rim), after = blob(bump, is_rim);
  EXPECT_NEAR(before.row - after.row, lift_px, 0.2 * lift_px);
  EXPECT_NEAR(before.column, after.column, 0.5);
}

namespace {
// The signals a frame export reads for a vehicle with the utility wheels, the free camera at
// side_camera().
struct ExportSignals {
  SignalTable table;
  std::vector<Signal> pose, wheel;  // wheel: steer, omega, compression of each wheel in turn
  fixtures::SceneInputs scene{table};
  Signal& buttons = scene.buttons;
  ExportSignals() {
    for (const char* n : {"vehicle/x", "vehicle/y", "vehicle/z", "vehicle/roll", "vehicle/pitch", "vehicle/yaw"})
      pose.push_back(table.add_real(n, "m"));
    pose[2].set(kPose.z);
  }
  void add_wheels() {
    for (int i = 0; i < 4; ++i)
      for (const char* n : {"steer", "omega", "compression"}) {
        wheel.push_back(table.add_real("wheel/" + std::to_string(i) + "/" + n, ""));
        if (std::string(n) == "compression") wheel.back().set(0.0858);
      }
  }
};
}  // namespace

TEST(Wheels, FrameExportSpinsThemByTheirOmegaOverEveryStepAndLiftsThemByCompression) {
  ExportSignals sig;
  const calibration::CabDef cab = calibration::load_cab(calibration::default_cab_path());
  const terrain::Heightmap ground = flat_ground();
  FrameExportOptions o;
  o.view = "free";
  o.wheels = utility_wheels();
  o.body.visible = false;
  FrameExportComponent::declare_free_view_signals(sig.table);
  const Eigen::Isometry3d cam = side_camera();
  const Vector3d at = cam.translation();
  const double values[5] = {at.x(), at.y(), at.z(), -kPi / 2, 0.0};
  const char* names[5] = {"x", "y", "z", "yaw", "pitch"};
  for (int k = 0; k < 5; ++k)
    ASSERT_EQ(sig.table.try_set(sig.table.resolve(std::string("view/free/") + names[k]), values[k]), "") << names[k];
  EXPECT_THROW(FrameExportComponent(sig.table, ground, cab, {}, 1, kW / 2, kH / 2, Vector3d(0, 0, 0), o), InputError);
  sig.add_wheels();
  const std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / "cabsim_wheels_export";
  std::filesystem::remove_all(dir);
  FrameExportComponent exporter(sig.table, ground, cab, dir, 2, kW / 2, kH / 2, Vector3d(0, 0, 0), o);
  // 36 degrees per 10 ms step and a frame every other step: 72 degrees a frame, one spoke
  // period, so the first two frames look alike only if the step between them is integrated too
  // (72 then 144 degrees); then 18 degrees a step: the third frame (180) is half a period on.
  sig.wheel[1].set(kPi / 5 / 0.01);
  std::vector<ChannelImage> frames;
  for (int step = 0; step < 6; ++step) {
    if (step == 4) sig.wheel[1].set(kPi / 10 / 0.01);
    exporter.on_external_step(StepContext{step, 0.01 * (step + 1), 0.01});
    if (step % 2 == 1) frames.push_back(exporter.renderer().images()[0]);
  }
  ASSERT_EQ(exporter.frames_written(), 3);
  save(frames[2], "export_half_turn.png");
  const int turned = differing_pixels(frames[1], frames[2]);
  EXPECT_GT(turned, 150);
  EXPECT_LT(differing_pixels(frames[0], frames[1]) * 10, turned);
  // The wheel's compression signal lifts it.
  sig.wheel[2].set(0.0858 + 0.08);
  sig.wheel[1].set(0.0);
  const Blob before = blob(frames[0], is_rim);
  exporter.on_external_step(StepContext{6, 0.07, 0.01});
  exporter.on_external_step(StepContext{7, 0.08, 0.01});
  EXPECT_GT(before.row - blob(exporter.renderer().images()[0], is_rim).row, 5.0);
}

TEST(IndicatorLamps, TheOverlayShowsTheLampsAsTheVehiclesFlasherLightsThem) {
  // The flashing is the vehicle's (sim/vehicle/flasher.hpp, tested there): the overlay shows
  // lamp/indicator_left|right as they are at each frame, whatever the switch, and the handbrake
  // from its button.
  ExportSignals sig;
  Signal& left = sig.scene.indicator_left;
  Signal& right = sig.scene.indicator_right;
  const calibration::CabDef cab = calibration::load_cab(calibration::default_cab_path());
  FrameExportOptions o;
  o.view = "free";  // the overlay is on in every view but the driver's
  o.body.visible = false;
  FrameExportComponent::declare_free_view_signals(sig.table);
  const std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / "cabsim_flasher_export";
  std::filesystem::remove_all(dir);
  FrameExportComponent exporter(sig.table, flat_ground(), cab, dir, 1, kW / 2, kH / 2, Vector3d(0, 0, 0), o);
  const ChannelImage& img = exporter.renderer().images()[0];
  auto lamp = [&](int k) {  // lamp k's centre: HudLayer's row of lamps, 0.12 apart from 0.06
    const double aspect = static_cast<double>(img.width) / img.height, s = HudLayer::kScale;
    return img.pixel(static_cast<int>(s * (0.06 + 0.12 * k) / aspect * img.width), static_cast<int>((1.0 - s * 0.44) * img.height));
  };
  auto green = [](const std::uint8_t* p) { return p[1] > 150 && p[0] < 100; };
  auto red = [](const std::uint8_t* p) { return p[0] > 150 && p[1] < 100; };
  auto step = [&, n = 0]() mutable {
    exporter.on_external_step(StepContext{n, 0.01 * (n + 1), 0.01});
    ++n;
  };
  sig.buttons.set(16 | 1);  // indicator left and the handbrake switched on
  left.set(1.0);
  step();
  save(img, "flasher_lit.png");
  EXPECT_TRUE(green(lamp(0)));
  EXPECT_FALSE(green(lamp(1)));
  EXPECT_TRUE(red(lamp(2)));
  left.set(0.0);  // the relay's dark half: the switch is still on
  step();
  EXPECT_FALSE(green(lamp(0)));
  EXPECT_TRUE(red(lamp(2))) << "the handbrake does not flash";
  right.set(1.0);
  step();
  EXPECT_FALSE(green(lamp(0)));
  EXPECT_TRUE(green(lamp(1)));
}
