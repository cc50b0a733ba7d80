#pragma once
// The channel renderer, the image generator: one scene drawn through every screen's frustum of
// the cab (Kooima, calibration/cab.hpp), a channel per screen, into one RGB image each (headless
// on EGL) or into the live display's windows; or through one ordinary camera (CameraView).
// Its parts: channel_context.cpp (GL context, cameras, a frame), scene_geometry.* (the geometry
// builders), hud.* (the instruments), this class (what the scene shows).
//
// The scene: a terrain mesh from a Heightmap (textured by a material colour image when given,
// else coloured by height), sun light, fog set by visibility, a sky dome, a vehicle body box and its
// wheels (wheel_meshes.hpp: spun, steered and moved by the suspension), and the vehicles the
// session does not simulate (the classroom's other cabs), each with its own kind's body and wheels.
// In pattern mode the ground is a flat, world-fixed grid (1 m lines, 10 m bold, x axis red, y
// axis green) and the sky shows the horizon (yellow) and lines every 10 degrees of azimuth and
// elevation, so an engineer sees at once whether lines continue across the joints.
//
// Reads state only (a pose it is handed); never writes simulation state. No OSG in this header.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "calibration/cab.hpp"
#include "render/wheel_meshes.hpp"
#include "sim/terrain/deformation.hpp"
#include "sim/terrain/heightmap.hpp"

