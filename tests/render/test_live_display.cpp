// The live display (render/live_display.hpp): interpolation between snapshots, the render
// thread never holding up the simulation, the windows on an X server (Xvfb) showing what the
// frusta say, and the calibration's window keys.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <future>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "calibration/cab.hpp"
#include "render/live_display.hpp"
#include "render/scene_state.hpp"
#include "sim/core/error.hpp"
#include "sim/core/signals.hpp"
#include "tests/render/render_fixtures.hpp"

// After Eigen (X.h defines Success, which Eigen's headers refuse).
#include <X11/Xlib.h>
#include <X11/Xutil.h>

extern char** environ;

using namespace cabsim;
using namespace cabsim::render;
using Eigen::Vector3d;

namespace {
constexpr double kPi = 3.14159265358979323846;

SceneState state_at(double t, double x, double yaw) {
  SceneState s;
  s.time_s = t;
  s.vehicle = {x, 2.0 * x, 0.5, 0.0, 0.0, yaw};
  return s;
}

// ---------------------------------------------------------------------------------------------
// Interpolation
TEST(LiveInterpolation, BetweenTwoSnapshotsPositionLinearAttitudeSlerp) {
  SceneState a = state_at(1.00, 0.0, 0.0), b = state_at(1.01, 1.0, 0.2);
  a.vehicle.roll = 0.02;
  b.vehicle.pitch = -0.04;
  a.instruments = {10.0, 1000.0, 2, 0u};
  b.instruments = {12.0, 1400.0, 3, 1u};
  a.time_of_day_h = 12.0;
  b.time_of_day_h = 13.0;
  const SceneState q = interpolate(a, b, 1.0025);  // a quarter of the way
  EXPECT_NEAR(q.time_s, 1.0025, 1e-12);
  EXPECT_NEAR(q.vehicle.x, 0.25, 1e-9);
  EXPECT_NEAR(q.vehicle.y, 0.5, 1e-9);
  EXPECT_NEAR(q.vehicle.z, 0.5, 1e-9);
  EXPECT_NEAR(q.vehicle.yaw, 0.05, 1e-3);    // small angles: slerp is all but linear
  EXPECT_NEAR(q.vehicle.roll, 0.015, 1e-3);
  EXPECT_NEAR(q.vehicle.pitch, -0.01, 1e-3);
  EXPECT_NEAR(q.instruments.speed_mps, 10.5, 1e-9);
  EXPECT_NEAR(q.instruments.rpm, 1100.0, 1e-9);
  EXPECT_EQ(q.instruments.gear, 2);  // the nearer snapshot's: no half gears, no half-lit lamps
  EXPECT_EQ(q.instruments.lamps, 0u);
  EXPECT_NEAR(*q.time_of_day_h, 12.25, 1e-9);
  const SceneState late = interpolate(a, b, 1.008);
  EXPECT_EQ(late.instruments.gear, 3);
  EXPECT_EQ(late.instruments.lamps, 1u);
}

TEST(LiveInterpolation, ClampedAtTheEnds) {
  const SceneState a = state_at(2.0, 1.0, 0.1), b = state_at(2.01, 2.0, 0.3);
  for (double t : {1.0, 2.0}) {
    const SceneState s = interpolate(a, b, t);
    EXPECT_DOUBLE_EQ(s.vehicle.x, 1.0);
    EXPECT_NEAR(s.vehicle.yaw, 0.1, 1e-12);
  }
  for (double t : {2.01, 5.0}) {
    const SceneState s = interpolate(a, b, t);
    EXPECT_DOUBLE_EQ(s.vehicle.x, 2.0);
    EXPECT_NEAR(s.vehicle.yaw, 0.3, 1e-12);
  }
  // Not later, or object lists that differ: the newer one as it is.
  EXPECT_DOUBLE_EQ(interpolate(b, a, 2.005).vehicle.x, 1.0);
  SceneState c = b;
  c.objects.resize(1);
  EXPECT_EQ(interpolate(a, c, 2.005).objects.size(), 1u);
  EXPECT_DOUBLE_EQ(interpolate(a, c, 2.005).vehicle.x, 2.0);
}

TEST(LiveInterpolation, YawAcrossPlusMinusPiTurnsTheShortWay) {
  const SceneState a = state_at(0.0, 0.0, kPi - 0.1), b = state_at(0.01, 0.0, -kPi + 0.1);
  const SceneState mid = interpolate(a, b, 0.005);
  EXPECT_NEAR(std::cos(mid.vehicle.yaw), -1.0, 1e-9);  // facing west, not east (the long way)
  const SceneState quarter = interpolate(a, b, 0.0025);
  EXPECT_NEAR(std::remainder(quarter.vehicle.yaw - (kPi - 0.05), 2 * kPi), 0.0, 1e-9);
  const SceneState three = interpolate(a, b, 0.0075);
  EXPECT_NEAR(std::remainder(three.vehicle.yaw - (-kPi + 0.05), 2 * kPi), 0.0, 1e-9);
  // The free camera's yaw and the time of day wrap the same way.
  SceneState fa = a, fb = b;
  fa.free_view[3] = kPi - 0.2;
  fb.free_view[3] = -kPi + 0.2;
  fa.time_of_day_h = 23.5;
  fb.time_of_day_h = 0.5;
  const SceneState f = interpolate(fa, fb, 0.005);
  EXPECT_NEAR(std::cos(f.free_view[3]), -1.0, 1e-9);
  EXPECT_NEAR(std::min(*f.time_of_day_h, 24.0 - *f.time_of_day_h), 0.0, 1e-9);
}

TEST(LiveInterpolation, PoseEndsAreTheSnapshotsWithAttitudeOnAllAxes) {
  const Pose a{1, 2, 3, 0.3, -0.4, 2.5}, b{4, 5, 6, -0.2, 0.6, -2.9};
  for (const auto& [f, want] : {std::pair{0.0, a}, {1.0, b}}) {
    const Pose p = interpolate_pose(a, b, f);
    EXPECT_NEAR(p.x, want.x, 1e-12);
    EXPECT_NEAR(p.roll, want.roll, 1e-9);
    EXPECT_NEAR(p.pitch, want.pitch, 1e-9);
    EXPECT_NEAR(std::remainder(p.yaw - want.yaw, 2 * kPi), 0.0, 1e-9);
  }
}

// ---------------------------------------------------------------------------------------------
// The scene of the rendering tests (as tests/render/test_offscreen.cpp): flat ground, the vehicle
// at the origin facing east with its red body box ahead of the eye, so that the body shows in
// the two front channels only.
using fixtures::flat_ground;
const Vector3d kEyeOffset(0.5, 0.0, 1.0);

using VehicleSignals = fixtures::PoseSignals;

LiveDisplayOptions red_body_options(DisplayTarget target, int w, int h) {
  LiveDisplayOptions o;
  o.target = target;
  o.channel_width = w;
  o.channel_height = h;
  o.vsync = false;
  o.fps = 100.0;
  o.body.center = Vector3d(0, 0, 0);
  o.body.size = Vector3d(6.0, 1.8, 0.8);  // top at world z 0.9, front at x 3.0
  o.body.color = {0.9f, 0.05f, 0.05f};
  return o;
}

const std::vector<calibration::ScreenFrustum>& live_frusta(const calibration::CabDef& cab) {
  static const std::vector<calibration::ScreenFrustum> f = calibration::compute_frusta(cab);
  return f;
}

bool is_red(int r, int g, int b) { return r > 80 && r > 3 * g && r > 3 * b; }
bool is_sky(int r, int g, int b) { return b > r + 15 && b >= g; }

// Waits (polling, up to `limit`) for `done`; false when it never came.
template <class F>
bool wait_for(F done, std::chrono::milliseconds limit = std::chrono::milliseconds(10000)) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// The simulation's side never waits: while the render thread is held inside a frame, thousands
// of steps publish; once let go it draws from the newest snapshot, not from a queue of old ones.
TEST(LiveDisplay, PublishingNeverWaitsForAHeldRenderThreadWhichThenDrawsTheNewest) {
  VehicleSignals sig;
  std::promise<void> entered_promise, release_promise;
  std::shared_future<void> release = release_promise.get_future().share();
  std::atomic<bool> holding{true};
  std::atomic<double> newest_seen{-1.0}, drawn_at{-1.0};
  std::mutex images_mutex;
  std::vector<ChannelImage> images;
  LiveDisplayOptions o = red_body_options(DisplayTarget::offscreen, 160, 90);
  o.on_frame = [&](const LiveFrame& f) {
    if (holding.exchange(false)) {
      entered_promise.set_value();
      release.wait();  // the render thread stops here, inside a frame, until the test lets go
    }
    std::lock_guard<std::mutex> lock(images_mutex);
    images = f.renderer->images();
    drawn_at = f.render_time_s;
    newest_seen = f.newest_snapshot_s;
  };
  LiveDisplayComponent live(sig.table, flat_ground(), calibration::load_cab(calibration::default_cab_path()), kEyeOffset, o);
  live.on_external_step(StepContext{0, 0.01, 0.01});
  ASSERT_EQ(entered_promise.get_future().wait_for(std::chrono::seconds(10)), std::future_status::ready);

  constexpr int kSteps = 5000;
  auto sim = std::async(std::launch::async, [&] {
    for (int k = 1; k <= kSteps; ++k) live.on_external_step(StepContext{k, 0.01 * (k + 1), 0.01});
  });
  const bool finished = sim.wait_for(std::chrono::seconds(10)) == std::future_status::ready;
  release_promise.set_value();
  ASSERT_TRUE(finished) << "the simulation's publishing waited for the held render thread";
  sim.get();
  EXPECT_EQ(live.snapshots_published(), kSteps + 1);
  const double last = 0.01 * (kSteps + 1);
  ASSERT_TRUE(wait_for([&] { return std::abs(newest_seen.load() - last) < 1e-9; }))
      << "the render thread did not draw from the newest snapshot; it had " << newest_seen.load();
  // Between the newest and the one before: one external step behind, caught up as wall time passes.
  EXPECT_GE(drawn_at.load(), last - 0.01 - 1e-9);
  EXPECT_LE(drawn_at.load(), last + 1e-9);

  // What it drew: the red body in the front pair only (sky at the top of every channel).
  std::lock_guard<std::mutex> lock(images_mutex);
  ASSERT_EQ(images.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    int red = 0;
    const ChannelImage& img = images[i];
    for (int r = 0; r < img.height; ++r)
      for (int c = 0; c < img.width; ++c) red += is_red(img.pixel(c, r)[0], img.pixel(c, r)[1], img.pixel(c, r)[2]);
    if (i == 1 || i == 2)
      EXPECT_GT(red, img.width * img.height / 50) << img.name;
    else
      EXPECT_EQ(red, 0) << img.name;
    const auto* top = img.pixel(img.width / 2, 0);
    EXPECT_TRUE(is_sky(top[0], top[1], top[2])) << img.name;
  }
}

// The ruts reach the render thread by value: a rut pressed into the simulation's layer after the
// display started shows in the next frame (darker ground where the projection puts it), drawn
// from the render thread's mirror; and it stays when a snapshot in between is never taken.
TEST(LiveDisplay, RutsPressedInTheSimulationsLayerShowInTheDisplay) {
  VehicleSignals sig;
  terrain::DeformationLayer layer(terrain::DeformationSettings{}, [](double, double) { return true; });
  std::mutex mutex;
  std::vector<ChannelImage> images;
  double newest = -1.0;
  LiveDisplayOptions o = red_body_options(DisplayTarget::offscreen, 320, 180);
  // No body in the way; its box (20 m long) makes the circle whose tiles the renderer re-reads
  // reach the rut 8 m ahead (rut_patches.hpp: only the vehicle presses ruts).
  o.body.visible = false;
  o.body.size = Vector3d(20.0, 2.0, 1.0);
  o.deformation = &layer;
  o.on_frame = [&](const LiveFrame& f) {
    std::lock_guard<std::mutex> lock(mutex);
    images = f.renderer->images();
    newest = f.newest_snapshot_s;
  };
  const calibration::CabDef cab = calibration::load_cab(calibration::default_cab_path());
  LiveDisplayComponent live(sig.table, flat_ground(), cab, kEyeOffset, o);
  auto frame_after = [&](double t) {
    EXPECT_TRUE(wait_for([&] {
      std::lock_guard<std::mutex> lock(mutex);
      return std::abs(newest - t) < 1e-9;
    }));
    std::lock_guard<std::mutex> lock(mutex);
    return images.at(1);  // front_left
  };
  live.on_external_step(StepContext{0, 0.01, 0.01});
  const ChannelImage before = frame_after(0.01);

  // A rut 15 cm deep, 2 m long, across x = 8 m at y = 0.5 m (in front_left), pressed to depth.
  for (int k = 0; k < 20; ++k) layer.press(terrain::WheelPatch{8.0, 0.5, 0.0, 2.0, 0.6, 0.15}, 0.01);
  ASSERT_GT(layer.tiles(), 0u);
  // Fifty steps in a burst: the render thread takes few of them, most likely not the first one,
  // whose step the rut was pressed in.
  for (int k = 1; k <= 50; ++k) live.on_external_step(StepContext{k, 0.01 * (k + 1), 0.01});
  const ChannelImage after = frame_after(0.51);

  // Where the rut's middle and a spot of flat ground beside it project (eye at world (0.5, 0, 1.5)).
  const auto& f = live_frusta(cab)[1];
  auto pixel = [&](const Vector3d& world) {
    const Vector3d ndc = calibration::project_ndc(f, world - (Vector3d(0.5, 0.0, 1.5) - cab.eye));
    return std::pair<int, int>{static_cast<int>((ndc.x() + 1) / 2 * 320), static_cast<int>((1 - ndc.y()) / 2 * 180)};
  };
  auto lum = [](const ChannelImage& img, std::pair<int, int> p) {
    const auto* q = img.pixel(p.first, p.second);
    return 0.3 * q[0] + 0.59 * q[1] + 0.11 * q[2];
  };
  const auto rut = pixel(Vector3d(8.0, 0.5, -0.15)), flat = pixel(Vector3d(8.0, 3.0, 0.0));
  ASSERT_TRUE(rut.first >= 0 && rut.first < 320 && rut.second >= 0 && rut.second < 180);
  EXPECT_LT(lum(after, rut), 0.85 * lum(before, rut)) << "no rut drawn: " << lum(before, rut) << " -> " << lum(after, rut);
  EXPECT_NEAR(lum(after, flat), lum(before, flat), 0.05 * lum(before, flat) + 2.0) << "the flat ground changed";
}

// ---------------------------------------------------------------------------------------------
// An X server of our own (Xvfb) on a free display number, for the windowed targets.
class Xvfb {
public:
  // screens: "WxHxD" each. Empty name() when Xvfb is not installed.
  explicit Xvfb(const std::vector<std::string>& screens) {
    const std::string exe = find_in_path("Xvfb");
    if (exe.empty()) return;
    for (int n = 70 + static_cast<int>(::getpid() % 200); n < 400; ++n) {
      if (std::filesystem::exists("/tmp/.X11-unix/X" + std::to_string(n)) ||
          std::filesystem::exists("/tmp/.X" + std::to_string(n) + "-lock"))
        continue;
      number_ = n;
      break;
    }
    std::vector<std::string> args = {exe, ":" + std::to_string(number_), "-nolisten", "tcp", "-noreset"};
    for (std::size_t i = 0; i < screens.size(); ++i) {
      args.push_back("-screen");
      args.push_back(std::to_string(i));
      args.push_back(screens[i]);
    }
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, exe.c_str(), nullptr, nullptr, argv.data(), environ) != 0) pid_ = -1;
    if (pid_ > 0) display_ = wait_for([&] { return probe(); }) ? ":" + std::to_string(number_) : "";
  }
  ~Xvfb() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  bool installed() const { return !find_in_path("Xvfb").empty(); }
  const std::string& name() const { return display_; }

