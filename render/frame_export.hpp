#pragma once
// Frame export: every N external steps, the driver's view through every screen of the cab,
// one PNG per channel: DIR/frame_NNNNNN_<screen>.png, NNNNNN the export's frame number (0, 1,
// 2, ...; frame k is taken at external step (k+1)*N). Rendered offscreen on EGL.
// Video export: every M external steps the channels side by side, encoded into one file
// (video_writer.hpp) whose frame k is shown at the simulation time it was taken: the video keeps
// the simulation's time scale however slowly it renders. One renderer serves both.
//
// What is drawn is read by render/scene_state.hpp, as the live display reads it (the signals below).
// Views (views.hpp): "driver" (the cab's channels), one screen of the cab by its name, or "chase",
// "fixed", "free" (one 2x-channel-size camera with the instrument overlay). The overlay (HUD) on
// the driver's channels with `hud`. Instruments read vehicle/speed, engine/rpm, driveline/gear and
// the lamps as $CABOUT builds them (input/buttons, brakes/abs_active, engine/oil_pressure_low,
// engine/fault, motion/state; the indicators from lamp/indicator_left|right, flashing as the
// vehicle's flasher relay lights them); missing ones show 0. The free
// camera reads view/free/x, y, z, yaw, pitch (declare_free_view_signals(): writable settings the console and scripts move). The fog
// follows weather/visibility_m when the session has it (else the scene settings' visibility), the
// sun and sky weather/time_of_day_h (else the scene settings' fixed sun).
//
// Reads vehicle/x, vehicle/y, vehicle/z (world: x east, y north, z up) and vehicle/roll,
// vehicle/pitch, vehicle/yaw (ISO 8855 vehicle frame, R = Rz(yaw) Ry(pitch) Rx(roll), yaw from
// east) from the signal table; writes nothing back. The cab's eye is fixed in the vehicle frame
// at eye_offset from the CG; the cab file's own coordinates are moved so that its eye lands there.
#include <filesystem>
#include <memory>
#include <optional>

#include "calibration/cab.hpp"
#include "render/channel_renderer.hpp"
#include "render/scene_state.hpp"
#include "render/video_writer.hpp"
#include "render/views.hpp"
#include "sim/core/game_manager.hpp"
#include "sim/core/signals.hpp"
#include "sim/terrain/heightmap.hpp"

namespace cabsim::render {

struct FrameExportOptions {
  const terrain::RgbImage* material_colors = nullptr;  // colour over the heightmap, or none
  // The rut layer drawn over the heightmap (Terrain::deformation()), or none; read on the
  // simulation thread at the external step, where nothing presses it.
  const terrain::DeformationLayer* deformation = nullptr;
  // The scenario's objects, posed each frame from object/N/{x,y,z,yaw,pitch,roll} and shown while
  // object/N/enabled is 1 (N its index here; sim/session/scenario_objects.hpp).
  std::vector<SceneObject> objects;
  // The vehicle's wheels (wheel N is the vehicle's wheel N), posed each frame from
  // wheel/N/{steer,compression} and spun by wheel/N/omega integrated over every external step.
  std::vector<WheelDef> wheels;
  VehicleBody body;
  // The vehicles the session does not simulate (GameManager::remote_vehicles(), or none), each
  // drawn with its kind's model from `vehicle_models` (scene_state.hpp), posed from PREFIX/*.
  const RemoteVehicles* remote_vehicles = nullptr;
  VehicleModelSource vehicle_models;
  SceneSettings scene;
  bool mosaic = false;  // true: one DIR/frame_NNNNNN.png with the channels side by side instead
  // Video: `file` empty for none; a frame every `every` external steps of external_step_s.
  std::filesystem::path video_file;
  int video_every = 1;
  double external_step_s = 0.01;
  std::string view = "driver";  // driver | chase | fixed | free | a screen's name
  bool hud = false;              // overlay on the driver's channels (always on in the other views)
  HudSettings hud_settings;
  ViewRig rig;
};

class FrameExportComponent : public cabsim::Component {
public:
  // out_dir empty: no PNGs (a video only). Throws InputError when a vehicle signal is missing,
  // frame_every < 1 or the video settings are bad; RuntimeFailure when there is no GL context,
  // the directory cannot be made or the video cannot be opened.
  FrameExportComponent(const SignalTable& signals, const terrain::Heightmap& heightmap,
                       const calibration::CabDef& cab, std::filesystem::path out_dir, int frame_every, int width,
                       int height, const Eigen::Vector3d& eye_offset, const FrameExportOptions& options = {});
  ~FrameExportComponent() override;

  void on_external_step(const StepContext& ctx) override;
  // The free camera's pose as writable signals (metres, radians), placed 40 m up at the origin
  // looking east and down: call before building a component with view "free".
  static void declare_free_view_signals(SignalTable& signals);

  std::int64_t frames_written() const { return frames_; }
  std::int64_t video_frames_written() const { return video_ ? video_->frames_written() : 0; }
  // Flushes and closes the video (also done on destruction); throws what the encoder reports.
  void finish_video();
  const ChannelRenderer& renderer() const { return *renderer_; }
  // The path of channel `screen` of frame `frame` (mosaic: screen is ignored).
  std::filesystem::path frame_path(std::int64_t frame, const std::string& screen) const;

private:
  void open_video(const FrameExportOptions& o);
  const ChannelImage& exported_image();  // what the video and a one-image PNG show

  std::filesystem::path out_dir_;
  int frame_every_;
  bool mosaic_;
  SceneStateReader reader_;  // what is drawn: the signals it names (scene_state.hpp)
  SceneState state_;
  ViewKind view_ = ViewKind::driver;
  int screen_ = -1;  // a single screen of the cab, or -1
  std::optional<SceneDrawer> drawer_;
  ChannelImage mosaic_image_;
  std::unique_ptr<ChannelRenderer> renderer_;
  std::unique_ptr<VideoWriter> video_;
  int video_every_ = 1;
  Seconds video_period_;
  std::int64_t steps_ = 0;
  std::int64_t frames_ = 0;
};

}  // namespace cabsim::render