namespace cabsim::render {

// World frame x east, y north, z up; vehicle ISO 8855 (x forward, y left, z up), origin at the CG.
// R = Rz(yaw) Ry(pitch) Rx(roll); yaw 0 faces east.
struct Pose {
  double x = 0, y = 0, z = 0, roll = 0, pitch = 0, yaw = 0;
};
Eigen::Isometry3d world_from_vehicle(const Pose& pose);
// The sun's direction (unit, toward it; x east, y north, z up) at local solar time `hours` for a
// latitude and solar declination (degrees): hour angle 15 degrees an hour from noon, the usual
// spherical-astronomy formulas (no equation of time, no refraction).
Eigen::Vector3d sun_direction(double hours, double latitude_deg, double declination_deg);

struct VehicleBody {
  bool visible = true;
  // Box in the vehicle frame: centre relative to the CG and full size (length, width, height).
  Eigen::Vector3d center = Eigen::Vector3d(0.0, 0.0, 0.0);
  Eigen::Vector3d size = Eigen::Vector3d(4.5, 2.0, 1.0);
  std::array<float, 3> color = {0.55f, 0.10f, 0.08f};
};

// A scenario object (sim/session/scenario.hpp ObjectDef, handed over as plain values so that
// render/ does not depend on the session). Posed at its body's origin, its centre of mass as the
// session publishes object/N/{x,y,z,yaw,pitch,roll}: a box's, barrier's, barrel's and post's
// centre; a cone's axis a quarter of its height above its base.
struct SceneObject {
  enum class Shape : std::uint8_t { cone, barrel, barrier, post, box };
  Shape shape = Shape::cone;
  // box, barrier: length, width, height; cone, barrel, post: diameter along x and y, height
  // (a cone's base is round, of the smaller diameter, as its collision shape).
  Eigen::Vector3d size_m = Eigen::Vector3d(0.3, 0.3, 0.5);
};
struct ObjectPose {
  Pose pose;
  bool visible = true;  // false: out of the world (object/N/enabled = 0)
};

// How a kind of vehicle looks: its body box and its wheels (as the own vehicle's are drawn).
struct VehicleModel {
  VehicleBody body;
  std::vector<WheelDef> wheels;
};
// The model of a vehicle kind this installation does not have: a plain box (the classroom's
// default collision box: 4.6 x 2.1 x 1.2 m, its centre 0.4 m above the CG), no wheels.
VehicleModel unknown_vehicle_model();

// A vehicle in the world that the session does not simulate (sim/core/remote_vehicles.hpp), as
// drawn this frame: its kind's model, its pose (CG, as the own vehicle's) and its wheels' poses.
struct RemotePose {
  std::size_t kind = 0;  // index into the models handed with it
  Pose pose;
  bool gone = true;      // not drawn: out of the world (no sample yet, or removed), or a pose not finite
  bool stale = false;    // no sample for a while, held where it was: its body drawn grey
  std::vector<WheelPose> wheels;  // one per wheel of its model, in the model's order
};

struct SceneSettings {
  double visibility_m = 3000.0;  // meteorological visibility (5 % contrast) for the fog
  std::array<float, 3> sun_direction = {0.35f, -0.45f, 0.82f};  // toward the sun, world frame
  std::array<float, 3> sky_zenith = {0.22f, 0.42f, 0.78f};
  std::array<float, 3> sky_horizon = {0.70f, 0.80f, 0.92f};
  // Terrain mesh. A (2^n+1)^2 heightmap is drawn from the ROAM mesh (roam_terrain.hpp), refined
  // for the eye and every channel's frustum to an angular error of terrain_error_px pixels (of the
  // finest channel) within roam_max_triangles; any other map as a grid of every k-th height, so
  // that a side has at most max_terrain_grid samples.
  // Where the sun is for set_time_of_day(): a mid latitude at the equinox (declination 0).
  double latitude_deg = 48.0;
  double solar_declination_deg = 0.0;
  bool use_roam = true;
  double terrain_error_px = 1.5;
  std::size_t roam_max_triangles = 20000;
  int max_terrain_grid = 513;
};

// One ordinary camera instead of the cab's channels (chase, fixed and free views): a symmetric
// perspective of this size and vertical field of view; camera frame x forward, y left, z up.
struct CameraView {
  std::string name = "view";
  int width = 1280, height = 720;
  double vertical_fov_deg = 45.0;
  double near_m = 0.3, far_m = 5000.0;
};

// What the instrument overlay shows (signals vehicle/speed, engine/rpm, driveline/gear and the
// $CABOUT lamp bits of CONTRACT: 0 indicator left, 1 right, 2 handbrake, 3 ABS, 4 low oil
// pressure, 5 engine fault, 6 motion engaged).
struct Instruments {
  double speed_mps = 0.0;
  double rpm = 0.0;
  int gear = 0;  // -1 reverse, 0 neutral, 1.. forward
  unsigned lamps = 0;  // lit now: the indicators as the vehicle's flasher relay lights them
};
struct HudSettings {
  double speed_max_kmh = 160.0;
  double rpm_max = 5000.0;
};

struct ChannelImage {
  std::string name;
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // top row first, width*height*3
  const std::uint8_t* pixel(int column, int row) const { return &rgb[(static_cast<std::size_t>(row) * width + column) * 3]; }
};

struct WindowTargets;  // render/window_targets.hpp (OSG types): on-screen windows

class ChannelRenderer {
public:
  // Creates the EGL context and one offscreen channel per screen; throws RuntimeFailure when no
  // GL context can be had. With `windows` (the live display's, made on this thread; they outlive
  // the renderer) channel i is drawn into viewport i of those windows instead, at that viewport's
  // size, and is not read back: images() stay black.
  ChannelRenderer(const calibration::CabDef& cab, int width, int height, const SceneSettings& settings = {},
                    const WindowTargets* windows = nullptr);
  // One camera (CameraView); render with render_camera().
  // With `windows` (one viewport, made on this thread) it draws there instead of an FBO.
  explicit ChannelRenderer(const CameraView& view, const SceneSettings& settings = {},
                             const WindowTargets* windows = nullptr);
  ~ChannelRenderer();
  ChannelRenderer(const ChannelRenderer&) = delete;
  ChannelRenderer& operator=(const ChannelRenderer&) = delete;