private:
  static std::string find_in_path(const std::string& exe) {
    const char* path = std::getenv("PATH");
    std::string p = path ? path : "/usr/bin:/bin";
    for (std::size_t start = 0; start <= p.size();) {
      const std::size_t end = std::min(p.find(':', start), p.size());
      const std::filesystem::path candidate = std::filesystem::path(p.substr(start, end - start)) / exe;
      if (::access(candidate.c_str(), X_OK) == 0) return candidate.string();
      start = end + 1;
    }
    return "";
  }
  bool probe() const {
    Display* d = XOpenDisplay((":" + std::to_string(number_)).c_str());
    if (!d) return false;
    XCloseDisplay(d);
    return true;
  }
  int number_ = 99;
  pid_t pid_ = -1;
  std::string display_;
};

// Pixels of a rectangle of a window (or a screen's root), top row first, as r, g, b.
struct Grab {
  int width = 0, height = 0;
  std::vector<std::array<int, 3>> rgb;
  int count(bool (*pred)(int, int, int), int x0, int y0, int w, int h) const {
    int n = 0;
    for (int y = y0; y < y0 + h; ++y)
      for (int x = x0; x < x0 + w; ++x) {
        const auto& p = rgb[static_cast<std::size_t>(y) * width + x];
        n += pred(p[0], p[1], p[2]);
      }
    return n;
  }
};

