// The instrument overlay and the views besides the driver's, rendered headless through EGL.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>

#include "calibration/cab.hpp"
#include "render/frame_export.hpp"
#include "render/hud.hpp"
#include "render/channel_renderer.hpp"
#include "render/views.hpp"
#include "sim/core/signals.hpp"
#include "tests/render/render_fixtures.hpp"

using namespace cabsim;
using namespace cabsim::render;
using Eigen::Vector3d;

namespace {
constexpr double kPi = 3.14159265358979323846;

terrain::Heightmap flat_ground() { return fixtures::flat_ground(257); }

bool is_red(const std::uint8_t* p) { return p[0] > 80 && p[0] > 3 * p[1] && p[0] > 3 * p[2]; }
bool is_needle(const std::uint8_t* p) { return p[0] > 200 && p[1] > 70 && p[1] < 160 && p[2] < 60; }
bool is_white(const std::uint8_t* p) { return p[0] > 200 && p[1] > 200 && p[2] > 200; }

struct Centroid {
  double column = 0, row = 0;
  int count = 0;
};
Centroid centroid(const ChannelImage& img, const std::function<bool(const std::uint8_t*)>& pick, int c0 = 0, int r0 = 0,
                  int c1 = -1, int r1 = -1) {
  Centroid c;
  for (int r = r0; r < (r1 < 0 ? img.height : r1); ++r)
    for (int col = c0; col < (c1 < 0 ? img.width : c1); ++col)
      if (pick(img.pixel(col, r))) {
        c.column += col;
        c.row += r;
        ++c.count;
      }
  if (c.count) {
    c.column /= c.count;
    c.row /= c.count;
  }
  return c;
}

// Layout units of the overlay (HudLayer::kScale of 0..aspect across, 0..1 up) to a pixel.
std::pair<int, int> hud_pixel(const ChannelImage& img, double u, double v) {
  const double aspect = static_cast<double>(img.width) / img.height, k = HudLayer::kScale;
  return {static_cast<int>(k * u / aspect * img.width), static_cast<int>((1.0 - k * v) * img.height)};
}

struct PoseSignals : fixtures::PoseSignals {
  PoseSignals() {
    s[0].set(10.0);
    s[1].set(-5.0);
    s[5].set(0.6);  // heading north-east
  }
};

FrameExportOptions red_body_options(const std::string& view) {
  FrameExportOptions o;
  o.body.size = Vector3d(4.0, 1.8, 1.0);
  o.body.color = {0.9f, 0.05f, 0.05f};
  o.view = view;
  return o;
}
}  // namespace

