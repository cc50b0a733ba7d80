// Scenario objects drawn: posed from their signals, hidden when disabled; time of day.
#include <gtest/gtest.h>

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
terrain::Heightmap flat_roam_ground() { return fixtures::flat_ground(257); }  // drawn from the ROAM mesh
// The vehicle at the origin facing east, the cab's eye 1 m above and 0.5 m ahead of the CG
// (CG 0.5 m up: eye at world (0.5, 0, 1.5)); the cab frame is the world moved by that.
const Vector3d kEyeOffset(0.5, 0.0, 1.0);
const Pose kPose{0.0, 0.0, 0.5, 0.0, 0.0, 0.0};
Vector3d cab_of(const calibration::CabDef& cab, const Vector3d& world) { return world - (Vector3d(0.5, 0.0, 1.5) - cab.eye); }

// Orange in light or shade: red well above green, green above blue (not red, not grass, not sky).
bool is_orange(const std::uint8_t* p) { return p[0] > 70 && p[0] > p[1] + 30 && p[1] > p[2] + 10; }

// Orange pixels inside a box around (column, row), and in the whole image.
std::pair<int, int> orange_count(const ChannelImage& img, int column, int row, int half) {
  int inside = 0, all = 0;
  for (int r = 0; r < img.height; ++r)
    for (int c = 0; c < img.width; ++c) {
      if (!is_orange(img.pixel(c, r))) continue;
      ++all;
      inside += std::abs(c - column) <= half && std::abs(r - row) <= half;
    }
  return {inside, all};
}

double mean_brightness(const ChannelImage& img) {
  double sum = 0;
  for (std::uint8_t v : img.rgb) sum += v;
  return sum / static_cast<double>(img.rgb.size());
}
}  // namespace

TEST(SceneObjects, ConeAheadIsOrangeInItsChannelAndGoneWhenDisabled) {
  const calibration::CabDef cab = calibration::load_cab(calibration::default_cab_path());
  const int W = 320, H = 180;
  ChannelRenderer renderer(cab, W, H);
  renderer.set_terrain(flat_roam_ground());
  VehicleBody hidden;
  hidden.visible = false;
  renderer.set_vehicle_body(hidden);
  // A 0.7 m cone standing on the ground 8 m ahead, 1 m left: its origin (centre of mass) a
  // quarter of its height up.
  SceneObject cone;
  cone.shape = SceneObject::Shape::cone;
  cone.size_m = Vector3d(0.4, 0.4, 0.7);
  renderer.set_objects({cone});
  const Vector3d at(8.5, 1.0, 0.25 * 0.7);
  renderer.set_object_poses({ObjectPose{Pose{at.x(), at.y(), at.z(), 0, 0, 0}, true}});
  renderer.render_vehicle(kPose, kEyeOffset);

  // The channel it projects into, and the pixel of a point a third of the way up the cone.
  const Vector3d probe = cab_of(cab, Vector3d(at.x(), at.y(), 0.25));
  int channel = -1, column = 0, row = 0;
  for (std::size_t i = 0; i < renderer.frusta().size(); ++i) {
    const Vector3d ndc = calibration::project_ndc(renderer.frusta()[i], probe);
    if (std::abs(ndc.x()) < 0.9 && std::abs(ndc.y()) < 0.9 && ndc.z() > -1 && ndc.z() < 1) {
      channel = static_cast<int>(i);
      column = static_cast<int>((ndc.x() + 1) / 2 * W);
      row = static_cast<int>((1 - ndc.y()) / 2 * H);
    }
  }
  ASSERT_GE(channel, 0);
  EXPECT_NE(renderer.frusta()[channel].name.find("front"), std::string::npos) << renderer.frusta()[channel].name;
  const auto [inside, all] = orange_count(renderer.images()[channel], column, row, 20);
  EXPECT_GT(inside, 20);
  EXPECT_EQ(inside, all);  // nowhere else in that channel
  for (std::size_t i = 0; i < renderer.images().size(); ++i)
    if (static_cast<int>(i) != channel) {
      EXPECT_EQ(orange_count(renderer.images()[i], 0, 0, 0).second, 0) << i;
    }
  const std::filesystem::path out = std::filesystem::path(testing::TempDir()) / "cabsim_render_test";
  std::filesystem::create_directories(out);
  write_png(out / "cone.png", renderer.mosaic());

  // Knocked over (pitched 90 degrees about y, lying on its side): still drawn, lower.
  renderer.set_object_poses({ObjectPose{Pose{at.x(), at.y(), 0.2, 0, M_PI / 2, 0}, true}});
  renderer.render_vehicle(kPose, kEyeOffset);
  EXPECT_GT(orange_count(renderer.images()[channel], 0, 0, 0).second, 20);

  renderer.set_object_poses({ObjectPose{Pose{at.x(), at.y(), at.z(), 0, 0, 0}, false}});
  renderer.render_vehicle(kPose, kEyeOffset);
  EXPECT_EQ(orange_count(renderer.images()[channel], 0, 0, 0).second, 0);
  EXPECT_THROW(renderer.set_object_poses({}), InputError);
}

