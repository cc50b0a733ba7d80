// Headless rendering through EGL (Mesa llvmpipe here): what the pixels must show.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "calibration/cab.hpp"
#include "render/frame_export.hpp"
#include "render/channel_renderer.hpp"
#include "sim/core/error.hpp"
#include "sim/core/signals.hpp"
#include "tests/render/render_fixtures.hpp"

using namespace cabsim;
using namespace cabsim::render;
using Eigen::Vector3d;

namespace {
constexpr double kPi = 3.14159265358979323846;

// Flat ground, 400 m square centred on the origin, at z = 0: 257 x 257 samples (drawn from the
// ROAM mesh), or 201 x 201 (not 2^n + 1: drawn as a grid).
terrain::Heightmap flat_roam_ground() { return fixtures::flat_ground(257); }
using fixtures::flat_ground;

// Distance from point p to the segment through c with unit direction u, half length h.
double segment_distance(double px, double py, double cx, double cy, double ux, double uy, double h) {
  const double s = std::clamp((px - cx) * ux + (py - cy) * uy, -h, h);
  return std::hypot(px - cx - s * ux, py - cy - s * uy);
}

struct Stripe {
  double cx, cy, ux, uy, half_length, half_width;
};

// Grass, with white stripes painted on it; 0.25 m a pixel; top row north.
terrain::RgbImage painted_ground(const std::vector<Stripe>& stripes) {
  terrain::RgbImage img;
  img.width = img.height = 1600;
  img.rgb.resize(static_cast<std::size_t>(img.width) * img.height * 3);
  for (int r = 0; r < img.height; ++r)
    for (int c = 0; c < img.width; ++c) {
      const double x = -200.0 + (c + 0.5) * 0.25, y = 200.0 - (r + 0.5) * 0.25;
      bool white = false;
      for (const Stripe& s : stripes)
        white = white || segment_distance(x, y, s.cx, s.cy, s.ux, s.uy, s.half_length) < s.half_width;
      std::uint8_t* p = &img.rgb[(static_cast<std::size_t>(r) * img.width + c) * 3];
      p[0] = white ? 255 : 60;
      p[1] = white ? 255 : 120;
      p[2] = white ? 255 : 40;
    }
  return img;
}

// White paint, not the pale sky at the horizon: bright and grey.
bool is_white(const std::uint8_t* p) {
  const int lo = std::min({p[0], p[1], p[2]}), hi = std::max({p[0], p[1], p[2]});
  return lo > 170 && hi - lo < 25;
}
bool is_grass(const std::uint8_t* p) { return p[1] > p[0] + 15 && p[1] > p[2] + 15; }
bool is_sky(const std::uint8_t* p) { return p[2] > p[0] + 15 && p[2] >= p[1]; }
bool is_red(const std::uint8_t* p) { return p[0] > 80 && p[0] > 3 * p[1] && p[0] > 3 * p[2]; }

// The mean row of white pixels in a column, below row `from`; -1 when fewer than `min` found.
double white_row(const ChannelImage& img, int column, int min = 4) {
  double sum = 0;
  int n = 0;
  for (int r = 0; r < img.height; ++r)
    if (is_white(img.pixel(column, r))) {
      sum += r;
      ++n;
    }
  return n >= min ? sum / n : -1.0;
}

// Pixel of a cab-frame point in a channel (column, row from the top).
std::pair<int, int> pixel_of(const calibration::ScreenFrustum& f, const Vector3d& cab_point, int w, int h) {
  const Vector3d ndc = calibration::project_ndc(f, cab_point);
  return {static_cast<int>(std::floor((ndc.x() + 1) / 2 * w)), static_cast<int>(std::floor((1 - ndc.y()) / 2 * h))};
}

// The scene of the tests: the default cab in a vehicle at the origin facing east, the cab's eye
// 1.0 m above and 0.5 m ahead of the CG (CG 0.5 m above ground: eye at world (0.5, 0, 1.5)).
const Vector3d kEyeOffset(0.5, 0.0, 1.0);
const Pose kPose{0.0, 0.0, 0.5, 0.0, 0.0, 0.0};
// World point -> cab point for that pose (yaw 0: a translation by the eye's world position
// minus the cab file's eye).
Vector3d cab_of(const calibration::CabDef& cab, const Vector3d& world) {
  return world - (Vector3d(0.5, 0.0, 1.5) - cab.eye);
}

VehicleBody red_body() {
  VehicleBody b;
  b.center = Vector3d(0, 0, 0);
  b.size = Vector3d(6.0, 1.8, 0.8);  // top at world z 0.9, front at world x 3.0
  b.color = {0.9f, 0.05f, 0.05f};
  return b;
}
}  // namespace

