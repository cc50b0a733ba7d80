// Benchmark (not a test): four channels of the default cab over a real terrain, rendered and
// read back offscreen through EGL. Prints one JSON line per terrain mode with render_frame_ms
// (mean wall time), p50/p99/max, cpu_ms (mean CPU time of the process a frame) and the mean of each part of the frame (terrain LOD update, OSG frame = cull,
// draw and read-back, copy into the images).
// --roam both (default) measures the grid mesh (every k-th height, at most --grid a side, the
// renderer before ROAM) and the ROAM mesh in the same run, on the same path.
// Usage: bench_render [--width 640] [--height 360] [--frames 60] [--grid 513] [--roam 0|1|both]
//                     [--budget TRIANGLES] [--error-px PX] [--heightmap PNG] [--body 0|1] [--png FILE]
//                     [--ruts 0|1] [--cones N] [--remotes N] [--mask PNG]
// --ruts 1: a deformable ground whose four wheel tracks are pressed along the path before each
// frame (as a driving vehicle presses them), drawn as the fine rut meshes; --cones N: N cones
// along the path ahead; --remotes N: N remote vehicles (a four-wheeled body, the classroom's
// other cabs) driving the path 12, 24, ... m ahead, wheels steered and spinning. Their cost is
// in render_frame_ms (pressing is not). --mask PNG: that
// material colour image (e.g. content/terrains/training_ground_mask.png) stretched over the
// map: the ground textured by material, with its detail.
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <numeric>
#include <string>
#include <vector>

#include "calibration/cab.hpp"
#include "render/channel_renderer.hpp"
#include "sim/core/error.hpp"
#include "sim/terrain/deformation.hpp"

using namespace cabsim;

// CPU time of the whole process (all of llvmpipe's threads): on a shared machine it varies far
// less than wall time.
static double process_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

