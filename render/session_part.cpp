#include "render/session_part.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "calibration/cab.hpp"
#include "render/frame_export.hpp"
#include "render/live_display.hpp"
#include "render/session_scene.hpp"
#include "sim/core/config.hpp"
#include "sim/core/error.hpp"
#include "sim/core/paths.hpp"
#include "sim/session/scenario.hpp"
#include "sim/session/session.hpp"
#include "sim/vehicle/axle_tyres.hpp"
#include "sim/vehicle/vehicle.hpp"
#include "sim/vehicle/wheel_layout.hpp"

namespace cabsim::render {

namespace {
// Rendered outputs besides --frames (render/frame_export.hpp), the same for run and replay.
struct ViewOutputs {
  std::string video;
  double video_fps = 25.0;
  std::string view = "driver";  // driver | chase | fixed | free | a screen's name
  bool hud = false;
  std::string display = "auto";  // the live display: auto | window | windows | offscreen | none
  double display_fps = 60.0;
  std::string display_view = "driver";  // driver | chase | fixed | free
  std::vector<int> display_size = {480, 270};  // a live channel's pixels (a view's: twice each)
};

void add_view_options(CLI::App* cmd, ViewOutputs& v) {
  cmd->add_option("--video", v.video, "Encode the rendered channels side by side into this .mp4 or .mkv (H.264)");
  cmd->add_option("--video-fps", v.video_fps, "Video frames per second of simulation time (a whole number of external steps)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--view", v.view, "View for --frames/--video: driver, chase, fixed, free (signals view/free/*) or a screen's name")
      ->capture_default_str();
  cmd->add_flag("--hud", v.hud, "Instruments overlay on the driver's channels (always shown in the other views)");
  cmd->add_option("--display", v.display,
                  "Live display of the channels: window (one, the channels side by side), windows (one per screen, placed "
                  "by calibration/cab.toml), offscreen (EGL), none; auto: window when there is a display and the session "
                  "runs in real time")
      ->capture_default_str()->check(CLI::IsMember({"auto", "window", "windows", "offscreen", "none"}));
  cmd->add_option("--display-fps", v.display_fps, "Live display frames per second at most")->capture_default_str()->check(CLI::Range(1.0, 1000.0));
  cmd->add_option("--display-size", v.display_size,
                  "Live display: each channel's width and height in pixels (an instructor's view is twice each); a "
                  "screen's `window` key in cab.toml sets its own")
      ->expected(2)->delimiter('x')->capture_default_str()->check(CLI::Range(16, 4096));
  cmd->add_option("--display-view", v.display_view,
                  "What the live display shows: the driver's channels, or an instructor's view (chase, fixed, free: flown by view/free/*)")
      ->capture_default_str()->check(CLI::IsMember({"driver", "chase", "fixed", "free"}));
}

void remote_scene(session::Session& s, const RemoteVehicles*& remote, render::VehicleModelSource& models) {
  remote = &s.manager().remote_vehicles();
  models = vehicle_model_of;
}
// The live display (render/live_display.hpp) on its own render thread; --display auto: one window
// when there is an X display and the session is paced in real time. Closing a window ends the
// session.
void add_live_display(session::Session& s, const ViewOutputs& views, bool realtime, bool headless, bool display) {
  std::string target = views.display;
  if (target == "auto") target = realtime && !headless && display ? "window" : "none";
  if (target == "none") return;
  LiveDisplayOptions o;
  parse_display_target(target, o.target);
  o.fps = views.display_fps;
  o.hud = views.hud;
  o.channel_width = views.display_size.at(0);
  o.channel_height = views.display_size.at(1);
  o.view_width = 2 * o.channel_width;
  o.view_height = 2 * o.channel_height;
  parse_view_kind(views.display_view, o.view);
  if (o.view == ViewKind::free) FrameExportComponent::declare_free_view_signals(s.signals());
  o.objects = render_objects(s);
  vehicle_scene(s, o.wheels, o.body);
  remote_scene(s, o.remote_vehicles, o.vehicle_models);
  o.deformation = s.terrain().deformation();  // its edited tiles go to the render thread by value
  o.material_colors = material_colours(s);
  o.external_step_s = s.manager().clock().external_step_s();
  o.on_close = [&s] { s.request_stop("display window closed"); };
  const auto& head = s.vehicle().def().chassis.driver_head_m;
  s.manager().add_component<LiveDisplayComponent>(s.signals(), s.terrain().heightmap(),
                                                           calibration::load_cab(resolve_content_path("calibration/cab.toml")),
                                                           Eigen::Vector3d(head[0], head[1], head[2]), o);
  std::cout << "cabsim: live display: " << target << (target == "offscreen" ? "\n" : " (closing a window ends the session)\n");
}

void add_frames(session::Session& s, const std::string& dir, int every, const ViewOutputs& views) {
  if (dir.empty() && views.video.empty()) return;
  const calibration::CabDef cab = calibration::load_cab(resolve_content_path("calibration/cab.toml"));
  const auto& head = s.vehicle().def().chassis.driver_head_m;
  FrameExportOptions options;
  if (!views.video.empty()) {
    // Frames at exact multiples of the external step, so the video's clock is the simulation's.
    const double step = s.manager().clock().external_step_s(), steps = 1.0 / (views.video_fps * step);
    if (std::abs(steps - std::round(steps)) > 1e-6 || std::round(steps) < 1)
      throw InputError((std::ostringstream() << "--video-fps " << views.video_fps << ": a frame must last a whole number of external steps ("
                        << step << " s); allowed " << 1.0 / step << " / N, e.g. " << 1.0 / (4 * step)).str());
    options.video_file = views.video;
    options.video_every = static_cast<int>(std::round(steps));
    options.external_step_s = step;
  }
  options.view = views.view;
  options.hud = views.hud;
  // The ruts and the scenario's objects drawn (render/ reads them; it does not link the session).
  options.deformation = s.terrain().deformation();
  const std::optional<terrain::RgbImage> colours = material_colours(s);  // copied into the renderer's texture
  options.material_colors = colours ? &*colours : nullptr;
  options.objects = render_objects(s);
  vehicle_scene(s, options.wheels, options.body);
  remote_scene(s, options.remote_vehicles, options.vehicle_models);
  if (views.view == "free") FrameExportComponent::declare_free_view_signals(s.signals());
  s.manager().add_component<FrameExportComponent>(s.signals(), s.terrain().heightmap(), cab, dir, every, 640,
                                                          360, Eigen::Vector3d(head[0], head[1], head[2]), options);
}

std::vector<std::string> screen_names() {
  std::vector<std::string> screens;
  for (const auto& sc : calibration::load_cab(resolve_content_path("calibration/cab.toml")).screens) screens.push_back(sc.name);
  return screens;
}

class RenderPart final : public session::SessionPart {
public:
  void add_options(CLI::App& run, CLI::App& replay) override {
    for (CLI::App* cmd : {&run, &replay}) {
      cmd->add_option("--frames", frames_, "Write rendered frames to this folder");
      cmd->add_option("--frame-every", frame_every_, "Write every Nth external step's frame")->check(CLI::PositiveNumber);
      add_view_options(cmd, views_);
    }
  }

  void prepare(session::SessionOptions&, const session::SessionRequest& request) override {
    if (!request.replay() && !request.headless && !request.display && views_.display == "auto")
      std::cout << "cabsim: no display: running headless\n";
  }

  // The frames the console shows as the windows' thumbnails.
  void attach(session::Session& s, const session::SessionRequest& request, session::SessionOffers& offers) override {
    add_frames(s, frames_, frame_every_, views_);
    add_live_display(s, views_, request.realtime, request.headless, request.display);
    if (!frames_.empty()) offers.frames = session::FrameFolder{frames_, screen_names(), frame_every_};
  }

private:
  std::string frames_;
  int frame_every_ = 1;
  ViewOutputs views_;
};
}  // namespace

std::unique_ptr<session::SessionPart> make_session_part() { return std::make_unique<RenderPart>(); }

}  // namespace cabsim::render
