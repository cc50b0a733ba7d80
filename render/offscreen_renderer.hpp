#pragma once
// The offscreen image generator: one scene drawn through every screen's frustum of the cab
// (Kooima, calibration/cab.hpp) into one RGB image per screen, headless on EGL.
//
// The scene: a terrain mesh from a Heightmap (textured by a material colour image when given,
// else coloured by height), sun light, fog set by visibility, a sky dome, and a vehicle body box.
// In pattern mode the ground is a flat, world-fixed grid (1 m lines, 10 m bold, x axis red, y
// axis green) and the sky shows the horizon (yellow) and lines every 10 degrees of azimuth and
// elevation, so an engineer sees at once whether lines continue across the joints.
//
// Reads state only (a pose it is handed); never writes simulation state. No OSG in this header.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "calibration/cab.hpp"
#include "sim/terrain/heightmap.hpp"

namespace cabsim::render {

// World frame x east, y north, z up; vehicle ISO 8855 (x forward, y left, z up), origin at the CG.
// R = Rz(yaw) Ry(pitch) Rx(roll); yaw 0 faces east.
struct Pose {
  double x = 0, y = 0, z = 0, roll = 0, pitch = 0, yaw = 0;
};
Eigen::Isometry3d world_from_vehicle(const Pose& pose);

struct VehicleBody {
  bool visible = true;
  // Box in the vehicle frame: centre relative to the CG and full size (length, width, height).
  Eigen::Vector3d center = Eigen::Vector3d(0.0, 0.0, 0.0);
  Eigen::Vector3d size = Eigen::Vector3d(4.5, 2.0, 1.0);
  std::array<float, 3> color = {0.55f, 0.10f, 0.08f};
};

struct SceneSettings {
  double visibility_m = 3000.0;  // meteorological visibility (5 % contrast) for the fog
  std::array<float, 3> sun_direction = {0.35f, -0.45f, 0.82f};  // toward the sun, world frame
  std::array<float, 3> sky_zenith = {0.22f, 0.42f, 0.78f};
  std::array<float, 3> sky_horizon = {0.70f, 0.80f, 0.92f};
  int max_terrain_grid = 513;    // the mesh takes every k-th height so that a side has at most this many
};

struct ChannelImage {
  std::string name;
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // top row first, width*height*3
  const std::uint8_t* pixel(int column, int row) const { return &rgb[(static_cast<std::size_t>(row) * width + column) * 3]; }
};

class OffscreenRenderer {
public:
  // Creates the EGL context and one offscreen channel per screen; throws RuntimeFailure when no
  // GL context can be had.
  OffscreenRenderer(const calibration::CabDef& cab, int width, int height, const SceneSettings& settings = {});
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // The terrain mesh; `colors` (top row north, stretched over the heightmap's extent) or null.
  void set_terrain(const terrain::Heightmap& heightmap, const terrain::RgbImage* colors = nullptr);
  // Pattern mode: flat grid ground at height ground_z instead of the terrain, sky lines.
  void set_pattern(bool on, double ground_z = 0.0);
  void set_vehicle_body(const VehicleBody& body);

  // Draws one frame for the cab placed in the world by world_from_cab (cab frame as in
  // cab.toml), the vehicle body posed by world_from_vehicle_body; fills images().
  void render(const Eigen::Isometry3d& world_from_cab, const Eigen::Isometry3d& world_from_vehicle_body);
  // The usual case: the cab rigid in the vehicle, the cab's eye at eye_offset (vehicle frame,
  // from the CG).
  void render_vehicle(const Pose& pose, const Eigen::Vector3d& eye_offset);

  const std::vector<ChannelImage>& images() const;
  const std::vector<calibration::ScreenFrustum>& frusta() const;
  // Four channels side by side, in the cab file's order.
  ChannelImage mosaic() const;
  std::string gl_renderer() const;  // GL_RENDERER, GL_VERSION and EGL platform, after a frame
  std::size_t terrain_triangles() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

void write_png(const std::filesystem::path& file, const ChannelImage& image);

}  // namespace cabsim::render
