#include "render/frame_export.hpp"

#include <cmath>
#include <cstdio>

#include "sim/core/error.hpp"

namespace cabsim::render {

namespace {
// $CABOUT's lamp bits (CONTRACT) and the cab buttons they come from (sim/core/driver_input.hpp).
constexpr unsigned kButtonHandbrake = 1u << 0, kButtonIndicatorLeft = 1u << 4, kButtonIndicatorRight = 1u << 5;
constexpr const char* kFreeView[5] = {"view/free/x", "view/free/y", "view/free/z", "view/free/yaw", "view/free/pitch"};
}  // namespace

void FrameExportComponent::declare_free_view_signals(SignalTable& signals) {
  const double initial[5] = {0.0, 0.0, 40.0, 0.0, -0.35};
  for (int k = 0; k < 5; ++k) {
    const bool angle = k >= 3;
    signals.add(kFreeView[k], SignalSpec{.unit = angle ? "rad" : "m", .access = SignalAccess::writable,
                                         .min = angle ? -10.0 : -1e6, .max = angle ? 10.0 : 1e6, .initial = initial[k],
                                         .description = "free camera pose (render views)"});
  }
}

FrameExportComponent::FrameExportComponent(const SignalTable& signals, const terrain::Heightmap& heightmap,
                                           const calibration::CabDef& cab, std::filesystem::path out_dir,
                                           int frame_every, int width, int height, const Eigen::Vector3d& eye_offset,
                                           const FrameExportOptions& options)
    : signals_(signals),
      out_dir_(std::move(out_dir)),
      frame_every_(frame_every),
      eye_offset_(eye_offset),
      mosaic_(options.mosaic),
      x_(signals.resolve("vehicle/x")),
      y_(signals.resolve("vehicle/y")),
      z_(signals.resolve("vehicle/z")),
      roll_(signals.resolve("vehicle/roll")),
      pitch_(signals.resolve("vehicle/pitch")),
      yaw_(signals.resolve("vehicle/yaw")),
      rig_(options.rig),
      body_(options.body) {
  if (frame_every < 1)
    throw InputError("--frame-every " + std::to_string(frame_every) + " is out of range; allowed >= 1");
  if (!parse_view_kind(options.view, view_)) {
    std::string names;
    for (std::size_t i = 0; i < cab.screens.size(); ++i) {
      if (cab.screens[i].name == options.view) screen_ = static_cast<int>(i);
      names += ", " + cab.screens[i].name;
    }
    if (screen_ < 0)
      throw InputError("--view '" + options.view + "' is unknown; allowed driver, chase, fixed, free" + names);
  }
  if (view_ == ViewKind::free)
    for (int k = 0; k < 5; ++k) free_[k] = signals.resolve(kFreeView[k]);
  speed_ = signals.find("vehicle/speed");
  rpm_ = signals.find("engine/rpm");
  gear_ = signals.find("driveline/gear");
  buttons_ = signals.find("input/buttons");
  abs_ = signals.find("brakes/abs_active");
  oil_ = signals.find("engine/oil_pressure_low");
  fault_ = signals.find("engine/fault");
  motion_state_ = signals.find("motion/state");
  visibility_ = signals.find("weather/visibility_m");
  time_of_day_ = signals.find("weather/time_of_day_h");
  if (!out_dir_.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(out_dir_, ec);
    if (ec) throw RuntimeFailure("cannot create frame directory " + out_dir_.string() + ": " + ec.message());
  }
  if (view_ == ViewKind::driver) {
    renderer_ = std::make_unique<OffscreenRenderer>(cab, width, height, options.scene);
  } else {
    CameraView v;
    v.name = options.view;
    v.width = 2 * width;
    v.height = 2 * height;
    renderer_ = std::make_unique<OffscreenRenderer>(v, options.scene);
  }
  renderer_->set_terrain(heightmap, options.material_colors);
  renderer_->set_deformation(options.deformation);
  renderer_->set_objects(options.objects);
  for (std::size_t i = 0; i < options.objects.size(); ++i) {
    const std::string p = "object/" + std::to_string(i) + "/";
    auto id = [&](const char* name) { return signals.resolve(p + name); };
    objects_.push_back({id("x"), id("y"), id("z"), id("yaw"), id("pitch"), id("roll"), id("enabled")});
  }
  object_poses_.resize(objects_.size());
  renderer_->set_vehicle_body(options.body);
  if (options.hud || view_ != ViewKind::driver) renderer_->set_hud(true, options.hud_settings);
  if (!options.video_file.empty()) open_video(options);
}

void FrameExportComponent::open_video(const FrameExportOptions& o) {
  if (o.video_every < 1)
    throw InputError("video frame every " + std::to_string(o.video_every) + " external steps is out of range; allowed >= 1");
  const Seconds step = seconds_fraction(o.external_step_s, "external step");
  video_every_ = o.video_every;
  video_period_ = Seconds{step.num * o.video_every, step.den};
  const ChannelImage& probe = exported_image();
  video_ = std::make_unique<VideoWriter>(o.video_file, probe.width, probe.height, video_period_);
}

void FrameExportComponent::finish_video() {
  if (video_) video_->finish();
}

FrameExportComponent::~FrameExportComponent() = default;

std::filesystem::path FrameExportComponent::frame_path(std::int64_t frame, const std::string& screen) const {
  char name[64];
  std::snprintf(name, sizeof name, "frame_%06lld", static_cast<long long>(frame));
  const bool one_image = mosaic_ || view_ != ViewKind::driver || screen_ >= 0;
  return out_dir_ / (one_image ? std::string(name) + ".png" : std::string(name) + "_" + screen + ".png");
}

const ChannelImage& FrameExportComponent::exported_image() {
  if (screen_ >= 0) return renderer_->images()[screen_];
  if (view_ != ViewKind::driver) return renderer_->images()[0];
  mosaic_image_ = renderer_->mosaic();
  return mosaic_image_;
}

Instruments FrameExportComponent::read_instruments() const {
  Instruments in;
  in.speed_mps = read(speed_);
  in.rpm = read(rpm_);
  const double gear = read(gear_);
  in.gear = std::isfinite(gear) ? static_cast<int>(std::lround(gear)) : 0;
  const double b = read(buttons_);
  const unsigned buttons = std::isfinite(b) && b >= 0 ? static_cast<unsigned>(b) : 0u;
  auto lamp = [&](bool on, int bit) { in.lamps |= on ? (1u << bit) : 0u; };
  lamp(buttons & kButtonIndicatorLeft, 0);
  lamp(buttons & kButtonIndicatorRight, 1);
  lamp(buttons & kButtonHandbrake, 2);
  lamp(read(abs_) != 0.0, 3);
  lamp(read(oil_) != 0.0, 4);
  lamp(read(fault_) != 0.0, 5);
  lamp(read(motion_state_) == 2.0, 6);  // CBMP state 2: engaged
  return in;
}

void FrameExportComponent::pose_objects() {
  if (objects_.empty()) return;
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    const ObjectSignals& o = objects_[i];
    ObjectPose& pose = object_poses_[i];
    pose.pose = {signals_.value(o.x), signals_.value(o.y), signals_.value(o.z),
                 signals_.value(o.roll), signals_.value(o.pitch), signals_.value(o.yaw)};
    pose.visible = signals_.value(o.enabled) != 0.0;
  }
  renderer_->set_object_poses(object_poses_);
}