Grab grab(Display* d, Window w, int x, int y, int width, int height) {
  Grab g;
  XImage* img = XGetImage(d, w, x, y, static_cast<unsigned>(width), static_cast<unsigned>(height), AllPlanes, ZPixmap);
  if (!img) return g;
  g.width = width;
  g.height = height;
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c) {
      const unsigned long p = XGetPixel(img, c, r);
      g.rgb.push_back({static_cast<int>((p & img->red_mask) >> 16), static_cast<int>((p & img->green_mask) >> 8),
                       static_cast<int>(p & img->blue_mask)});
    }
  XDestroyImage(img);
  return g;
}

// The top-level window called `title` on a screen, or 0.
Window find_window(Display* d, int screen, const std::string& title) {
  Window root = RootWindow(d, screen), parent = 0, *children = nullptr;
  unsigned n = 0;
  Window found = 0;
  if (!XQueryTree(d, root, &root, &parent, &children, &n)) return 0;
  for (unsigned i = 0; i < n && !found; ++i) {
    char* name = nullptr;
    if (XFetchName(d, children[i], &name) && name) {
      if (title == name) found = children[i];
      XFree(name);
    }
  }
  if (children) XFree(children);
  return found;
}

void ask_to_close(Display* d, Window w) {
  XEvent e{};
  e.xclient.type = ClientMessage;
  e.xclient.window = w;
  e.xclient.message_type = XInternAtom(d, "WM_PROTOCOLS", False);
  e.xclient.format = 32;
  e.xclient.data.l[0] = static_cast<long>(XInternAtom(d, "WM_DELETE_WINDOW", False));
  e.xclient.data.l[1] = CurrentTime;
  XSendEvent(d, w, False, NoEventMask, &e);
  XFlush(d);
}

