#include "render/frame_export.hpp"

#include <cstdio>

#include "sim/core/error.hpp"

namespace cabsim::render {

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
      yaw_(signals.resolve("vehicle/yaw")) {
  if (frame_every < 1)
    throw InputError("--frame-every " + std::to_string(frame_every) + " is out of range; allowed >= 1");
  std::error_code ec;
  std::filesystem::create_directories(out_dir_, ec);
  if (ec) throw RuntimeFailure("cannot create frame directory " + out_dir_.string() + ": " + ec.message());
  renderer_ = std::make_unique<OffscreenRenderer>(cab, width, height, options.scene);
  renderer_->set_terrain(heightmap, options.material_colors);
  renderer_->set_vehicle_body(options.body);
}

FrameExportComponent::~FrameExportComponent() = default;

std::filesystem::path FrameExportComponent::frame_path(std::int64_t frame, const std::string& screen) const {
  char name[64];
  std::snprintf(name, sizeof name, "frame_%06lld", static_cast<long long>(frame));
  return out_dir_ / (mosaic_ ? std::string(name) + ".png" : std::string(name) + "_" + screen + ".png");
}

void FrameExportComponent::on_external_step(const StepContext&) {
  if (++steps_ % frame_every_ != 0) return;
  Pose p;
  p.x = signals_.value(x_);
  p.y = signals_.value(y_);
  p.z = signals_.value(z_);
  p.roll = signals_.value(roll_);
  p.pitch = signals_.value(pitch_);
  p.yaw = signals_.value(yaw_);
  renderer_->render_vehicle(p, eye_offset_);
  if (mosaic_) {
    write_png(frame_path(frames_, ""), renderer_->mosaic());
  } else {
    for (const ChannelImage& image : renderer_->images()) write_png(frame_path(frames_, image.name), image);
  }
  ++frames_;
}

}  // namespace cabsim::render