void FrameExportComponent::draw(const Pose& p) {
  renderer_->set_instruments(read_instruments());
  pose_objects();
  if (visibility_) renderer_->set_visibility(signals_.value(*visibility_));
  if (time_of_day_) renderer_->set_time_of_day(signals_.value(*time_of_day_));
  if (view_ == ViewKind::driver) {
    renderer_->render_vehicle(p, eye_offset_);
    return;
  }
  const Eigen::Isometry3d body = world_from_vehicle(p);
  const Eigen::Vector3d target = body * body_.center;
  Eigen::Isometry3d camera;
  if (view_ == ViewKind::chase) {
    camera = chase_camera(p, target, rig_);
  } else if (view_ == ViewKind::fixed) {
    if (!fixed_post_) {  // placed once, from the first pose it sees, then it only turns
      Pose level = p;
      level.roll = level.pitch = 0.0;
      fixed_post_ = world_from_vehicle(level) * rig_.fixed_offset_m;
    }
    camera = look_at(*fixed_post_, target);
  } else {
    auto v = [&](int k) { return signals_.value(free_[k]); };
    camera = free_camera(v(0), v(1), v(2), v(3), v(4));
  }
  renderer_->render_camera(camera, body);
}

void FrameExportComponent::on_external_step(const StepContext& ctx) {
  ++steps_;
  const bool png = !out_dir_.empty() && steps_ % frame_every_ == 0;
  const bool video = video_ && steps_ % video_every_ == 0;
  if (!png && !video) return;
  Pose p;
  p.x = signals_.value(x_);
  p.y = signals_.value(y_);
  p.z = signals_.value(z_);
  p.roll = signals_.value(roll_);
  p.pitch = signals_.value(pitch_);
  p.yaw = signals_.value(yaw_);
  draw(p);
  if (video) {
    // The frame's time is the simulation's: a whole number of frame periods.
    const double periods = ctx.time_s / video_period_.value();
    video_->write(exported_image().rgb.data(), std::llround(periods));
  }
  if (!png) return;
  if (mosaic_ || view_ != ViewKind::driver || screen_ >= 0) {
    write_png(frame_path(frames_, ""), exported_image());
  } else {
    for (const ChannelImage& image : renderer_->images()) write_png(frame_path(frames_, image.name), image);
  }
  ++frames_;
}

}  // namespace cabsim::render
