#include "render/live_display.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>

#include <pthread.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include "render/window_targets.hpp"
#include "sim/core/error.hpp"

namespace cabsim::render {

bool parse_display_target(const std::string& text, DisplayTarget& out) {
  if (text == "window") out = DisplayTarget::window;
  else if (text == "windows") out = DisplayTarget::windows;
  else if (text == "offscreen") out = DisplayTarget::offscreen;
  else return false;
  return true;
}

namespace {
// Lowers the calling thread's priority by `nice` (Linux nice values are per thread; threads it
// starts later, such as llvmpipe's rasterizers, inherit it). Raising the niceness needs no right.
void lower_this_thread(int nice) {
  if (nice <= 0) return;
  const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
  errno = 0;
  const int now = ::getpriority(PRIO_PROCESS, tid);
  if (errno == 0) (void)::setpriority(PRIO_PROCESS, tid, std::min(19, now + nice));
}
}  // namespace

// The render thread's own: the windows (if any) and the renderer drawing into them.
struct LiveDisplayComponent::Scene {
  WindowTargets windows;
  std::unique_ptr<terrain::DeformationLayer> ruts;  // the mirror of the simulation's rut layer
  std::unique_ptr<ChannelRenderer> renderer;
  std::unique_ptr<SceneDrawer> drawer;
  ~Scene() {
    renderer = nullptr;  // its GL objects released while the windows' contexts exist
    for (auto& w : windows.windows)
      if (w->valid()) w->close();
  }
};

LiveDisplayComponent::LiveDisplayComponent(const SignalTable& signals, const terrain::Heightmap& heightmap,
                                           const calibration::CabDef& cab, const Eigen::Vector3d& eye_offset,
                                           LiveDisplayOptions options)
    : reader_(signals, options.objects.size(), options.wheels, options.view == ViewKind::free,
              options.remote_vehicles ? *options.remote_vehicles : no_remote_vehicles(), options.vehicle_models),
      options_(std::move(options)),
      cab_(cab),
      eye_offset_(eye_offset),
      heightmap_(std::make_unique<terrain::Heightmap>(heightmap)) {
  if (options_.deformation) rut_settings_ = options_.deformation->settings();
  if (!(options_.fps >= 1.0 && options_.fps <= 1000.0))
    throw InputError("--display-fps " + std::to_string(options_.fps) + " is out of range; allowed 1..1000");
  if (!(options_.external_step_s > 0.0)) throw InputError("live display: the external step must be positive");
  std::promise<void> ready;
  std::future<void> started = ready.get_future();
  thread_ = std::thread([this, p = std::move(ready)]() mutable { render_main(std::move(p)); });
  try {
    started.get();
  } catch (...) {
    thread_.join();
    throw;
  }
}

LiveDisplayComponent::~LiveDisplayComponent() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

void LiveDisplayComponent::publish(double time_s) {
  // The state before this one moves to `previous` (the first step has none: both the same).
  std::swap(outgoing_.previous, outgoing_.latest);
  reader_.read(time_s, outgoing_.latest);
  if (!have_state_) outgoing_.previous = outgoing_.latest;
  have_state_ = true;
  if (options_.deformation) {
    // Every tile edited since what the render thread has applied (it may skip snapshots).
    outgoing_.rut_since = ruts_applied_.load(std::memory_order_acquire);
    outgoing_.rut_stamp = options_.deformation->edit_stamp();
    outgoing_.rut_tiles.clear();
    if (outgoing_.rut_stamp > outgoing_.rut_since) outgoing_.rut_tiles = options_.deformation->tiles_edited_after(outgoing_.rut_since);
  }
  outgoing_.published = std::chrono::steady_clock::now();
  mailbox_.publish(outgoing_);
  ++published_;
}

void LiveDisplayComponent::check_closed() {
  if (close_reported_ || !closed_.load(std::memory_order_acquire)) return;
  close_reported_ = true;
  if (options_.on_close) options_.on_close();
}

void LiveDisplayComponent::on_external_step(const StepContext& ctx) {
  reader_.advance(ctx);
  publish(ctx.time_s);
  check_closed();
}

void LiveDisplayComponent::on_paused(const StepContext&) { check_closed(); }

double LiveDisplayComponent::mean_frame_ms() const {
  const std::int64_t n = frames_.load(std::memory_order_relaxed);
  return n > 0 ? 1e-6 * static_cast<double>(frame_ns_total_.load(std::memory_order_relaxed)) / static_cast<double>(n) : 0.0;
}

std::string LiveDisplayComponent::gl_renderer() const {
  std::lock_guard<std::mutex> lock(text_mutex_);
  return gl_renderer_;
}

void LiveDisplayComponent::render_main(std::promise<void> ready) {
  pthread_setname_np(pthread_self(), "cabsim-render");
  lower_this_thread(options_.render_nice);
  Scene scene;
  try {
    const LiveDisplayOptions& o = options_;
    const WindowTargets* on_screen = nullptr;
    if (o.view != ViewKind::driver) {  // an instructor's view: one camera, in one window or offscreen
      CameraView v;
      v.name = "view";
      v.width = o.view_width;
      v.height = o.view_height;
      if (o.target != DisplayTarget::offscreen) {
        scene.windows = open_view_window(o.x_display, "cabsim view", v.width, v.height, o.vsync);
        on_screen = &scene.windows;
      }
      scene.renderer = std::make_unique<ChannelRenderer>(v, o.scene, on_screen);
    } else {
      if (o.target != DisplayTarget::offscreen) {
        const WindowLayout layout = o.target == DisplayTarget::window ? WindowLayout::one_window : WindowLayout::window_per_screen;
        scene.windows = open_windows(cab_, layout, o.x_display, o.channel_width, o.channel_height, o.vsync);
        on_screen = &scene.windows;
      }
      scene.renderer = std::make_unique<ChannelRenderer>(cab_, o.channel_width, o.channel_height, o.scene, on_screen);
    }
    scene.renderer->set_terrain(*heightmap_, o.material_colors ? &*o.material_colors : nullptr);
    if (rut_settings_) {
      scene.ruts = std::make_unique<terrain::DeformationLayer>(*rut_settings_, [](double, double) { return true; });
      scene.renderer->set_deformation(scene.ruts.get());
    }
    scene.renderer->set_objects(o.objects);
    scene.renderer->set_wheels(o.wheels);
    scene.renderer->set_vehicle_body(o.body);
    if (o.hud || o.view != ViewKind::driver) scene.renderer->set_hud(true, o.hud_settings);
    scene.drawer = std::make_unique<SceneDrawer>(o.view, o.rig, o.body, eye_offset_);
  } catch (...) {
    ready.set_exception(std::current_exception());
    return;
  }
  ready.set_value();
  try {
    render_frames(scene);
  } catch (const std::exception& e) {
    // The display failed mid-session (a lost X server): the simulation goes on without it.
    std::fprintf(stderr, "cabsim: live display stopped: %s\n", e.what());
  }
}

void LiveDisplayComponent::apply_ruts(Scene& scene, const Snapshot& snap) {
  if (!scene.ruts || snap.rut_stamp <= ruts_applied_.load(std::memory_order_relaxed)) return;
  scene.ruts->apply(snap.rut_tiles);
  ruts_applied_.store(snap.rut_stamp, std::memory_order_release);
  // The mirror keeps far tiles packed, as the session keeps the real layer (DEXTER's merge).
  if (++rut_updates_ % 64 == 0) scene.ruts->pack_far_from(snap.latest.vehicle.x, snap.latest.vehicle.y, 150.0);
}

void LiveDisplayComponent::render_frames(Scene& scene) {
  using clock = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(1.0 / options_.fps));
  const double step = options_.external_step_s;
  Snapshot snap;
  bool have = false;
  auto next = clock::now();
  while (!stop_.load(std::memory_order_relaxed)) {
    if (mailbox_.take(snap)) {
      have = true;
      apply_ruts(scene, snap);
    }
    if (have) {
      const auto t0 = clock::now();
      const double since = std::chrono::duration<double>(t0 - snap.published).count();
      const double render_time = snap.latest.time_s - step + std::clamp(since, 0.0, step);
      scene.drawer->draw(*scene.renderer, interpolate(snap.previous, snap.latest, render_time));
      frame_ns_total_.fetch_add(std::chrono::duration_cast<std::chrono::nanoseconds>(clock::now() - t0).count(),
                                std::memory_order_relaxed);
      const std::int64_t index = frames_.fetch_add(1, std::memory_order_relaxed);
      if (index == 0) {
        std::lock_guard<std::mutex> lock(text_mutex_);
        gl_renderer_ = scene.renderer->gl_renderer();
      }
      if (options_.on_frame) options_.on_frame(LiveFrame{index, render_time, snap.latest.time_s, scene.renderer.get()});
      if (scene.windows.closed()) {
        std::fprintf(stderr, "cabsim: the live display's window was closed: the session ends\n");
        closed_.store(true, std::memory_order_release);
        return;
      }
    }
    next += period;
    const auto now = clock::now();
    if (next < now) next = now;  // a slow frame is not made up for by a burst
    std::this_thread::sleep_until(next);
  }
}

}  // namespace cabsim::render
