#include "render/frame_export.hpp"

#include <cmath>
#include <cstdio>

#include "sim/core/error.hpp"

namespace cabsim::render {

void FrameExportComponent::declare_free_view_signals(SignalTable& signals) {
  // One free camera per session, however many views fly it (the frames and the live display):
  // the first asks for it, the others find it declared.
  if (signals.find(kFreeViewSignals[0])) return;
  const double initial[5] = {0.0, 0.0, 40.0, 0.0, -0.35};
  for (int k = 0; k < 5; ++k) {
    const bool angle = k >= 3;
    signals.add(kFreeViewSignals[k], SignalSpec{.unit = angle ? "rad" : "m", .access = SignalAccess::writable,
                                         .min = angle ? -10.0 : -1e6, .max = angle ? 10.0 : 1e6, .initial = initial[k],
                                         .description = "free camera pose (render views)"});
  }
}

FrameExportComponent::FrameExportComponent(const SignalTable& signals, const terrain::Heightmap& heightmap,
                                           const calibration::CabDef& cab, std::filesystem::path out_dir,
                                           int frame_every, int width, int height, const Eigen::Vector3d& eye_offset,
                                           const FrameExportOptions& options)
    : out_dir_(std::move(out_dir)),
      frame_every_(frame_every),
      mosaic_(options.mosaic),
      reader_(signals, options.objects.size(), options.wheels, options.view == "free",
              options.remote_vehicles ? *options.remote_vehicles : no_remote_vehicles(), options.vehicle_models) {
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
  drawer_.emplace(view_, options.rig, options.body, eye_offset);
  if (!out_dir_.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(out_dir_, ec);
    if (ec) throw RuntimeFailure("cannot create frame directory " + out_dir_.string() + ": " + ec.message());
  }
  if (view_ == ViewKind::driver) {
    renderer_ = std::make_unique<ChannelRenderer>(cab, width, height, options.scene);
  } else {
    CameraView v;
    v.name = options.view;
    v.width = 2 * width;
    v.height = 2 * height;
    renderer_ = std::make_unique<ChannelRenderer>(v, options.scene);
  }
  renderer_->set_terrain(heightmap, options.material_colors);
  renderer_->set_deformation(options.deformation);
  renderer_->set_objects(options.objects);
  renderer_->set_wheels(options.wheels);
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

void FrameExportComponent::on_external_step(const StepContext& ctx) {
  ++steps_;
  reader_.advance(ctx);
  const bool png = !out_dir_.empty() && steps_ % frame_every_ == 0;
  const bool video = video_ && steps_ % video_every_ == 0;
  if (!png && !video) return;
  reader_.read(ctx.time_s, state_);
  drawer_->draw(*renderer_, state_);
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
