#include "sim/app/session_commands.hpp"

#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <fstream>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "sim/core/error.hpp"
#include "sim/core/paths.hpp"
#include "sim/session/exercise.hpp"
#include "sim/session/exercise_report.hpp"
#include "sim/session/report_files.hpp"
#include "sim/session/recording.hpp"
#include "sim/session/scenario.hpp"
#include "sim/session/session.hpp"
#include "sim/terrain/surfaces.hpp"
#include "sim/vehicle/vehicle_def.hpp"
#ifdef CABSIM_WITH_MOTION
#include "motion/motion_component.hpp"
#include "motion/settings.hpp"
#include "motion/outsim_component.hpp"
#endif
#ifdef CABSIM_WITH_CAB_IO
#include "cab_io/cab_input_source.hpp"
#include "cab_io/cab_link.hpp"
#include "cab_io/cab_output_component.hpp"
#include "cab_io/controller_feedback.hpp"
#include "cab_io/controller_input_source.hpp"
#include "cab_io/input_calibration.hpp"
#include "cab_io/link_transport.hpp"
#endif
#ifdef CABSIM_WITH_RENDER
#include "calibration/cab.hpp"
#include "render/frame_export.hpp"
#include "render/live_display.hpp"
#endif
#ifdef CABSIM_WITH_CONSOLE
#include "sim/console/session_console.hpp"
#endif
#ifdef CABSIM_WITH_SOUND
#include "render/sound_component.hpp"
#include "render/sound_vehicle.hpp"
#endif

