#pragma once
// The live display: the cab's channels drawn on a render thread of their own, at display rate,
// from the simulation's latest snapshots, never waiting for the simulation and never making it
// wait (ARCHITECTURE.md, threads).
//
// Simulation thread: at each external step the component reads the scene (scene_state.hpp, by
// value) and publishes the step's snapshot together with the one before it through a lock-free
// triple buffer (sim/core/mailbox.hpp): a copy into a slot and one atomic exchange, nothing that
// can wait for the render thread. Render thread: owns its GL context and the whole scene graph;
// each frame it takes the newest pair if one came and draws the state one external step behind
// the newest snapshot (render time = newest time - step + the wall time since it was published,
// at most a step), interpolated between the pair (scene_state.hpp interpolate()), so the picture
// moves smoothly at any display rate however the 10 ms steps fall between frames. Publishing the
// pair rather than single snapshots means the render thread always has the two consecutive
// snapshots to interpolate between even when it draws less often than the simulation steps.
//
// Targets: (the instructor's views: one window of that view; the rest is about the driver's)
// one window with the channels side by side as viewports, one borderless window per
// screen placed where calibration/cab.toml's optional `display` and `window` keys say (the X
// display and screen, and x, y, width, height in pixels), both through osgViewer's X11
// GraphicsWindow (GLX); or offscreen on EGL (no display: the same scene and frusta, read back into
// images, e.g. for a thumbnail or a test). Closing a window ends the session (on_close, called on
// the simulation thread at the next step). Keyboard input stays with cab_io: the windows take
// none.
//
// The render thread runs at a lower priority (nice, Linux per-thread), so that on a machine with
// fewer cores than busy threads (Mesa's llvmpipe spreads a frame over every core) the simulation
// thread still gets the CPU when its tick is due.
//
// Ruts: the simulation writes the rut layer, so the render thread never reads it. Each snapshot
// carries, by value, the layer's tiles edited after the edit stamp the render thread last
// applied (DeformationLayer::tiles_edited_after); the render thread apply()s them to a mirror
// layer of its own, which its renderer draws as the frame export draws the real one. A snapshot
// the render thread skips loses nothing: the next one it takes holds every tile edited since.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "calibration/cab.hpp"
#include "render/channel_renderer.hpp"
#include "render/scene_state.hpp"
#include "sim/core/game_manager.hpp"
#include "sim/core/mailbox.hpp"
#include "sim/core/signals.hpp"
#include "sim/terrain/deformation.hpp"
#include "sim/terrain/heightmap.hpp"

namespace cabsim::render {

enum class DisplayTarget { window, windows, offscreen };
// "window" | "windows" | "offscreen"; false for anything else.
bool parse_display_target(const std::string& text, DisplayTarget& out);

// What the render thread hands the on_frame callback after each frame (on the render thread).
struct LiveFrame {
  std::int64_t index = 0;             // frames drawn before this one
  double render_time_s = 0.0;         // simulation time drawn
  double newest_snapshot_s = 0.0;     // simulation time of the newest snapshot it had
  const ChannelRenderer* renderer = nullptr;  // images() filled for the offscreen target
};

struct LiveDisplayOptions {
  DisplayTarget target = DisplayTarget::window;
  std::string x_display;  // "" = $DISPLAY; a screen's own `display` key wins for its window
  // One window: each channel's viewport; windows without a `window` key; the offscreen channels.
  int channel_width = 480, channel_height = 270;
  double fps = 60.0;      // frames a second at most (a vsync'd window may draw fewer)
  bool vsync = true;
  int render_nice = 10;   // the render thread's niceness above the simulation thread's (0..19)
  bool hud = false;       // instruments on the channel nearest straight ahead (always in the other views)
  // What is shown: the driver's channels, or one of the instructor's views (chase, fixed, free:
  // views.hpp; the free one flown by view/free/*, declared by the caller) in one window (or
  // offscreen image) of view_width x view_height.
  ViewKind view = ViewKind::driver;
  ViewRig rig;
  int view_width = 960, view_height = 540;
  HudSettings hud_settings;
  VehicleBody body;
  std::vector<SceneObject> objects;  // posed from object/N/* as in the frame export
  std::vector<WheelDef> wheels;      // posed from wheel/N/* as in the frame export
  // The vehicles the session does not simulate, as in the frame export (read on the simulation thread).
  const RemoteVehicles* remote_vehicles = nullptr;
  VehicleModelSource vehicle_models;
  SceneSettings scene;
  std::optional<terrain::RgbImage> material_colors;  // copied for the render thread
  // The rut layer (Terrain::deformation()), or none: read on the simulation thread only, at the
  // external step; the render thread draws its mirror.
  const terrain::DeformationLayer* deformation = nullptr;
  double external_step_s = 0.01;
  std::function<void()> on_close;                    // simulation thread, once
  std::function<void(const LiveFrame&)> on_frame;    // render thread, after every frame
};

class LiveDisplayComponent : public cabsim::Component {
public:
  // Copies the heightmap (the render thread keeps its own), starts the render thread and waits
  // until it has its context and scene: throws what it threw (RuntimeFailure: no display, no GL;
  // InputError: bad sizes, a vehicle signal missing).
  LiveDisplayComponent(const SignalTable& signals, const terrain::Heightmap& heightmap, const calibration::CabDef& cab,
                       const Eigen::Vector3d& eye_offset, LiveDisplayOptions options);
  ~LiveDisplayComponent() override;  // stops and joins the render thread (its GL objects go with it)

  void on_external_step(const StepContext& ctx) override;
  void on_paused(const StepContext& ctx) override;

  std::int64_t snapshots_published() const { return published_; }
  std::int64_t frames_drawn() const { return frames_.load(std::memory_order_relaxed); }
  double mean_frame_ms() const;       // draw time of a frame on the render thread
  bool window_closed() const { return closed_.load(std::memory_order_acquire); }
  std::string gl_renderer() const;    // after the first frame

private:
  struct Snapshot {
    SceneState previous, latest;  // two consecutive external steps
    std::chrono::steady_clock::time_point published;
    std::vector<terrain::DeformationLayer::TileCopy> rut_tiles;  // edited after rut_since
    std::uint64_t rut_since = 0, rut_stamp = 0;                  // the layer's edit stamps
  };
  struct Scene;  // what the render thread builds and owns

  void publish(double time_s);
  void check_closed();
  void render_main(std::promise<void> ready);
  void render_frames(Scene& scene);
  void apply_ruts(Scene& scene, const Snapshot& snap);

  SceneStateReader reader_;
  LiveDisplayOptions options_;
  calibration::CabDef cab_;
  Eigen::Vector3d eye_offset_;
  std::unique_ptr<terrain::Heightmap> heightmap_;  // the render thread's copy
  std::optional<terrain::DeformationSettings> rut_settings_;  // the mirror's (copied here)
  std::int64_t rut_updates_ = 0;                   // render thread's own
  Snapshot outgoing_;                              // simulation thread's own
  bool have_state_ = false;
  std::int64_t published_ = 0;
  bool close_reported_ = false;
  LatestMailbox<Snapshot> mailbox_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> closed_{false};
  std::atomic<std::int64_t> frames_{0};
  std::atomic<std::int64_t> frame_ns_total_{0};
  std::atomic<std::uint64_t> ruts_applied_{0};  // the render thread's mirror holds edits up to this stamp
  mutable std::mutex text_mutex_;  // gl_renderer_ only: set once by the render thread
  std::string gl_renderer_;
  std::thread thread_;
};

}  // namespace cabsim::render
