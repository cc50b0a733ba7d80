#pragma once
// Frame export: every N external steps, the driver's view through every screen of the cab,
// one PNG per channel: DIR/frame_NNNNNN_<screen>.png, NNNNNN the export's frame number (0, 1,
// 2, ...; frame k is taken at external step (k+1)*N). Rendered offscreen on EGL.
//
// Reads vehicle/x, vehicle/y, vehicle/z (world: x east, y north, z up) and vehicle/roll,
// vehicle/pitch, vehicle/yaw (ISO 8855 vehicle frame, R = Rz(yaw) Ry(pitch) Rx(roll), yaw from
// east) from the signal table; writes nothing back. The cab's eye is fixed in the vehicle frame
// at eye_offset from the CG; the cab file's own coordinates are moved so that its eye lands there.
#include <filesystem>
#include <memory>
#include <optional>

#include "calibration/cab.hpp"
#include "render/offscreen_renderer.hpp"
#include "sim/core/game_manager.hpp"
#include "sim/core/signals.hpp"
#include "sim/terrain/heightmap.hpp"

namespace cabsim::render {

struct FrameExportOptions {
  const terrain::RgbImage* material_colors = nullptr;  // colour over the heightmap, or none
  VehicleBody body;
  SceneSettings scene;
  bool mosaic = false;  // true: one DIR/frame_NNNNNN.png with the channels side by side instead
};

class FrameExportComponent : public cabsim::Component {
public:
  // Throws InputError when a vehicle signal is missing or frame_every < 1; RuntimeFailure when
  // there is no GL context or the directory cannot be made.
  FrameExportComponent(const SignalTable& signals, const terrain::Heightmap& heightmap,
                       const calibration::CabDef& cab, std::filesystem::path out_dir, int frame_every, int width,
                       int height, const Eigen::Vector3d& eye_offset, const FrameExportOptions& options = {});
  ~FrameExportComponent() override;

  void on_external_step(const StepContext& ctx) override;

  std::int64_t frames_written() const { return frames_; }
  const OffscreenRenderer& renderer() const { return *renderer_; }
  // The path of channel `screen` of frame `frame` (mosaic: screen is ignored).
  std::filesystem::path frame_path(std::int64_t frame, const std::string& screen) const;

private:
  const SignalTable& signals_;
  std::filesystem::path out_dir_;
  int frame_every_;
  Eigen::Vector3d eye_offset_;
  bool mosaic_;
  SignalId x_, y_, z_, roll_, pitch_, yaw_;
  std::unique_ptr<OffscreenRenderer> renderer_;
  std::int64_t steps_ = 0;
  std::int64_t frames_ = 0;
};

}  // namespace cabsim::render
