#include "render/bench_figures.hpp"

#include <chrono>
#include <exception>

#include "calibration/cab.hpp"
#include "render/channel_renderer.hpp"
#include "sim/core/paths.hpp"
#include "sim/terrain/terrain.hpp"

namespace cabsim::render {

std::optional<double> render_frame_ms(const terrain::Terrain& terrain) {
  using Clock = std::chrono::steady_clock;
  try {
    const calibration::CabDef cab = calibration::load_cab(resolve_content_path("calibration/cab.toml"));
    ChannelRenderer renderer(cab, 640, 360);
    renderer.set_terrain(terrain.heightmap());
    double total = 0.0;
    constexpr int kFrames = 20;
    for (int f = 0; f < kFrames + 3; ++f) {  // the first frames compile shaders and upload the mesh
      Pose p;
      p.x = -100.0 + 0.3 * f;
      p.y = -80.0;
      p.z = terrain.height(p.x, p.y) + 0.9;
      const auto t0 = Clock::now();
      renderer.render_vehicle(p, Eigen::Vector3d(0.2, 0.45, 0.75));
      if (f >= 3) total += std::chrono::duration<double>(Clock::now() - t0).count() * 1e3;
    }
    return total / kFrames;
  } catch (const std::exception&) {
    return std::nullopt;  // no GL context on this machine
  }
}

}  // namespace cabsim::render