#define REQUIRE_XVFB(x)                                                                                     \
  if (!(x).installed()) GTEST_SKIP() << "Xvfb is not installed (apt-get install xvfb): the windowed live " \
                                        "display is not tested";                                           \
  ASSERT_FALSE((x).name().empty()) << "Xvfb did not start"

TEST(LiveDisplayX11, OneWindowShowsTheRedBodyInTheFrontViewportsAndClosingItEndsTheSession) {
  Xvfb x({"1920x1080x24"});
  REQUIRE_XVFB(x);
  VehicleSignals sig;
  const int W = 320, H = 180;
  LiveDisplayOptions o = red_body_options(DisplayTarget::window, W, H);
  o.x_display = x.name();
  int closes = 0;
  o.on_close = [&] { ++closes; };
  LiveDisplayComponent live(sig.table, flat_ground(), calibration::load_cab(calibration::default_cab_path()), kEyeOffset, o);
  live.on_external_step(StepContext{0, 0.01, 0.01});
  ASSERT_TRUE(wait_for([&] { return live.frames_drawn() >= 3; })) << "no frames drawn";
  EXPECT_NE(live.gl_renderer().find("GLX"), std::string::npos) << live.gl_renderer();

  Display* d = XOpenDisplay(x.name().c_str());
  ASSERT_NE(d, nullptr);
  const Window w = find_window(d, 0, "cabsim");
  ASSERT_NE(w, 0u) << "no window called cabsim on " << x.name();
  XWindowAttributes a{};
  XGetWindowAttributes(d, w, &a);
  EXPECT_EQ(a.width, 4 * W);
  EXPECT_EQ(a.height, H);
  const Grab g = grab(d, w, 0, 0, 4 * W, H);
  ASSERT_EQ(g.rgb.size(), static_cast<std::size_t>(4 * W * H));
  for (int i = 0; i < 4; ++i) {
    const int red = g.count(is_red, i * W, 0, W, H), sky = g.count(is_sky, i * W, 0, W, 10);
    EXPECT_GT(sky, W * 10 / 2) << "viewport " << i << ": no sky at its top";
    if (i == 1 || i == 2)
      EXPECT_GT(red, W * H / 50) << "viewport " << i;
    else
      EXPECT_EQ(red, 0) << "viewport " << i;
  }

  // The window manager's close button (WM_DELETE_WINDOW): the display stops, the session is told
  // at its next step, once.
  ask_to_close(d, w);
  ASSERT_TRUE(wait_for([&] { return live.window_closed(); })) << "closing the window was not noticed";
  EXPECT_EQ(closes, 0);  // only on the simulation thread, at a step
  live.on_external_step(StepContext{1, 0.02, 0.01});
  live.on_external_step(StepContext{2, 0.03, 0.01});
  EXPECT_EQ(closes, 1);
  XCloseDisplay(d);
}