TEST(Hud, NeedleTurnsWithSpeedAndRpmAndTheGearGlyphAndLampsChange) {
  CameraView v;
  v.width = 640;
  v.height = 360;
  ChannelRenderer renderer(v);
  renderer.set_terrain(flat_ground());
  renderer.set_vehicle_body(VehicleBody{.visible = false});
  const HudSettings hs;
  renderer.set_hud(true, hs);
  const Eigen::Isometry3d camera = free_camera(0, 0, 2, 0, 0);
  const HudLayer::Dial speed = HudLayer::speed_dial(hs), rpm = HudLayer::rpm_dial(hs);

  auto needle_deg = [&](const ChannelImage& img, const HudLayer::Dial& d) {
    const auto [c0, r0] = hud_pixel(img, d.cx - d.radius, d.cy + d.radius);
    const auto [c1, r1] = hud_pixel(img, d.cx + d.radius, d.cy - d.radius);
    const Centroid n = centroid(img, is_needle, c0, r0, c1, r1);
    EXPECT_GT(n.count, 20);
    const auto [cc, cr] = hud_pixel(img, d.cx, d.cy);
    return std::atan2(-(n.row - cr), n.column - cc) * 180.0 / kPi;
  };
  auto lit = [&](const ChannelImage& img, double u, double v) {
    const auto [c, r] = hud_pixel(img, u, v);
    return img.pixel(c, r);
  };

  renderer.set_instruments(Instruments{.speed_mps = 0.0, .rpm = 800.0, .gear = 1, .lamps = 0});
  renderer.render_camera(camera, Eigen::Isometry3d::Identity());
  const ChannelImage slow = renderer.images()[0];
  renderer.set_instruments(Instruments{.speed_mps = 20.0, .rpm = 3000.0, .gear = 3, .lamps = 1u << 2});
  renderer.render_camera(camera, Eigen::Isometry3d::Identity());
  const ChannelImage fast = renderer.images()[0];

  // The needle's pixels lie along the angle the dial gives the value (the centroid sits on the
  // needle's axis); 72 km/h of 160 and 3000 of 5000 rpm.
  EXPECT_NEAR(needle_deg(slow, speed), 225.0 - 360.0, 6.0);
  EXPECT_NEAR(needle_deg(fast, speed), HudLayer::needle_angle(speed, 72.0) * 180.0 / kPi, 6.0);
  EXPECT_NEAR(needle_deg(slow, rpm), HudLayer::needle_angle(rpm, 800.0) * 180.0 / kPi - 360.0, 6.0);
  EXPECT_NEAR(needle_deg(fast, rpm), HudLayer::needle_angle(rpm, 3000.0) * 180.0 / kPi, 6.0);
  // Gear 1 lights segments b and c only; gear 3 adds a (top), d (bottom) and g (middle).
  EXPECT_FALSE(is_white(lit(slow, 0.89, 0.30)));
  EXPECT_TRUE(is_white(lit(fast, 0.89, 0.30)));
  EXPECT_TRUE(is_white(lit(slow, 0.94, 0.25)));
  EXPECT_TRUE(is_white(lit(fast, 0.94, 0.25)));
  EXPECT_FALSE(is_white(lit(slow, 0.89, 0.20)));
  EXPECT_TRUE(is_white(lit(fast, 0.89, 0.20)));
  EXPECT_FALSE(is_white(lit(fast, 0.84, 0.25)));  // f stays dark in a 3
  // The handbrake lamp (bit 2, third from the left) turns red.
  EXPECT_FALSE(is_red(lit(slow, 0.30, 0.44)));
  EXPECT_TRUE(is_red(lit(fast, 0.30, 0.44)));
  // Above the panel the scene shows through: sky at the top.
  const auto* top = fast.pixel(320, 5);
  EXPECT_GT(top[2], top[0]);
}

TEST(Views, TheVehicleIsInTheCentreOfTheChaseAndFixedViews) {
  const calibration::CabDef cab = calibration::load_cab(calibration::default_cab_path());
  const terrain::Heightmap ground = flat_ground();
  for (const char* view : {"chase", "fixed"}) {
    PoseSignals sig;
    const auto dir = std::filesystem::path(testing::TempDir()) / (std::string("cabsim_view_") + view);
    FrameExportComponent exporter(sig.table, ground, cab, dir, 1, 320, 180, Vector3d(0.5, 0, 1), red_body_options(view));
    exporter.on_external_step(StepContext{0, 0.01, 0.01});
    // The vehicle moves on; the chase camera follows behind, the fixed one turns to keep it.
    sig.s[0].set(16.0);
    sig.s[1].set(2.0);
    sig.s[5].set(0.9);
    exporter.on_external_step(StepContext{1, 0.02, 0.01});
    const ChannelImage& img = exporter.renderer().images()[0];
    EXPECT_TRUE(std::filesystem::exists(exporter.frame_path(1, ""))) << view;  // one PNG a frame
    ASSERT_EQ(img.width, 640);
    const Centroid red = centroid(img, is_red);
    EXPECT_GT(red.count, 200) << view;
    EXPECT_NEAR(red.column, img.width / 2.0, 0.04 * img.width) << view;
    EXPECT_NEAR(red.row, img.height / 2.0, 0.06 * img.height) << view;
  }
}