TEST(Offscreen, SkyAboveGroundBelowObjectInItsChannelAndLinesContinueAcrossJoints) {
  const calibration::CabDef cab = calibration::load_cab(calibration::default_cab_path());
  const int W = 320, H = 180;
  // Stripe 1 crosses the front pair's joint (straight ahead) 8 m ahead of the eye, at a slant.
  // Stripe 2 crosses the left|front_left joint (azimuth of the shared edge seen from the eye) 8 m out.
  const double az = std::atan2(0.698 - cab.eye.y(), 0.6 - cab.eye.x());
  const double px = 0.5 + 8.0 * std::cos(az), py = 8.0 * std::sin(az);
  const double a2 = az + kPi / 2 + 0.25;
  const std::vector<Stripe> stripes = {{8.5, 0.0, 0.3 / std::hypot(0.3, 1.0), 1.0 / std::hypot(0.3, 1.0), 4.0, 0.75},
                                       {px, py, std::cos(a2), std::sin(a2), 4.0, 0.75}};
  const terrain::RgbImage paint = painted_ground(stripes);
  ChannelRenderer renderer(cab, W, H);
  renderer.set_terrain(flat_roam_ground(), &paint);
  EXPECT_TRUE(renderer.terrain_from_roam());
  renderer.set_vehicle_body(red_body());
  renderer.render_vehicle(kPose, kEyeOffset);
  std::cout << "renderer: " << renderer.gl_renderer() << "\n";
  const auto& images = renderer.images();
  const auto& frusta = renderer.frusta();
  ASSERT_EQ(images.size(), 4u);
  const std::filesystem::path out = std::filesystem::path(testing::TempDir()) / "cabsim_render_test";
  std::filesystem::create_directories(out);
  write_png(out / "mosaic.png", renderer.mosaic());

  for (std::size_t i = 0; i < 4; ++i) {
    const ChannelImage& img = images[i];
    // Sky: 10 degrees up toward the screen's centre; ground: 17 m out that way (5 degrees down).
    const auto& sc = cab.screens[i];
    Vector3d dir = sc.lower_left + 0.5 * (sc.lower_right - sc.lower_left) - cab.eye;
    dir.z() = 0.0;
    dir.normalize();
    const Vector3d eye_world(0.5, 0.0, 1.5);
    const auto sky = pixel_of(frusta[i], cab_of(cab, eye_world + 100.0 * dir + Vector3d(0, 0, 100.0 * std::tan(0.1745))), W, H);
    const auto ground = pixel_of(frusta[i], cab_of(cab, Vector3d(0.5, 0.0, 0.0) + 17.0 * dir), W, H);
    ASSERT_TRUE(sky.first >= 0 && sky.first < W && sky.second >= 0 && sky.second < H) << img.name;
    ASSERT_TRUE(ground.first >= 0 && ground.first < W && ground.second >= 0 && ground.second < H) << img.name;
    const auto* s = img.pixel(sky.first, sky.second);
    const auto* g = img.pixel(ground.first, ground.second);
    EXPECT_TRUE(is_sky(s)) << img.name << " sky pixel " << int(s[0]) << "," << int(s[1]) << "," << int(s[2]);
    EXPECT_TRUE(is_grass(g)) << img.name << " ground pixel " << int(g[0]) << "," << int(g[1]) << "," << int(g[2]);
    // The top row is sky everywhere (the eye is level), the bottom row never is.
    for (int c = 0; c < W; c += 16) {
      EXPECT_TRUE(is_sky(img.pixel(c, 0))) << img.name << " column " << c;
      EXPECT_FALSE(is_sky(img.pixel(c, H - 1))) << img.name << " column " << c;
    }
  }

  // The red body's top (world (2.7, 0.3, 0.9)) shows in front_left at its projected pixel, and
  // no side channel shows red.
  {
    const auto p = pixel_of(frusta[1], cab_of(cab, Vector3d(2.7, 0.3, 0.9)), W, H);
    ASSERT_TRUE(p.first >= 0 && p.first < W && p.second >= 0 && p.second < H);
    EXPECT_TRUE(is_red(images[1].pixel(p.first, p.second)));
    const auto q = pixel_of(frusta[2], cab_of(cab, Vector3d(2.7, -0.3, 0.9)), W, H);
    EXPECT_TRUE(is_red(images[2].pixel(q.first, q.second)));
    for (std::size_t side : {0u, 3u}) {
      int red = 0;
      for (int r = 0; r < H; ++r)
        for (int c = 0; c < W; ++c) red += is_red(images[side].pixel(c, r));
      EXPECT_EQ(red, 0) << images[side].name;
    }
  }

  // Continuity: stripe 1 in the last column of front_left and the first of front_right; it is
  // where the projection puts its centre line's point straight ahead.
  {
    const double a = white_row(images[1], W - 1), b = white_row(images[2], 0);
    ASSERT_GE(a, 0) << "stripe 1 not found in front_left";
    ASSERT_GE(b, 0) << "stripe 1 not found in front_right";
    EXPECT_NEAR(a, b, 2.0);
    const double x_ahead = 8.5 + 0.3 * 0.0;  // centre line at y = 0 (the eye's y)
    const auto expect = pixel_of(frusta[1], cab_of(cab, Vector3d(x_ahead, 0.0, 0.0)), W, H);
    EXPECT_NEAR(a, expect.second, 2.5);
    // The stripe is slanted: a few columns away from the joint it is on other rows.
    const double a_far = white_row(images[1], W - 60), b_far = white_row(images[2], 59);
    ASSERT_GE(a_far, 0);
    ASSERT_GE(b_far, 0);
    EXPECT_GT(std::abs(a_far - b_far), 3.0);
  }
  // Stripe 2 across the perpendicular joint: last column of `left`, first of `front_left`.
  {
    const double a = white_row(images[0], W - 1), b = white_row(images[1], 0);
    ASSERT_GE(a, 0) << "stripe 2 not found in left";
    ASSERT_GE(b, 0) << "stripe 2 not found in front_left";
    EXPECT_NEAR(a, b, 2.0);
  }
}