TEST(LiveDisplayX11, WindowPerScreenPlacedOnTheXScreenAndRectangleTheCalibrationNames) {
  Xvfb x({"1024x768x24", "1024x768x24"});
  REQUIRE_XVFB(x);
  // The default cab with each screen's window: two on X screen 0, two on X screen 1.
  calibration::CabDef cab = calibration::load_cab(calibration::default_cab_path());
  const std::array<std::array<int, 4>, 4> rects = {{{0, 0, 320, 180}, {400, 300, 320, 180}, {0, 0, 320, 180}, {500, 100, 240, 135}}};
  for (std::size_t i = 0; i < 4; ++i) {
    cab.screens[i].display = x.name() + (i < 2 ? ".0" : ".1");
    cab.screens[i].window = rects[i];
  }
  // Through the file reader: the keys read back as written.
  const calibration::CabDef read = calibration::parse_cab(parse_toml_text(calibration::cab_to_toml(cab), "placed.toml"));
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(read.screens[i].display, cab.screens[i].display);
    EXPECT_EQ(read.screens[i].window, cab.screens[i].window);
  }
  VehicleSignals sig;
  LiveDisplayComponent live(sig.table, flat_ground(), read, kEyeOffset, red_body_options(DisplayTarget::windows, 200, 100));
  live.on_external_step(StepContext{0, 0.01, 0.01});
  ASSERT_TRUE(wait_for([&] { return live.frames_drawn() >= 3; })) << "no frames drawn";

  Display* d = XOpenDisplay(x.name().c_str());
  ASSERT_NE(d, nullptr);
  ASSERT_EQ(ScreenCount(d), 2);
  for (std::size_t i = 0; i < 4; ++i) {
    const int screen = i < 2 ? 0 : 1;
    const auto& r = rects[i];
    EXPECT_NE(find_window(d, screen, "cabsim " + cab.screens[i].name), 0u) << cab.screens[i].name;
    // Read from the screen itself at the calibrated rectangle: the window is there.
    const Grab g = grab(d, RootWindow(d, screen), r[0], r[1], r[2], r[3]);
    ASSERT_EQ(g.rgb.size(), static_cast<std::size_t>(r[2] * r[3])) << cab.screens[i].name;
    EXPECT_GT(g.count(is_sky, 0, 0, r[2], 5), r[2] * 5 / 2) << cab.screens[i].name << ": no sky at the top";
    const int red = g.count(is_red, 0, 0, r[2], r[3]);
    if (i == 1 || i == 2)
      EXPECT_GT(red, r[2] * r[3] / 50) << cab.screens[i].name;
    else
      EXPECT_EQ(red, 0) << cab.screens[i].name;
  }
  // Beside a window, the bare screen (no sky there).
  const Grab outside = grab(d, RootWindow(d, 0), 800, 600, 50, 50);
  EXPECT_EQ(outside.count(is_sky, 0, 0, 50, 50), 0);
  XCloseDisplay(d);
}