TEST(Views, TheFreeCameraFollowsItsSignalsAndUnknownViewsAreRefused) {
  const calibration::CabDef cab = calibration::load_cab(calibration::default_cab_path());
  const terrain::Heightmap ground = flat_ground();
  PoseSignals sig;
  EXPECT_THROW(FrameExportComponent(sig.table, ground, cab, "", 1, 320, 180, Vector3d(0.5, 0, 1), red_body_options("free")),
               InputError);  // its signals are not declared
  EXPECT_THROW(FrameExportComponent(sig.table, ground, cab, "", 1, 320, 180, Vector3d(0.5, 0, 1), red_body_options("bird")),
               InputError);
  FrameExportComponent::declare_free_view_signals(sig.table);
  FrameExportComponent exporter(sig.table, ground, cab, std::filesystem::path(testing::TempDir()) / "cabsim_view_free", 1,
                                320, 180, Vector3d(0.5, 0, 1), red_body_options("free"));
  auto set = [&](const char* name, double v) { ASSERT_EQ(sig.table.try_set(sig.table.resolve(name), v), ""); };
  // 25 m behind the vehicle along its heading, looking down at its centre by 0.2 rad.
  set("view/free/x", 10.0 - 25.0 * std::cos(0.6));
  set("view/free/y", -5.0 - 25.0 * std::sin(0.6));
  set("view/free/z", 0.5 + 25.0 * std::tan(0.2));
  set("view/free/yaw", 0.6);
  set("view/free/pitch", -0.2);
  exporter.on_external_step(StepContext{0, 0.01, 0.01});
  const Centroid ahead = centroid(exporter.renderer().images()[0], is_red);
  EXPECT_NEAR(ahead.column, 320.0, 8.0);
  EXPECT_NEAR(ahead.row, 180.0, 12.0);  // its lit top shifts the red pixels' centroid up a little
  // Turned 0.2 rad to the left, level: the vehicle moves right in the image by f tan(0.2), and down.
  set("view/free/yaw", 0.8);
  set("view/free/pitch", 0.0);
  exporter.on_external_step(StepContext{1, 0.02, 0.01});
  const Centroid turned = centroid(exporter.renderer().images()[0], is_red);
  const double f_px = 180.0 / std::tan(45.0 * kPi / 360.0);
  EXPECT_NEAR(turned.column - 320.0, f_px * std::tan(0.2), 12.0);
  EXPECT_GT(turned.row, ahead.row + 20.0);  // looking level now: the vehicle below sinks in the image
}

TEST(Fog, FollowsWeatherVisibility) {
  const calibration::CabDef cab = calibration::load_cab(calibration::default_cab_path());
  const terrain::Heightmap ground = flat_ground();
  PoseSignals sig;
  Signal& visibility = sig.scene.visibility;
  visibility.set(3000.0);
  FrameExportOptions o = red_body_options("chase");
  o.body.visible = false;
  FrameExportComponent exporter(sig.table, ground, cab, std::filesystem::path(testing::TempDir()) / "cabsim_fog", 1, 320,
                                180, Vector3d(0.5, 0, 1), o);
  // The ground 60 m ahead of the chase camera (about 3 degrees below the horizon): grass at 3 km
  // visibility, the fog's colour (the sky's horizon colour) at 20 m.
  const double f_px = 180.0 / std::tan(45.0 * kPi / 360.0);
  // The camera is 9 m behind and 3 m above the CG (0.5 m up), looking down at it.
  const int row = 180 - static_cast<int>(f_px * std::tan(std::atan2(3.0, 9.0) - std::atan2(3.5, 69.0)));
  exporter.on_external_step(StepContext{0, 0.01, 0.01});
  const std::vector<std::uint8_t> clear(exporter.renderer().images()[0].pixel(320, row),
                                        exporter.renderer().images()[0].pixel(320, row) + 3);
  visibility.set(20.0);
  exporter.on_external_step(StepContext{1, 0.02, 0.01});
  const std::uint8_t* fog = exporter.renderer().images()[0].pixel(320, row);
  const SceneSettings scene;
  EXPECT_GT(clear[1], clear[0] + 15) << "grass";
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(fog[k], 255.0 * scene.sky_horizon[k], 4.0) << k;
}