namespace cabsim::app {

namespace {
namespace fs = std::filesystem;

// Signals from the operating system reach the session through these flags only.
volatile std::sig_atomic_t g_stop = 0;
volatile std::sig_atomic_t g_reload = 0;
extern "C" void on_stop_signal(int) { g_stop = 1; }
extern "C" void on_reload_signal(int) { g_reload = 1; }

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

struct RunOptions {
  std::string scenario = "content/scenarios/default.toml";
  double duration_s = -1.0;
  bool fast = false;
  bool no_sound = false;
  bool headless = false;
  std::string inputs, log, record, summary, frames, audio_out, motion, cab_input, console_token;
  std::string controller;  // --controller: mapping file, "" = none
  std::string outsim;  // LFS OutSim for motion software: udp:HOST:PORT
  std::string console_bind = "127.0.0.1";
  std::string console_recordings;
  std::string exercise;
  int frame_every = 1;
  ViewOutputs views;
  int console_port = 0;
  int realtime_priority = 20;
};

bool has_display() {
  const char* d = std::getenv("DISPLAY");
  return d && *d;
}

// Fills in the output files the user did not name, so every session is logged and recorded.
void default_outputs(session::SessionOptions& o, const fs::path& scenario, bool need_record) {
  if (!o.log_csv.empty() && !o.summary_json.empty() && (!o.record_file.empty() || !need_record)) return;
  const fs::path dir = session::default_output_dir(scenario);
  fs::create_directories(dir);
  if (o.log_csv.empty()) o.log_csv = dir / "log.csv";
  if (o.summary_json.empty()) o.summary_json = dir / "summary.json";
  if (o.record_file.empty() && need_record) o.record_file = dir / "session.cbrec";
}

class ScopedSignalHandlers {
public:
  ScopedSignalHandlers() {
    g_stop = 0;
    g_reload = 0;
    std::signal(SIGINT, on_stop_signal);
    std::signal(SIGTERM, on_stop_signal);
    std::signal(SIGHUP, on_reload_signal);
  }
  ~ScopedSignalHandlers() {
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    std::signal(SIGHUP, SIG_DFL);
  }
};

void print_outputs(const nlohmann::json& summary, const session::SessionOptions& o) {
  std::cout << "cabsim: " << summary.value("steps", 0) << " steps, " << summary["sim_time_s"].get<double>() << " s simulated in "
            << summary["wall_time_s"].get<double>() << " s, " << summary["distance_m"].get<double>() << " m driven\n";
  if (!o.log_csv.empty()) std::cout << "cabsim: log      " << o.log_csv.string() << "\n";
  if (!o.summary_json.empty()) std::cout << "cabsim: summary  " << o.summary_json.string() << "\n";
  if (!o.record_file.empty()) std::cout << "cabsim: recording " << o.record_file.string() << "\n";
}

// Runs the loop while a watcher turns the process signals into session requests.
nlohmann::json run_with_signals(session::Session& s) {
  ScopedSignalHandlers handlers;
  std::atomic<bool> done{false};
  std::thread watcher([&] {
    while (!done.load()) {
      if (g_stop) s.request_stop();
      if (g_reload) {
        g_reload = 0;
        s.request_reload();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  nlohmann::json summary;
  try {
    summary = s.run();
  } catch (...) {
    done = true;
    watcher.join();
    throw;
  }
  done = true;
  watcher.join();
  return summary;
}

[[noreturn, maybe_unused]] void not_in_this_build(const std::string& option) {
  throw InputError(option + " is not available in this build of cabsim (its room was left out with CABSIM_SKIP_ROOMS)");
}

// What the application adds around a session: the rooms' components, in this order (the
// session's run order puts them after the physics and before the logger). Each piece is kept
// alive here for as long as the session runs.
struct SessionExtras {
#ifdef CABSIM_WITH_CAB_IO
  std::unique_ptr<cab::CabLink> cab_link;
  std::unique_ptr<cab::ControllerLink> controller;
#endif
};

// Motion: the platform geometry and washout tuning are read once here, recorded in the header
// and re-read on SIGHUP (applied smoothly by the component, recorded with the step), so a replay
// cues with the tuning the session used at each moment. `recorded` is a replay's header entry.
void add_motion(session::Session& s, const std::string& uri, bool enabled, const nlohmann::json* recorded = nullptr) {
  if (!enabled) return;
#ifdef CABSIM_WITH_MOTION
  const auto read_files = [] {
    return nlohmann::json{{"platform", session::document_json(read_toml_file(resolve_content_path("calibration/platform.toml")))},
                          {"washout", session::document_json(read_toml_file(resolve_content_path("calibration/washout.toml")))}};
  };
  const auto settings_of = [](const nlohmann::json& files) {
    return motion::read_motion_settings(session::document_from(files.at("platform")), session::document_from(files.at("washout")));
  };
  const nlohmann::json files = recorded && recorded->is_object() ? *recorded : read_files();
  auto& motion = s.manager().add_component<MotionComponent>(s.signals(), settings_of(files), uri.empty() ? nullptr : uri.c_str(),
                                                            s.manager().clock().external_step_s());
  s.annotate_recording("motion", files);
  s.add_reloadable(
      "motion tuning",
      [&motion, read_files, settings_of] {
        const nlohmann::json now = read_files();
        motion.reload(settings_of(now));
        return now;
      },
      [&motion, settings_of](const nlohmann::json& body) { motion.reload(settings_of(body)); });
#else
  (void)s;
  (void)uri;
  (void)recorded;
  not_in_this_build("--motion");
#endif
}

// OutSim: the vehicle's motion each external step, for motion software with its own washout.
void add_outsim(session::Session& s, const std::string& uri) {
  if (uri.empty()) return;
#ifdef CABSIM_WITH_MOTION
  s.manager().add_component<motion::OutSimComponent>(s.signals(), uri, s.manager().clock().external_step_s());
#else
  (void)s;
  not_in_this_build("--outsim");
#endif
}

void add_cab(session::Session& s, SessionExtras& extras, const std::string& uri) {
  if (uri.empty()) return;
#ifdef CABSIM_WITH_CAB_IO
  const auto calibration = cab::load_cab_input_calibration(resolve_content_path(cab::kDefaultCabInputsFile));
  extras.cab_link = std::make_unique<cab::CabLink>(cab::parse_link_uri(uri));
  s.set_input_source(std::make_unique<cab::CabInputSource>(*extras.cab_link, calibration), true);
  s.manager().add_component<cab::CabOutputComponent>(s.signals(), *extras.cab_link);
  for (const char* name : {"cab/link_ok", "cab/lines_ok", "cab/lines_bad", "cab/seq_gaps"}) s.record_external(name);
#else
  (void)s;
  (void)extras;
  not_in_this_build("--cab-input");
#endif
}

// The desk setup: a game controller / wheel and the keyboard through SDL, in the cab link's place
// (same safe state when the device goes), with force feedback from the wheel torque.
void add_controller(session::Session& s, SessionExtras& extras, const std::string& mapping_file, bool headless) {
  if (mapping_file.empty()) return;
#ifdef CABSIM_WITH_CAB_IO
  const cab::ControllerMapping mapping = cab::load_controller_mapping(resolve_content_path(mapping_file));
  cab::ControllerLinkDef link_def;
  link_def.allow_window = !headless;
  extras.controller = std::make_unique<cab::ControllerLink>(mapping, link_def);
  // Not the cab link (no cab/link_ok); its health is controller/connected and the session's safe state.
  s.set_input_source(std::make_unique<cab::ControllerInputSource>(*extras.controller, mapping), false);
  s.manager().add_component<cab::ControllerFeedbackComponent>(s.signals(), *extras.controller, mapping.feedback);
  for (const char* name : {"controller/connected", "controller/ffb_level"}) s.record_external(name);
#else
  (void)s;
  (void)extras;
  (void)headless;
  not_in_this_build("--controller");
#endif
}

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

#ifdef CABSIM_WITH_RENDER
// The wheels as the vehicle places them (sim/vehicle/vehicle.cpp): wheel 2k left and 2k+1 right
// of axle k, the hub rest_length_m below the hard point less the start's compression; the
// tyre's own dimensions (a .tir's [DIMENSION] WIDTH and RIM_RADIUS).
std::vector<render::WheelDef> render_wheels(const vehicle::Vehicle& v) {
  const vehicle::VehicleDef& def = v.def();
  std::vector<render::WheelDef> wheels;
  for (int i = 0; i < def.wheel_count(); ++i) {
    const vehicle::AxleDef& axle = def.axles[static_cast<std::size_t>(i / 2)];
    render::WheelDef w;
    w.ride_compression_m = v.wheels()[static_cast<std::size_t>(i)].compression_m;
    w.center_m = Eigen::Vector3d(axle.x_m, (i % 2 ? -0.5 : 0.5) * axle.track_m,
                                 axle.hardpoint_z_m - axle.suspension.rest_length_m + w.ride_compression_m);
    w.radius_m = v.tyre().unloaded_radius_m();
    w.width_m = v.tyre().width_m();
    w.rim_radius_m = v.tyre().rim_radius_m();
    wheels.push_back(w);
  }
  return wheels;
}
#endif

#ifdef CABSIM_WITH_RENDER
// The scenario's objects as render/ draws them (it does not link the session).
std::vector<render::SceneObject> render_objects(const session::Session& s) {
  std::vector<render::SceneObject> out;
  for (const session::ObjectDef& o : s.scenario().objects) {
    using Shape = render::SceneObject::Shape;
    const Shape shape = o.kind == session::ObjectKind::cone     ? Shape::cone
                        : o.kind == session::ObjectKind::barrel ? Shape::barrel
                        : o.kind == session::ObjectKind::barrier ? Shape::barrier
                        : o.kind == session::ObjectKind::post   ? Shape::post
                                                                : Shape::box;
    out.push_back({shape, Eigen::Vector3d(o.size_m[0], o.size_m[1], o.size_m[2])});
  }
  return out;
}

// The terrain's material mask as the ground's colours (the mask's colours are chosen to look like
// the materials: asphalt grey, mud brown, grass green), or none when the terrain has no mask.
std::optional<terrain::RgbImage> material_colours(const session::Session& s) {
  const auto& mask = s.terrain().def().mask_png;
  if (mask.empty()) return std::nullopt;
  return terrain::load_rgb_png(mask);
}

// The body box of the vehicle file, its bottom raised so that the wheels show below it, and the wheels.
void vehicle_scene(session::Session& s, std::vector<render::WheelDef>& wheels, render::VehicleBody& body) {
  const vehicle::ChassisDef& chassis = s.vehicle().def().chassis;
  wheels = render_wheels(s.vehicle());
  body.center = Eigen::Vector3d(chassis.body_offset_m[0], chassis.body_offset_m[1], chassis.body_offset_m[2]);
  body.size = Eigen::Vector3d(chassis.body_size_m[0], chassis.body_size_m[1], chassis.body_size_m[2]);
  render::raise_body_above_wheels(body, wheels);
}
#endif

// The live display (render/live_display.hpp) on its own render thread; --display auto: one window
// when there is an X display and the session is paced in real time. Closing a window ends the
// session.
void add_live_display(session::Session& s, const ViewOutputs& views, bool realtime, bool headless) {
  std::string target = views.display;
  if (target == "auto") target = realtime && !headless && has_display() ? "window" : "none";
  if (target == "none") return;
#ifdef CABSIM_WITH_RENDER
  render::LiveDisplayOptions o;
  render::parse_display_target(target, o.target);
  o.fps = views.display_fps;
  o.hud = views.hud;
  o.channel_width = views.display_size.at(0);
  o.channel_height = views.display_size.at(1);
  o.view_width = 2 * o.channel_width;
  o.view_height = 2 * o.channel_height;
  render::parse_view_kind(views.display_view, o.view);
  if (o.view == render::ViewKind::free) render::FrameExportComponent::declare_free_view_signals(s.signals());
  o.objects = render_objects(s);
  vehicle_scene(s, o.wheels, o.body);
  o.deformation = s.terrain().deformation();  // its edited tiles go to the render thread by value
  o.material_colors = material_colours(s);
  o.external_step_s = s.manager().clock().external_step_s();
  o.on_close = [&s] { s.request_stop(); };
  const auto& head = s.vehicle().def().chassis.driver_head_m;
  s.manager().add_component<render::LiveDisplayComponent>(s.signals(), s.terrain().heightmap(),
                                                           calibration::load_cab(resolve_content_path("calibration/cab.toml")),
                                                           Eigen::Vector3d(head[0], head[1], head[2]), o);
  std::cout << "cabsim: live display: " << target << (target == "offscreen" ? "\n" : " (closing a window ends the session)\n");
#else
  (void)s;
  (void)realtime;
  (void)headless;
  not_in_this_build("--display " + target);
#endif
}

void add_frames(session::Session& s, const std::string& dir, int every, const ViewOutputs& views = {}) {
  if (dir.empty() && views.video.empty()) return;
#ifdef CABSIM_WITH_RENDER
  const calibration::CabDef cab = calibration::load_cab(resolve_content_path("calibration/cab.toml"));
  const auto& head = s.vehicle().def().chassis.driver_head_m;
  render::FrameExportOptions options;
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
  if (views.view == "free") render::FrameExportComponent::declare_free_view_signals(s.signals());
  s.manager().add_component<render::FrameExportComponent>(s.signals(), s.terrain().heightmap(), cab, dir, every, 640,
                                                          360, Eigen::Vector3d(head[0], head[1], head[2]), options);
#else
  (void)s;
  (void)every;
  not_in_this_build(dir.empty() ? "--video" : "--frames");
#endif
}

#ifdef CABSIM_WITH_SOUND
bool sound_device_present() {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists("/dev/snd", ec)) return true;
  if (std::getenv("PULSE_SERVER")) return true;
  const char* runtime = std::getenv("XDG_RUNTIME_DIR");
  return runtime && fs::exists(fs::path(runtime) / "pulse/native", ec);
}
#endif

// --audio-out renders to a file; a session paced in real time without it plays through the
// machine's sound device (the cab's speakers), or stays silent with a note when there is none.
void add_sound(session::Session& s, const std::string& audio_out, bool live = false) {
#ifdef CABSIM_WITH_SOUND
  // Declared in every session, so the log's columns do not depend on --audio-out.
  sound::SoundComponent::declare_signals(s.signals());
  if (audio_out.empty() && !live) return;
  if (audio_out.empty() && !sound_device_present()) {
    // Opening OpenAL's default device here would only fill the terminal with ALSA's complaints.
    std::cout << "cabsim: note: no sound device (no /dev/snd, no PulseAudio): the session is silent\n";
    return;
  }
  std::vector<std::string> surfaces;
  for (int i = 0; i < s.terrain().surfaces().size(); ++i) surfaces.push_back(s.terrain().surfaces().at(i).name);
  auto& sound = s.manager().add_component<sound::SoundComponent>(
      s.signals(), sound::load_sound_settings(resolve_content_path("calibration/sound.toml")),
      resolve_content_path("content/sounds"),
      audio_out.empty() ? sound::SoundOutput::live() : sound::SoundOutput::wav_file(audio_out),
      sound::sound_vehicle_from(s.vehicle().def()), surfaces);
  if (audio_out.empty() && sound.active()) std::cout << "cabsim: sound: " << sound.note() << "\n";
#else
  (void)s;
  (void)live;
  if (!audio_out.empty()) not_in_this_build("--audio-out");
#endif
}

// The instructor console outlives the sessions it serves (console::SessionConsole): a reset or
// a scenario chosen in the console ends the running session and the loop below starts the next
// under the same server and token. The application adds what the console room cannot include:
// the washout form (the motion room's loader) and the window thumbnails (the frames render/
// exports to --frames).
class Console {
public:
  Console(const RunOptions& r, const fs::path& record_file) {
#ifdef CABSIM_WITH_CONSOLE
    console::ConsoleOptions co;
    co.port = static_cast<unsigned short>(r.console_port);
    co.token = r.console_token;
    co.bind_address = r.console_bind;
    co.recordings_dir = r.console_recordings.empty() ? record_file.parent_path() : fs::path(r.console_recordings);
    std::vector<console::EditableConfig> configs;
#ifdef CABSIM_WITH_MOTION
    if (!r.motion.empty())
      configs.push_back(console::toml_file_config(
          "washout", [] { return resolve_content_path("calibration/washout.toml"); },
          [](const TomlDocument& doc) {
            (void)motion::read_motion_settings(read_toml_file(resolve_content_path("calibration/platform.toml")), doc);
          },
          nullptr));
#endif
#ifdef CABSIM_WITH_RENDER
    if (!r.frames.empty()) {
      std::vector<std::string> screens;
      for (const auto& sc : calibration::load_cab(resolve_content_path("calibration/cab.toml")).screens) screens.push_back(sc.name);
      co.thumbnails = console::frame_folder_thumbnails(r.frames, screens, r.frame_every);
    }
#endif
    impl_ = std::make_unique<console::SessionConsole>(co, resolve_content_path("content/scenarios"), std::move(configs));
    std::cout << "cabsim: console at " << impl_->server().url() << "\n" << std::flush;
#else
    (void)r;
    (void)record_file;
    not_in_this_build("--console");
#endif
  }
  void attach(session::Session& s) {
#ifdef CABSIM_WITH_CONSOLE
    impl_->attach(s);
#else
    (void)s;
#endif
  }
  void detach() {
#ifdef CABSIM_WITH_CONSOLE
    impl_->detach();
#endif
  }
  bool take_reset() {
#ifdef CABSIM_WITH_CONSOLE
    return impl_->take_reset();
#else
    return false;
#endif
  }
  std::optional<fs::path> take_scenario() {
#ifdef CABSIM_WITH_CONSOLE
    return impl_->take_scenario();
#else
    return std::nullopt;
#endif
  }

private:
#ifdef CABSIM_WITH_CONSOLE
  std::unique_ptr<console::SessionConsole> impl_;
#endif
};

fs::path with_suffix(const fs::path& p, int n) {
  if (p.empty() || n == 0) return p;
  return p.parent_path() / (p.stem().string() + "-reset" + std::to_string(n) + p.extension().string());
}

void run_command(const RunOptions& r) {
  session::SessionOptions base;
  base.scenario_file = r.scenario;
  if (r.duration_s >= 0) base.duration_s = r.duration_s;
  base.fast = r.fast;
  base.realtime_priority = r.realtime_priority;
  base.inputs_csv = r.inputs;
  base.log_csv = r.log;
  base.record_file = r.record;
  base.summary_json = r.summary;
  std::optional<TomlDocument> exercise_doc;
  if (!r.exercise.empty()) {
    exercise_doc = read_toml_file(resolve_content_path(r.exercise));
    base.scenario_file = session::load_exercise_def(*exercise_doc).scenario_file;
  }
  if (!r.headless && !has_display() && r.views.display == "auto") std::cout << "cabsim: no display: running headless\n";
  default_outputs(base, base.scenario_file, true);
  std::unique_ptr<Console> console;
  for (int run = 0;; ++run) {
    session::SessionOptions o = base;
    o.log_csv = with_suffix(base.log_csv, run);
    o.record_file = with_suffix(base.record_file, run);
    o.summary_json = with_suffix(base.summary_json, run);
    session::Session s(o);
    SessionExtras extras;
    add_cab(s, extras, r.cab_input);
    add_controller(s, extras, r.controller, r.headless || !has_display());
    add_motion(s, r.motion, !r.motion.empty());
    add_outsim(s, r.outsim);
    add_frames(s, r.frames, r.frame_every, r.views);
    add_live_display(s, r.views, !r.fast, r.headless);
    add_sound(s, r.audio_out, !r.fast && !r.no_sound);
    session::ExerciseComponent* exercise = nullptr;
    if (exercise_doc) {
      exercise = &s.add_exercise(session::document_json(*exercise_doc), &std::cout);
    }
    if (r.console_port != 0 && !console) console = std::make_unique<Console>(r, base.record_file);
    if (console) console->attach(s);
    nlohmann::json summary = run_with_signals(s);
    if (exercise) {
      summary["exercise"] = exercise->result_json();
      if (!o.summary_json.empty()) std::ofstream(o.summary_json) << summary.dump(2) << "\n";
      std::cout << "cabsim: exercise: score " << exercise->score() << (exercise->passed() ? ", passed" : ", not passed") << "\n";
    }
    if (console) console->detach();
    print_outputs(summary, o);
    if (!console || !console->take_reset()) break;
    if (auto next = console->take_scenario()) {  // a scenario chosen in the console: its own, no exercise
      base.scenario_file = *next;
      exercise_doc.reset();
      std::cout << "cabsim: scenario from the console: " << next->string() << "\n";
    } else {
      std::cout << "cabsim: reset from the console: the scenario starts again\n";
    }
  }
}

void replay_command(const std::string& file, const std::string& log, const std::string& summary_file,
                    const std::string& frames, int frame_every, const std::string& audio_out, bool realtime,
                    const ViewOutputs& views) {
  const session::Recording rec = session::read_recording(file);
  session::SessionOptions o;
  o.fast = !realtime;
  o.log_csv = log;
  o.summary_json = summary_file;
  session::Session s(rec, o);
  // The same components as the recorded session (without its links), so the log has the same
  // columns and values.
  if (rec.header.contains("motion")) add_motion(s, "", true, &rec.header["motion"]);
  add_frames(s, frames, frame_every, views);
  add_live_display(s, views, realtime, false);
  add_sound(s, audio_out);
  session::ExerciseComponent* exercise = nullptr;
  if (rec.header.contains("exercise"))  // re-scored from the recorded exercise file
    exercise = &s.add_exercise(rec.header["exercise"], &std::cout);
  nlohmann::json summary = run_with_signals(s);
  if (exercise) {
    summary["exercise"] = exercise->result_json();
    if (!o.summary_json.empty()) std::ofstream(o.summary_json) << summary.dump(2) << "\n";
  }
  print_outputs(summary, o);
  if (!rec.complete) {
    std::cerr << "cabsim: recording " << file << " is incomplete (" << rec.damage << "); replayed up to t = "
              << summary["sim_time_s"].get<double>() << " s\n";
  }
}

void report_command(const std::string& file, const std::string& out_file) {
  const session::ReportFiles files = session::write_exercise_report(file, out_file);
  std::cout << "cabsim: report " << files.html.string() << "\n";
  if (!files.pdf.empty()) std::cout << "cabsim: report " << files.pdf.string() << "\n";
  if (!files.note.empty()) std::cerr << "cabsim: note: " << files.note << "\n";
}

nlohmann::json list_vehicles() {
  nlohmann::json out = nlohmann::json::array();
  const fs::path dir = resolve_content_path("content/vehicles");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".toml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    const vehicle::VehicleDef v = vehicle::load_vehicle_def(read_toml_file(f));
    out.push_back({{"name", v.name}, {"file", f.string()}, {"wheels", v.wheel_count()}, {"axles", v.axles.size()},
                   {"mass_kg", v.chassis.mass_kg}, {"title", v.title}});
  }
  return out;
}

nlohmann::json list_scenarios() {
  nlohmann::json out = nlohmann::json::array();
  const fs::path dir = resolve_content_path("content/scenarios");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".toml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    const session::ScenarioDef s = session::load_scenario_def(read_toml_file(f));
    out.push_back({{"name", f.stem().string()}, {"file", f.string()}, {"title", s.title}});
  }
  return out;
}

nlohmann::json list_surfaces() {
  nlohmann::json out = nlohmann::json::array();
  const auto table = terrain::SurfaceTable::load_file(resolve_content_path("content/surfaces.toml"));
  for (int i = 0; i < table.size(); ++i) {
    const auto& s = table.at(i);
    out.push_back({{"index", i}, {"name", s.name}, {"mu_scale", s.mu_scale}, {"deformable", s.deformable},
                   {"rolling_resistance", s.rolling_resistance}});
  }
  return out;
}
}  // namespace

void register_session_commands(CLI::App& app) {
  auto r = std::make_shared<RunOptions>();
  CLI::App* run = app.add_subcommand("run", "Run a training session (headless when asked or without a display)");
  run->add_option("--scenario", r->scenario, "Scenario file")->capture_default_str();
  run->add_flag("--headless", r->headless, "No window");
  run->add_option("--duration", r->duration_s, "Simulated seconds (default: the scenario's)")->check(CLI::NonNegativeNumber);
  run->add_flag("--fast", r->fast, "As fast as the machine allows instead of real time");
  run->add_option("--realtime-priority", r->realtime_priority,
                  "SCHED_FIFO priority of the simulation loop in real time (0: the ordinary scheduler); needs root or an rtprio limit")
      ->capture_default_str()->check(CLI::Range(0, 99));
  run->add_option("--inputs", r->inputs, "Scripted driver inputs CSV (t,steer,throttle,brake,clutch,gear,handbrake)");
  run->add_option("--log", r->log, "CSV log of the signals (default cabsim-out/<scenario>-<time>/log.csv)");
  run->add_option("--record", r->record, "Recording file (default beside the log)");
  run->add_option("--summary", r->summary, "Summary JSON (default beside the log)");
  run->add_option("--frames", r->frames, "Write rendered frames to this folder");
  run->add_option("--frame-every", r->frame_every, "Write every Nth external step's frame")->check(CLI::PositiveNumber);
  add_view_options(run, r->views);
  run->add_option("--audio-out", r->audio_out, "Render the session's sound to a WAV file");
  run->add_flag("--no-sound", r->no_sound, "Do not play sound on the sound device (a real-time session plays it by default)");
  run->add_option("--motion", r->motion, "Motion platform link: udp:HOST:PORT or serial:DEVICE[@BAUD]");
  run->add_option("--outsim", r->outsim, "LFS OutSim packets of the vehicle's motion each step to udp:HOST:PORT");
  auto* cab_opt = run->add_option("--cab-input", r->cab_input, "Cab link: udp:HOST:PORT or serial:DEVICE[@BAUD]");
  run->add_option("--controller", r->controller, "Desk game controller / wheel and keyboard (SDL2), mapped by this file")
      ->expected(0, 1)->default_str("calibration/controllers.toml")->excludes(cab_opt);
  run->add_option("--console", r->console_port, "Serve the instructor console on this port")->check(CLI::Range(1, 65535));
  run->add_option("--console-token", r->console_token, "Console access token (default: made and printed)");
  run->add_option("--exercise", r->exercise, "Exercise file (content/exercises/*.toml): its scenario, events and scoring");
  run->add_option("--console-bind", r->console_bind, "Address the console listens on (default 127.0.0.1)")->capture_default_str();
  run->add_option("--console-recordings", r->console_recordings,
                  "Folder of recordings the console reviews (default: the --record file's folder)");
  run->callback([r] { run_command(*r); });

  auto replay_file = std::make_shared<std::string>();
  auto replay_log = std::make_shared<std::string>();
  auto replay_summary = std::make_shared<std::string>();
  auto replay_realtime = std::make_shared<bool>(false);
  auto replay_frames = std::make_shared<std::string>();
  auto replay_frame_every = std::make_shared<int>(1);
  auto replay_audio = std::make_shared<std::string>();
  auto replay_views = std::make_shared<ViewOutputs>();
  CLI::App* replay = app.add_subcommand("replay", "Re-simulate a recording");
  replay->add_option("FILE", *replay_file, "Recording")->required();
  replay->add_option("--log", *replay_log, "CSV log of the replay (byte-identical to the recorded session's)");
  replay->add_option("--summary", *replay_summary, "Summary JSON");
  replay->add_flag("--realtime", *replay_realtime, "Pace the replay in real time (default: as fast as possible)");
  replay->add_option("--frames", *replay_frames, "Write rendered frames to this folder");
  replay->add_option("--frame-every", *replay_frame_every, "Write every Nth external step's frame")->check(CLI::PositiveNumber);
  replay->add_option("--audio-out", *replay_audio, "Render the session's sound to a WAV file");
  add_view_options(replay, *replay_views);
  replay->callback([=] {
    replay_command(*replay_file, *replay_log, *replay_summary, *replay_frames, *replay_frame_every, *replay_audio,
                   *replay_realtime, *replay_views);
  });

  auto report_file = std::make_shared<std::string>();
  auto report_out = std::make_shared<std::string>("report.html");
  CLI::App* report = app.add_subcommand("report", "Write the trainee's report (self-contained HTML) of a recorded exercise");
  report->add_option("RECORDING", *report_file, "Recording of a session run with --exercise")->required();
  report->add_option("--out", *report_out, "HTML file, or FILE.pdf for a PDF too (printed by headless Chromium)")
      ->capture_default_str();
  report->callback([=] { report_command(*report_file, *report_out); });

  auto what = std::make_shared<std::string>();
  CLI::App* list = app.add_subcommand("list", "List shipped vehicles, scenarios or surfaces as JSON");
  list->add_option("WHAT", *what, "vehicles | scenarios | surfaces")->required()->check(CLI::IsMember({"vehicles", "scenarios", "surfaces"}));
  list->callback([what] {
    const nlohmann::json out = *what == "vehicles" ? list_vehicles() : *what == "scenarios" ? list_scenarios() : list_surfaces();
    std::cout << out.dump(2) << "\n";
  });
}

}  // namespace cabsim::app