TEST(Offscreen, PatternDrawsTheHorizonAtEyeHeightInEveryChannel) {
  const calibration::CabDef cab = calibration::load_cab(calibration::default_cab_path());
  const int W = 320, H = 180;
  ChannelRenderer renderer(cab, W, H);
  renderer.set_pattern(true, 0.0);
  renderer.render(Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity());
  for (std::size_t i = 0; i < 4; ++i) {
    const ChannelImage& img = renderer.images()[i];
    const auto& f = renderer.frusta()[i];
    // A point at eye height far out along the screen's heading is on the horizon line.
    const double h = f.heading_deg * kPi / 180.0;
    const auto p = pixel_of(f, cab.eye + 1000.0 * Vector3d(std::cos(h), std::sin(h), 0.0), W, H);
    bool yellow = false;
    for (int r = std::max(0, p.second - 2); r <= std::min(H - 1, p.second + 2); ++r) {
      const auto* q = img.pixel(p.first, r);
      yellow = yellow || (q[0] > 180 && q[1] > 160 && q[2] < 110);
    }
    EXPECT_TRUE(yellow) << img.name;
  }
}

TEST(FrameExport, WritesOnePngPerChannelEveryNSteps) {
  fixtures::PoseSignals pose;
  SignalTable& signals = pose.table;
  std::vector<Signal>& s = pose.s;
  s[5].set(kPi / 2);  // facing north
  const calibration::CabDef cab = calibration::load_cab(calibration::default_cab_path());
  const std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / "cabsim_frames";
  std::filesystem::remove_all(dir);
  const terrain::Heightmap ground = flat_ground();
  FrameExportComponent exporter(signals, ground, cab, dir, 2, 160, 90, kEyeOffset);
  for (int i = 0; i < 5; ++i) exporter.on_external_step(StepContext{i, 0.01 * (i + 1), 0.01});
  EXPECT_EQ(exporter.frames_written(), 2);
  for (int frame = 0; frame < 2; ++frame)
    for (const auto& sc : cab.screens) {
      const auto p = exporter.frame_path(frame, sc.name);
      ASSERT_TRUE(std::filesystem::exists(p)) << p;
      const terrain::RgbImage back = terrain::load_rgb_png(p);
      EXPECT_EQ(back.width, 160);
      EXPECT_EQ(back.height, 90);
    }
  // The last frame on disk is what the renderer drew.
  const terrain::RgbImage back = terrain::load_rgb_png(exporter.frame_path(1, "front_left"));
  EXPECT_EQ(back.rgb, exporter.renderer().images()[1].rgb);
  EXPECT_FALSE(std::filesystem::exists(exporter.frame_path(2, "front_left")));
}