TEST(LiveDisplayX11, NoDisplayIsAClearError) {
  VehicleSignals sig;
  LiveDisplayOptions o = red_body_options(DisplayTarget::window, 160, 90);
  o.x_display = ":398";  // nothing listens there
  try {
    LiveDisplayComponent live(sig.table, flat_ground(), calibration::load_cab(calibration::default_cab_path()), kEyeOffset, o);
    FAIL() << "a window on a display that does not exist was opened";
  } catch (const RuntimeFailure& e) {
    EXPECT_NE(std::string(e.what()).find(":398"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// The calibration's optional window keys: strict, with the file and line.
std::string cab_text(const std::string& extra) {
  return "eye = [0.0, 0.0, 1.2]\n"
         "[[screen]]\n"
         "name        = \"front\"\n"
         "lower_left  = [0.6, 0.35, 1.0]\n"
         "lower_right = [0.6, -0.35, 1.0]\n"
         "upper_left  = [0.6, 0.35, 1.4]\n" +
         extra;
}

InputError refusal(const std::string& extra) {
  try {
    (void)calibration::parse_cab(parse_toml_text(cab_text(extra), "bad_cab.toml"));
  } catch (const InputError& e) {
    return e;
  }
  return InputError("accepted");
}

TEST(LiveDisplayCalibration, BadDisplayOrWindowKeysAreRefusedWithFileAndLine) {
  struct Case {
    std::string line, says;
  };
  for (const Case& c : {Case{"display = \"zero\"\n", "not an X display name"}, Case{"display = 0\n", "display"},
                        Case{"window = [0, 0, 8, 100]\n", "out of range"}, Case{"window = [0, 0, 640]\n", "expected 4"},
                        Case{"window = [0.5, 0, 640, 360]\n", "whole pixels"}, Case{"window = \"0 0 640 360\"\n", "window"},
                        Case{"windw = [0, 0, 640, 360]\n", "windw"}}) {
    const InputError e = refusal(c.line);
    EXPECT_EQ(e.file(), "bad_cab.toml") << c.line << e.what();
    EXPECT_EQ(e.line(), 7) << c.line << e.what();
    EXPECT_NE(std::string(e.what()).find(c.says), std::string::npos) << c.line << e.what();
  }
  // Good ones, and none at all (CONTRACT's file) still read.
  const auto ok = calibration::parse_cab(parse_toml_text(cab_text("display = \":0.1\"\nwindow = [1920, 0, 1920, 1080]\n"), "ok.toml"));
  EXPECT_EQ(ok.screens[0].display, ":0.1");
  EXPECT_EQ(ok.screens[0].window, (std::array<int, 4>{1920, 0, 1920, 1080}));
  const auto plain = calibration::parse_cab(parse_toml_text(cab_text(""), "plain.toml"));
  EXPECT_TRUE(plain.screens[0].display.empty());
  EXPECT_FALSE(plain.screens[0].window.has_value());
}

}  // namespace

// An instructor's view live: the chase camera behind the vehicle looks at its body, which lands
// in the middle of the picture, offscreen and in a window of its own.
TEST(LiveDisplay, ChaseViewShowsTheBodyAtTheCentreOffscreenAndInAWindow) {
  auto red_near_centre = [](auto&& pixel, int w, int h) {
    int red = 0;
    for (int r = h / 3; r < 2 * h / 3; ++r)
      for (int c = w / 3; c < 2 * w / 3; ++c) {
        const std::array<int, 3> p = pixel(c, r);
        red += is_red(p[0], p[1], p[2]);
      }
    return red;
  };
  const calibration::CabDef cab = calibration::load_cab(calibration::default_cab_path());
  {
    VehicleSignals sig;
    std::mutex mutex;
    std::vector<ChannelImage> images;
    LiveDisplayOptions o = red_body_options(DisplayTarget::offscreen, 160, 90);
    o.view = ViewKind::chase;
    o.view_width = 320;
    o.view_height = 180;
    o.on_frame = [&](const LiveFrame& f) {
      std::lock_guard<std::mutex> lock(mutex);
      images = f.renderer->images();
    };
    LiveDisplayComponent live(sig.table, flat_ground(), cab, kEyeOffset, o);
    live.on_external_step(StepContext{0, 0.01, 0.01});
    ASSERT_TRUE(wait_for([&] { return live.frames_drawn() >= 2; }));
    std::lock_guard<std::mutex> lock(mutex);
    ASSERT_EQ(images.size(), 1u) << "one camera, not the cab's channels";
    const ChannelImage& img = images[0];
    ASSERT_EQ(img.width, 320);
    const int red = red_near_centre([&](int c, int r) { return std::array<int, 3>{img.pixel(c, r)[0], img.pixel(c, r)[1], img.pixel(c, r)[2]}; },
                                    img.width, img.height);
    EXPECT_GT(red, img.width * img.height / 40) << "the body is not in the middle of the chase view";
  }
  Xvfb x({"1280x720x24"});
  REQUIRE_XVFB(x);
  VehicleSignals sig;
  LiveDisplayOptions o = red_body_options(DisplayTarget::window, 160, 90);
  o.x_display = x.name();
  o.view = ViewKind::chase;
  o.view_width = 320;
  o.view_height = 180;
  LiveDisplayComponent live(sig.table, flat_ground(), cab, kEyeOffset, o);
  live.on_external_step(StepContext{0, 0.01, 0.01});
  ASSERT_TRUE(wait_for([&] { return live.frames_drawn() >= 3; })) << "no frames drawn";
  Display* d = XOpenDisplay(x.name().c_str());
  ASSERT_NE(d, nullptr);
  const Window w = find_window(d, 0, "cabsim view");
  ASSERT_NE(w, 0u) << "no window called 'cabsim view' on " << x.name();
  const Grab g = grab(d, w, 0, 0, 320, 180);
  ASSERT_EQ(g.rgb.size(), static_cast<std::size_t>(320 * 180));
  EXPECT_GT(g.count(is_red, 320 / 3, 180 / 3, 320 / 3, 180 / 3), 320 * 180 / 40);
  XCloseDisplay(d);
}