int main(int argc, char** argv) {
  int width = 640, height = 360, frames = 60, grid = 513, body = 1;
  std::string roam = "both";
  int budget = 0;        // ROAM triangle budget; 0: the renderer's default
  int ruts = 0, cones = 0, remotes = 0;
  double error_px = 0;   // ROAM error threshold in pixels; 0: the renderer's default
  std::string png;  // --png FILE: the last frame as a mosaic, to look at
  std::string mask;
  std::string heightmap = std::string(CABSIM_SAMPLE_DATA) + "/heightmaps/ps_height_1k.png";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--width") width = std::atoi(argv[i + 1]);
    else if (k == "--height") height = std::atoi(argv[i + 1]);
    else if (k == "--frames") frames = std::atoi(argv[i + 1]);
    else if (k == "--grid") grid = std::atoi(argv[i + 1]);
    else if (k == "--heightmap") heightmap = argv[i + 1];
    else if (k == "--body") body = std::atoi(argv[i + 1]);
    else if (k == "--png") png = argv[i + 1];
    else if (k == "--roam") roam = argv[i + 1];
    else if (k == "--budget") budget = std::atoi(argv[i + 1]);
    else if (k == "--error-px") error_px = std::atof(argv[i + 1]);
    else if (k == "--ruts") ruts = std::atoi(argv[i + 1]);
    else if (k == "--cones") cones = std::atoi(argv[i + 1]);
    else if (k == "--remotes") remotes = std::atoi(argv[i + 1]);
    else if (k == "--mask") mask = argv[i + 1];
    else {
      std::cerr << "bench_render: unknown option " << k << "\n";
      return 2;
    }
  }
  try {
    const calibration::CabDef cab = calibration::load_cab(calibration::default_cab_path());
    terrain::HeightmapDef def;
    def.cell_m = 2.0;
    def.height_scale_m = 120.0;
    const terrain::Heightmap hm = terrain::load_heightmap_png(heightmap, def);
    terrain::RgbImage colors;
    if (!mask.empty()) colors = terrain::load_rgb_png(mask);
    for (const int use_roam : {0, 1}) {
    if ((roam == "0" && use_roam) || (roam == "1" && !use_roam)) continue;
    render::SceneSettings settings;
    settings.max_terrain_grid = grid;
    settings.use_roam = use_roam != 0;
    if (budget > 0) settings.roam_max_triangles = static_cast<std::size_t>(budget);
    if (error_px > 0) settings.terrain_error_px = error_px;
    render::ChannelRenderer renderer(cab, width, height, settings);
    renderer.set_terrain(hm, mask.empty() ? nullptr : &colors);
    render::VehicleBody vb;
    vb.visible = body != 0;
    renderer.set_vehicle_body(vb);
    std::vector<double> ms;
    double lod = 0, osg_frame = 0, copy = 0, cpu = 0;
    const double cx = hm.size_x_m() / 2, cy = hm.size_y_m() / 2;
    terrain::DeformationLayer layer(terrain::DeformationSettings{}, [](double, double) { return true; });
    if (ruts) renderer.set_deformation(&layer);
    std::vector<render::SceneObject> objects(static_cast<std::size_t>(std::max(0, cones)));
    std::vector<render::ObjectPose> object_poses;
    for (int k = 0; k < cones; ++k) {  // spread along the path driven, 2 m inside the circle
      const double a = 0.03 + 0.01 * (frames + 3) * k / cones;
      render::Pose p{cx + 298 * std::cos(a), cy + 298 * std::sin(a), 0, 0, 0, 0};
      p.z = hm.height(p.x, p.y) + 0.125;
      object_poses.push_back({p, true});
    }
    renderer.set_objects(objects);
    if (cones > 0) renderer.set_object_poses(object_poses);
    // The remote vehicles' one kind: a 4.6 m body over four wheels (a light utility vehicle's).
    std::vector<render::VehicleModel> models = {render::unknown_vehicle_model(), {}};
    for (int w = 0; w < 4; ++w) {
      render::WheelDef d;
      d.center_m = Eigen::Vector3d(w < 2 ? 1.689 : -1.689, w % 2 ? -0.91 : 0.91, -0.43);
      d.radius_m = 0.47;
      d.width_m = 0.32;
      models[1].wheels.push_back(d);
    }
    models[1].body.center = Eigen::Vector3d(0, 0, 0.35);
    models[1].body.size = Eigen::Vector3d(4.6, 2.2, 1.4);
    render::raise_body_above_wheels(models[1].body, models[1].wheels);
    std::vector<render::RemotePose> remote_poses(static_cast<std::size_t>(std::max(0, remotes)));
    for (int f = 0; f < frames + 3; ++f) {
      // Drive a circle over the terrain, 2 m above it.
      const double a = 0.01 * f;
      render::Pose p;
      p.x = cx + 300 * std::cos(a);
      p.y = cy + 300 * std::sin(a);
      p.z = hm.height(p.x, p.y) + 0.8;
      p.yaw = a + 1.5707963;
      if (ruts)  // the four wheels' tracks over the 3 m since the last frame
        for (const double side : {-0.8, 0.8})
          for (const double along : {-1.4, 1.4}) {
            terrain::WheelPatch w;
            w.x = p.x + along * std::cos(p.yaw) - side * std::sin(p.yaw) - 1.5 * std::cos(p.yaw);
            w.y = p.y + along * std::sin(p.yaw) + side * std::cos(p.yaw) - 1.5 * std::sin(p.yaw);
            w.heading_rad = p.yaw;
            w.length_m = 3.0;
            w.width_m = 0.3;
            w.depth_m = 0.06;
            layer.press(w, 1.0);
          }
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = process_cpu_ms();
      for (std::size_t k = 0; k < remote_poses.size(); ++k) {  // ahead on the circle
        render::RemotePose& r = remote_poses[k];
        const double b = a + 12.0 * (k + 1) / 300.0;
        r.kind = 1;
        r.gone = false;
        r.pose = {cx + 300 * std::cos(b), cy + 300 * std::sin(b), 0, 0, 0, b + 1.5707963};
        r.pose.z = hm.height(r.pose.x, r.pose.y) + 0.9;
        r.wheels.assign(4, render::WheelPose{0.05, 0.3 * f, 0.0});
      }
      if (remotes > 0) renderer.set_remote_vehicles(models, remote_poses);
      renderer.render_vehicle(p, Eigen::Vector3d(0.5, 0.4, 1.2));
      const double c1 = process_cpu_ms();
      const auto t1 = std::chrono::steady_clock::now();
      if (f < 3) continue;  // 3 warm-up frames
      ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      lod += renderer.last_frame_times().lod_ms / frames;
      osg_frame += renderer.last_frame_times().frame_ms / frames;
      copy += renderer.last_frame_times().copy_ms / frames;
      cpu += (c1 - c0) / frames;
    }
    if (!png.empty()) render::write_png(png, renderer.mosaic());
    std::vector<double> sorted = ms;
    std::sort(sorted.begin(), sorted.end());
    const double mean = std::accumulate(ms.begin(), ms.end(), 0.0) / ms.size();
    auto pct = [&](double q) { return sorted[std::min(sorted.size() - 1, static_cast<std::size_t>(q * sorted.size()))]; };
    std::cout << "{\"terrain\": \"" << (renderer.terrain_from_roam() ? "roam" : "grid") << "\", \"channels\": " << renderer.images().size() << ", \"width\": " << width << ", \"height\": " << height
              << ", \"frames\": " << ms.size() << ", \"terrain_triangles\": " << renderer.terrain_triangles()
              << ", \"rut_triangles\": " << renderer.rut_triangles() << ", \"cones\": " << cones << ", \"remotes\": " << remotes << ", \"mask\": \"" << mask << "\""
              << ", \"render_frame_ms\": " << mean << ", \"p50_ms\": " << pct(0.5) << ", \"p99_ms\": " << pct(0.99)
              << ", \"max_ms\": " << sorted.back() << ", \"lod_ms\": " << lod
              << ", \"osg_frame_ms\": " << osg_frame << ", \"copy_ms\": " << copy << ", \"cpu_ms\": " << cpu << ", \"renderer\": \"" << renderer.gl_renderer() << "\"}\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "bench_render: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