TEST(FrameExport, RefusesMissingSignalsAndBadSettings) {
  SignalTable signals;
  signals.add_real("vehicle/x", "m");
  const calibration::CabDef cab = calibration::load_cab(calibration::default_cab_path());
  const terrain::Heightmap ground = flat_ground();
  const auto dir = std::filesystem::path(testing::TempDir()) / "cabsim_frames_bad";
  EXPECT_THROW(FrameExportComponent(signals, ground, cab, dir, 1, 160, 90, kEyeOffset), InputError);
  for (const char* n : {"vehicle/y", "vehicle/z", "vehicle/roll", "vehicle/pitch", "vehicle/yaw"}) signals.add_real(n, "m");
  EXPECT_THROW(FrameExportComponent(signals, ground, cab, dir, 0, 160, 90, kEyeOffset), InputError);
  EXPECT_THROW(FrameExportComponent(signals, ground, cab, dir, 1, 4, 90, kEyeOffset), InputError);
}

namespace {
// Mean absolute difference between horizontally adjacent pixels (0..255, over R, G and B) in
// rows [r0, r1) of a channel, relative to the region's mean brightness: the ground's local
// contrast, which only its detail gives a flat, evenly coloured ground.
double local_contrast(const ChannelImage& img, int r0, int r1) {
  double diff = 0, level = 0;
  int n = 0;
  for (int r = std::max(0, r0); r < std::min(img.height, r1); ++r)
    for (int c = 0; c + 1 < img.width; ++c) {
      for (int k = 0; k < 3; ++k) {
        diff += std::abs(img.pixel(c + 1, r)[k] - img.pixel(c, r)[k]);
        level += img.pixel(c, r)[k];
      }
      ++n;
    }
  return n > 0 && level > 0 ? diff / level : 0.0;
}

terrain::RgbImage one_colour(std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  terrain::RgbImage img;
  img.width = img.height = 64;
  for (int i = 0; i < 64 * 64; ++i) img.rgb.insert(img.rgb.end(), {r, g, b});
  return img;
}

// The front_left channel of the default cab over flat ground of one material colour; the row of
// the horizon in it is returned in `horizon_row`.
ChannelImage flat_material_view(const terrain::RgbImage& colour, int& horizon_row) {
  const calibration::CabDef cab = calibration::load_cab(calibration::default_cab_path());
  const int W = 320, H = 180;
  ChannelRenderer renderer(cab, W, H);
  renderer.set_terrain(flat_roam_ground(), &colour);
  VehicleBody none;
  none.visible = false;
  renderer.set_vehicle_body(none);
  renderer.render_vehicle(kPose, kEyeOffset);
  const auto& f = renderer.frusta()[1];
  const double h = f.heading_deg * kPi / 180.0;
  horizon_row = pixel_of(f, cab.eye + 1000.0 * Vector3d(std::cos(h), std::sin(h), 0.0), W, H).second;
  return renderer.images()[1];
}
}  // namespace

TEST(Offscreen, DetailShowsOnTheNearGroundFadesFarOffAndDependsOnTheMaterial) {
  int horizon = 0;
  const ChannelImage grass = flat_material_view(one_colour(60, 140, 50), horizon);
  const ChannelImage paint = flat_material_view(one_colour(250, 250, 250), horizon);
  const int H = grass.height;
  ASSERT_GT(horizon, 10);
  ASSERT_LT(horizon, H - 40);
  // Near: the bottom rows (the ground a few metres ahead); far: just below the horizon (the
  // ground 100 m and more away, past where the detail fades out).
  const double near = local_contrast(grass, H - 16, H), far = local_contrast(grass, horizon + 3, horizon + 9);
  const double near_paint = local_contrast(paint, H - 16, H);
  std::cout << "local contrast: grass near " << near << ", far " << far << "; paint near " << near_paint << "\n";
  // Without detail the flat, evenly lit ground of one colour has none (0 with DETAIL compiled out).
  EXPECT_GT(near, 0.006);
  EXPECT_LT(far, 0.25 * near);
  // Bright paint has only a faint grain; grass its blades and tufts.
  EXPECT_LT(near_paint, 0.5 * near);
  EXPECT_GT(near_paint, 0.0);
  // Still the material's colour on average: grass stays green, paint white.
  EXPECT_TRUE(is_grass(grass.pixel(grass.width / 2, H - 8)));
  EXPECT_TRUE(is_white(paint.pixel(paint.width / 2, H - 8)));
}