TEST(TimeOfDay, NightIsMuchDarkerThanNoonAndDuskInBetween) {
  const calibration::CabDef cab = calibration::load_cab(calibration::default_cab_path());
  ChannelRenderer renderer(cab, 160, 90);
  renderer.set_terrain(flat_roam_ground());
  auto mean_of_frame = [&](double hours) {
    renderer.set_time_of_day(hours);
    renderer.render_vehicle(kPose, kEyeOffset);
    double sum = 0;
    for (const ChannelImage& img : renderer.images()) sum += mean_brightness(img);
    return sum / static_cast<double>(renderer.images().size());
  };
  const double noon = mean_of_frame(12.0), night = mean_of_frame(23.0), dusk = mean_of_frame(18.0);
  EXPECT_LT(night, 0.2 * noon) << "noon " << noon << ", 23 h " << night;
  EXPECT_LT(dusk, noon);
  EXPECT_GT(dusk, night);
  EXPECT_EQ(mean_of_frame(std::nan("")), noon);  // bad input: noon
  EXPECT_EQ(mean_of_frame(36.0), noon);          // modulo 24
}

TEST(TimeOfDay, SunRisesInTheEastCulminatesSouthAndSetsInTheWest) {
  // Equinox at 48 degrees north: up at 6 h in the east, at noon due south 42 degrees up.
  const Vector3d rise = sun_direction(6.0, 48.0, 0.0), noon = sun_direction(12.0, 48.0, 0.0), set = sun_direction(18.0, 48.0, 0.0);
  EXPECT_NEAR(rise.x(), 1.0, 1e-9);
  EXPECT_NEAR(rise.z(), 0.0, 1e-9);
  EXPECT_NEAR(set.x(), -1.0, 1e-9);
  EXPECT_NEAR(noon.x(), 0.0, 1e-9);
  EXPECT_LT(noon.y(), 0.0);
  EXPECT_NEAR(std::asin(noon.z()) * 180.0 / M_PI, 42.0, 1e-9);
  // Midsummer (declination 23.44): the noon sun 65.44 degrees up; at midnight still below.
  EXPECT_NEAR(std::asin(sun_direction(12.0, 48.0, 23.44).z()) * 180.0 / M_PI, 65.44, 1e-9);
  EXPECT_LT(sun_direction(0.0, 48.0, 23.44).z(), 0.0);
}

TEST(SceneObjects, FrameExportPosesThemFromTheirSignalsAndFollowsTheTimeOfDay) {
  fixtures::PoseSignals pose;
  SignalTable& signals = pose.table;
  const calibration::CabDef cab = calibration::load_cab(calibration::default_cab_path());
  const terrain::Heightmap ground = flat_roam_ground();
  FrameExportOptions options;
  options.view = "front_left";
  SceneObject cone;
  cone.size_m = Vector3d(0.4, 0.4, 0.7);
  options.objects = {cone};
  // The object's signals are required once objects are given.
  EXPECT_THROW(FrameExportComponent(signals, ground, cab, {}, 1, 160, 90, kEyeOffset, options), InputError);
  std::vector<Signal> o;
  for (const char* n : {"x", "y", "z", "yaw", "pitch", "roll", "enabled"}) o.push_back(signals.add_real(std::string("object/0/") + n, "m"));
  o[0].set(8.5);
  o[1].set(1.0);
  o[2].set(0.175);
  o[6].set(1.0);
  const std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / "cabsim_objects";
  std::filesystem::remove_all(dir);
  FrameExportComponent exporter(signals, ground, cab, dir, 1, 160, 90, kEyeOffset, options);
  const ChannelImage& img = exporter.renderer().images()[1];  // front_left
  exporter.on_external_step(StepContext{0, 0.01, 0.01});
  EXPECT_GT(orange_count(img, 0, 0, 0).second, 5);
  o[6].set(0.0);  // disabled: out of the world
  exporter.on_external_step(StepContext{1, 0.02, 0.01});
  EXPECT_EQ(orange_count(img, 0, 0, 0).second, 0);
  const double noon = mean_brightness(img);
  pose.scene.time_of_day.set(23.0);
  FrameExportComponent night(signals, ground, cab, {}, 1, 160, 90, kEyeOffset, options);
  night.on_external_step(StepContext{0, 0.01, 0.01});
  EXPECT_LT(mean_brightness(night.renderer().images()[1]), 0.2 * noon);
}