  // The terrain mesh; `colors` (top row north, stretched over the heightmap's extent) or null.
  void set_terrain(const terrain::Heightmap& heightmap, const terrain::RgbImage* colors = nullptr);
  // The rut layer over that terrain (null: none), read from every frame on (rut_patches.hpp):
  // near the eye the ground follows it, rut cells darkened. The layer is read, never written;
  // the caller keeps it alive and changes it only between frames (the simulation thread).
  void set_deformation(const terrain::DeformationLayer* layer);
  // Pattern mode: flat grid ground at height ground_z instead of the terrain, sky lines.
  void set_pattern(bool on, double ground_z = 0.0);
  void set_vehicle_body(const VehicleBody& body);
  // The scenario's objects (replacing any before), drawn once posed; then their poses for the
  // next frames, one per object in the same order (InputError on a count that differs).
  void set_objects(const std::vector<SceneObject>& objects);
  void set_object_poses(const std::vector<ObjectPose>& poses);
  // The vehicle's wheels (wheel_meshes.hpp; replacing any before; none by default), drawn with
  // the body at static ride until posed; then their poses, one per wheel in the same order
  // (InputError on a count that differs or a bad definition).
  void set_wheels(const std::vector<WheelDef>& wheels);
  void set_wheel_poses(const std::vector<WheelPose>& poses);
  // The remote vehicles for the next frames: `models` the kinds (only ever appended to: a kind
  // is built into the scene once, when a vehicle of it is first drawn), `remotes` every remote
  // vehicle in order of appearance (one is added to the scene when the list first holds it).
  // A kind index out of range or a wheel count that differs from its model's: InputError.
  void set_remote_vehicles(const std::vector<VehicleModel>& models, const std::vector<RemotePose>& remotes);
  std::size_t remote_vehicles_drawn() const;  // of the last set_remote_vehicles(): not gone

  // Draws one frame for the cab placed in the world by world_from_cab (cab frame as in
  // cab.toml), the vehicle body posed by world_from_vehicle_body; fills images().
  void render(const Eigen::Isometry3d& world_from_cab, const Eigen::Isometry3d& world_from_vehicle_body);
  // The usual case: the cab rigid in the vehicle, the cab's eye at eye_offset (vehicle frame,
  // from the CG).
  void render_vehicle(const Pose& pose, const Eigen::Vector3d& eye_offset);
  // The single camera placed by world_from_camera (x forward, y left, z up). Channel renderers
  // refuse it (InputError).
  void render_camera(const Eigen::Isometry3d& world_from_camera, const Eigen::Isometry3d& world_from_vehicle_body);

  // The instrument overlay: on the single camera, or on the cab channel whose heading is nearest
  // straight ahead (the first of equals). Values are shown from the next frame on.
  void set_hud(bool on, const HudSettings& settings = {});
  void set_instruments(const Instruments& instruments);
  // Meteorological visibility (m, the distance where contrast falls to 5 %) of the fog from the
  // next frame on; non-finite or below 1 m is taken as 1 m.
  void set_visibility(double visibility_m);
  // Local solar time (h, 0..24; taken modulo 24, non-finite: noon) from the next frame on: the
  // sun's direction by the latitude and declination of the scene settings, the sunlight and
  // the sky's colours fading through twilight to night (the headlights are not drawn). Until
  // called, the scene settings' fixed sun and sky.
  void set_time_of_day(double hours);
  // Index of the channel the overlay is drawn on.
  std::size_t hud_channel() const;

  const std::vector<ChannelImage>& images() const;
  const std::vector<calibration::ScreenFrustum>& frusta() const;
  // Four channels side by side, in the cab file's order.
  ChannelImage mosaic() const;
  std::string gl_renderer() const;  // GL_RENDERER, GL_VERSION and EGL platform, after a frame
  std::size_t terrain_triangles() const;
  std::size_t rut_triangles() const;  // of the fine rut meshes now drawn
  bool terrain_from_roam() const;
  // Wall time of the last frame's parts (ms): terrain LOD and rut update, OSG frame (cull, draw and read
  // back of every channel), copy of the images.
  struct FrameTimes {
    double lod_ms = 0, frame_ms = 0, copy_ms = 0;
  };
  FrameTimes last_frame_times() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

void write_png(const std::filesystem::path& file, const ChannelImage& image);

}  // namespace cabsim::render
