#include "sim/terrain/cli.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>

#include <nlohmann/json.hpp>

#include "sim/core/cli_support.hpp"
#include "sim/core/error.hpp"
#include "sim/core/paths.hpp"
#include "sim/terrain/heightmap.hpp"
#include "sim/terrain/import_rdf.hpp"
#include "sim/terrain/road_tool.hpp"
#include "sim/terrain/roam.hpp"

namespace cabsim {

namespace {

using terrain::Heightmap;
using terrain::Roam;
using terrain::RoamSettings;
using terrain::RoamView;

// Defaults: the shipped training ground's height map at its own scale (content/terrains/
// training_ground.toml: 513 x 513 samples at 1 m cells, 40 m from black to white), so an installed
// cabsim has it; a driver's eye 2 m above ground.
constexpr const char* kDefaultHeightmap = "content/terrains/training_ground_height.png";
constexpr double kEyeHeight_m = 2.0;
// Pixels per radian of a cab window: 1280 px across 50 degrees. Only used to express the angular
// error bound in pixels for the reader.
constexpr double kPxPerRad = 1280.0 / (50.0 * M_PI / 180.0);

struct TerrainOptions {
  std::string heightmap;
  std::string mask;
  double cell_m = 1.0;
  double height_scale_m = 40.0;
  double max_error_rad = 0.001;
  long target_tris = 40000;
  double heading_deg = 0.0;
  bool no_cull = false;
};

struct MeshOptions : TerrainOptions {
  std::string eye;
  std::string out = "terrain.obj";
};

struct BenchOptions : TerrainOptions {
  double speed_mps = 20.0;
  long frames = 1200;
  double frame_s = 1.0 / 60.0;
  long remesh_every = 1;
};

void add_terrain_options(CLI::App* cmd, TerrainOptions& o) {
  cmd->add_option("--heightmap", o.heightmap,
                  std::string("8/16-bit greyscale PNG, (2^n+1)^2 samples (default ") + kDefaultHeightmap + ")");
  cmd->add_option("--mask", o.mask, "RGB material mask PNG of the same size (mesh: triangles grouped by colour)");
  cmd->add_option("--cell", o.cell_m, "grid spacing, m (default 1)");
  cmd->add_option("--height-scale", o.height_scale_m, "height of full white above black, m (default 40)");
  cmd->add_option("--target-tris", o.target_tris, "triangle budget (default 40000)");
  cmd->add_option("--max-error-rad", o.max_error_rad,
                  "frame variance threshold: angular error bound, rad (default 0.001 = 1.5 px of a 1280 px, 50 deg window)");
  cmd->add_option("--heading-deg", o.heading_deg, "view heading, degrees from +x (east) towards +y (default 0)");
  cmd->add_flag("--no-cull", o.no_cull, "refine everywhere, not only inside the four window frusta");
}

void check_range(const std::string& name, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi)) {
    char text[160];
    std::snprintf(text, sizeof text, "%s %g is out of range; allowed %g .. %g", name.c_str(), v, lo, hi);
    throw InputError(text);
  }
}

std::filesystem::path heightmap_path(const TerrainOptions& o) {
  return resolve_content_path(o.heightmap.empty() ? kDefaultHeightmap : o.heightmap);
}

struct LoadedTerrain {
  Heightmap map;
  terrain::RgbImage mask;
};

LoadedTerrain load(const TerrainOptions& o) {
  check_range("--cell", o.cell_m, 1e-3, 1e4);
  check_range("--height-scale", o.height_scale_m, 0.0, 1e5);
  check_range("--target-tris", static_cast<double>(o.target_tris), 2, 1e8);
  check_range("--max-error-rad", o.max_error_rad, 0.0, 10.0);
  check_range("--heading-deg", o.heading_deg, -3600.0, 3600.0);
  terrain::HeightmapDef def;
  def.cell_m = o.cell_m;
  def.height_scale_m = o.height_scale_m;
  LoadedTerrain t{terrain::load_heightmap_png(heightmap_path(o), def), {}};
  if (!o.mask.empty()) {
    t.mask = terrain::load_rgb_png(resolve_content_path(o.mask));
    if (t.mask.width != t.map.columns() || t.mask.height != t.map.rows())
      throw InputError(o.mask, 0, 0,
                       "mask is " + std::to_string(t.mask.width) + "x" + std::to_string(t.mask.height) +
                           " but the height map is " + std::to_string(t.map.columns()) + "x" +
                           std::to_string(t.map.rows()));
  }
  return t;
}

RoamSettings settings_of(const TerrainOptions& o) {
  RoamSettings s;
  s.max_triangles = static_cast<std::size_t>(o.target_tris);
  s.max_error_rad = o.max_error_rad;
  return s;
}

RoamView view_of(const TerrainOptions& o, const std::array<double, 3>& eye, double heading_rad) {
  RoamView v;
  v.eye = eye;
  if (!o.no_cull) v.frusta = terrain::cab_window_frusta(eye, heading_rad);
  return v;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void run_mesh(const MeshOptions& o) {
  const LoadedTerrain t = load(o);
  const Heightmap& map = t.map;
  std::array<double, 3> eye;
  if (o.eye.empty()) {
    const double x = map.x_of(0) + map.size_x_m() / 2, y = map.y_of(0) + map.size_y_m() / 2;
    eye = {x, y, map.height(x, y) + kEyeHeight_m};
  } else {
    const std::vector<double> e = parse_number_list(o.eye, 3, "--eye");
    eye = {e[0], e[1], e[2]};
  }
  Roam roam(map, settings_of(o));
  const RoamView view = view_of(o, eye, o.heading_deg * M_PI / 180.0);
  const auto t0 = std::chrono::steady_clock::now();
  const terrain::RoamStats st = roam.update(view);
  const double update_ms = ms_since(t0);

  std::ofstream out(o.out);
  if (!out) throw RuntimeFailure("cannot write " + o.out);
  out << "# cabsim terrain mesh: ROAM, eye " << eye[0] << " " << eye[1] << " " << eye[2] << ", " << st.triangles
      << " triangles; world coordinates, z up\n";
  // Only the vertices the mesh uses, numbered in grid order.
  const auto tris = roam.triangles();
  std::vector<std::uint32_t> index(static_cast<std::size_t>(map.columns()) * map.rows(), 0);
  for (const auto& tri : tris)
    for (auto v : tri.v) index[v] = 1;
  std::uint32_t next = 0;
  char line[128];
  for (std::size_t v = 0; v < index.size(); ++v) {
    if (!index[v]) continue;
    index[v] = ++next;
    const auto p = roam.vertex(static_cast<std::uint32_t>(v));
    std::snprintf(line, sizeof line, "v %.3f %.3f %.3f\n", p[0], p[1], p[2]);
    out << line;
  }
  if (t.mask.width > 0) {
    // Group by the mask colour under each triangle's centroid (image row 0 is the north edge).
    std::map<std::uint32_t, std::vector<std::size_t>> groups;
    for (std::size_t k = 0; k < tris.size(); ++k) {
      long c = 0, r = 0;
      for (auto v : tris[k].v) {
        c += v % map.columns();
        r += v / map.columns();
      }
      c /= 3;
      r /= 3;
      const std::size_t px = (static_cast<std::size_t>(map.rows() - 1 - r) * t.mask.width + c) * 3;
      const std::uint32_t rgb = (t.mask.rgb[px] << 16) | (t.mask.rgb[px + 1] << 8) | t.mask.rgb[px + 2];
      groups[rgb].push_back(k);
    }
    for (const auto& [rgb, ks] : groups) {
      std::snprintf(line, sizeof line, "usemtl mask_%06x\n", rgb);
      out << line;
      for (auto k : ks)
        out << "f " << index[tris[k].v[0]] << " " << index[tris[k].v[1]] << " " << index[tris[k].v[2]] << "\n";
    }
  } else {
    for (const auto& tri : tris) out << "f " << index[tri.v[0]] << " " << index[tri.v[1]] << " " << index[tri.v[2]] << "\n";
  }
  out.close();
  if (!out) throw RuntimeFailure("writing " + o.out + " failed");

  nlohmann::json j;
  j["triangles"] = st.triangles;
  j["max_error_m"] = roam.max_visible_error_m();
  j["update_ms"] = update_ms;
  j["max_error_rad"] = st.max_error_rad;
  j["max_screen_error_px"] = st.max_error_rad * kPxPerRad;
  j["eye"] = eye;
  j["out"] = o.out;
  std::cout << j.dump(2) << "\n";
}

struct Summary {
  double mean = 0, p99 = 0, max = 0;
};
Summary summarise(std::vector<double> v) {
  Summary s;
  if (v.empty()) return s;
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  std::sort(v.begin(), v.end());
  s.max = v.back();
  s.p99 = v[std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(v.size()))) - 1)];
  return s;
}

void run_bench(const BenchOptions& o) {
  check_range("--speed", o.speed_mps, 0.0, 1000.0);
  check_range("--frames", static_cast<double>(o.frames), 2, 1e6);
  check_range("--frame-s", o.frame_s, 1e-4, 1.0);
  check_range("--remesh-every", static_cast<double>(o.remesh_every), 0, 1e6);
  const LoadedTerrain t = load(o);
  const Heightmap& map = t.map;
  // The course: a circle around the map's centre with a radius of 35 % of its side, driven
  // counter-clockwise at --speed with the driver's eye 2 m above the ground, looking along it.
  const double cx = map.x_of(0) + map.size_x_m() / 2, cy = map.y_of(0) + map.size_y_m() / 2;
  const double radius = 0.35 * std::min(map.size_x_m(), map.size_y_m());
  const double heading0 = o.heading_deg * M_PI / 180.0;
  const auto view_at = [&](long frame) {
    const double angle = heading0 + o.speed_mps * o.frame_s * static_cast<double>(frame) / radius;
    const double x = cx + radius * std::cos(angle), y = cy + radius * std::sin(angle);
    return view_of(o, {x, y, map.height(x, y) + kEyeHeight_m}, angle + M_PI / 2);
  };

  Roam roam(map, settings_of(o));
  Roam fresh(map, settings_of(o));
  auto t0 = std::chrono::steady_clock::now();
  roam.update(view_at(0));  // the first view builds the mesh from the two roots
  const double initial_ms = ms_since(t0);
  std::vector<double> update_ms, remesh_ms;
  double tris = 0.0, worst_error = 0.0;
  std::size_t changed = 0;
  for (long f = 1; f < o.frames; ++f) {
    const RoamView v = view_at(f);
    t0 = std::chrono::steady_clock::now();
    const terrain::RoamStats st = roam.update(v);
    update_ms.push_back(ms_since(t0));
    tris += static_cast<double>(st.triangles);
    worst_error = std::max(worst_error, st.max_error_rad);
    changed += roam.changes().added.size() + roam.changes().removed.size();
    if (o.remesh_every > 0 && f % o.remesh_every == 0) {
      // The comparison: the same view meshed from scratch (everything merged, then refined).
      t0 = std::chrono::steady_clock::now();
      fresh.reset();
      fresh.update(v);
      remesh_ms.push_back(ms_since(t0));
    }
  }
  const Summary u = summarise(update_ms), r = summarise(remesh_ms);
  nlohmann::json j;
  j["frames"] = o.frames;
  j["mean_ms"] = u.mean;
  j["p99_ms"] = u.p99;
  j["max_ms"] = u.max;
  j["triangles_mean"] = tris / static_cast<double>(update_ms.size());
  j["remesh_mean_ms"] = remesh_ms.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.mean);
  j["remesh_p99_ms"] = remesh_ms.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.p99);
  j["remesh_frames"] = remesh_ms.size();
  j["speedup"] = (remesh_ms.empty() || u.mean <= 0.0) ? nlohmann::json(nullptr) : nlohmann::json(r.mean / u.mean);
  j["initial_ms"] = initial_ms;
  j["max_error_rad"] = worst_error;
  j["max_screen_error_px"] = worst_error * kPxPerRad;
  j["changed_triangles_per_frame"] = static_cast<double>(changed) / static_cast<double>(update_ms.size());
  j["speed_mps"] = o.speed_mps;
  j["frame_s"] = o.frame_s;
  j["target_tris"] = o.target_tris;
  std::cout << j.dump(2) << "\n";
}

struct RoadOptions {
  std::string axis;
  std::string rdf;
  std::string patch;
  double cell_m = 0.25;
  double margin_m = 2.0;
  int lateral = 3;
  std::string surface = "asphalt_dry";
};

void run_road(const RoadOptions& o) {
  if (o.rdf.empty() && o.patch.empty()) throw InputError("cabsim road: give --rdf, --patch or both");
  const auto t0 = std::chrono::steady_clock::now();
  const auto axis = terrain::load_road_axis_csv(o.axis);
  terrain::RoadMeshOptions mo;
  mo.lateral_points = o.lateral;
  mo.surface = o.surface;
  terrain::SurfaceMesh mesh = terrain::road_mesh(axis, mo, o.axis);
  double length = 0.0;
  for (std::size_t i = 1; i < axis.size(); ++i) length += std::hypot(axis[i].x_m - axis[i - 1].x_m, axis[i].y_m - axis[i - 1].y_m);
  nlohmann::json j;
  j["axis_points"] = axis.size();
  j["length_m"] = length;
  j["nodes"] = mesh.vertices.size();
  j["elements"] = mesh.triangles.size();
  if (!o.rdf.empty()) {
    terrain::write_rdf_3d(o.rdf, mesh, "cabsim road from " + std::filesystem::path(o.axis).filename().string());
    j["rdf"] = o.rdf;
  }
  if (!o.patch.empty()) {
    const terrain::StaticSurface surface(std::move(mesh));
    terrain::RoadPatchOptions po;
    po.cell_m = o.cell_m;
    po.margin_m = o.margin_m;
    const terrain::RoadPatchFiles f = terrain::write_road_patch(surface, o.patch, po, o.surface);
    j["patch"] = {{"toml", f.toml.string()},        {"height_png", f.height_png.string()},
                  {"mask_png", f.mask_png.string()}, {"columns", f.columns},
                  {"rows", f.rows},                  {"cell_m", o.cell_m},
                  {"origin_m", {f.origin_x_m, f.origin_y_m}}, {"height_offset_m", f.height_offset_m},
                  {"height_scale_m", f.height_scale_m}};
  }
  j["ms"] = ms_since(t0);
  std::cout << j.dump(2) << "\n";
}

}  // namespace

void register_terrain_commands(CLI::App& app) {
  auto road = std::make_shared<RoadOptions>();
  CLI::App* rc = app.add_subcommand(
      "road",
      "road-survey converter: measured axis CSV (x_m,y_m,z_m,cross_slope_pct,width_m[,mu] or s_m,z_m,cross_slope_pct,"
      "width_m[,mu]; '#' comments; cross_slope_pct > 0 lifts the left edge) -> Adams RDF 3D road and/or terrain patch "
      "(PREFIX.toml + PREFIX_height.png 16-bit + PREFIX_mask.png); prints JSON");
  rc->add_option("--axis", road->axis, "road axis CSV (see above)")->required();
  rc->add_option("--rdf", road->rdf, "Adams road file to write ([UNITS] metre, [MODEL] METHOD '3D', [NODES], [ELEMENTS] with mu)");
  rc->add_option("--patch", road->patch, "terrain patch to write: PREFIX.toml, PREFIX_height.png, PREFIX_mask.png");
  rc->add_option("--cell", road->cell_m, "patch grid spacing, m (default 0.25)");
  rc->add_option("--margin", road->margin_m, "ground around the road in the patch, m (default 2)");
  rc->add_option("--lateral", road->lateral, "mesh points across the road, edges included (default 3: edges and axis)");
  rc->add_option("--surface", road->surface, "surface name of the road in the patch's mask table (default asphalt_dry)");
  rc->callback([road] { run_road(*road); });

  CLI::App* terrain = app.add_subcommand("terrain", "terrain tools: ROAM mesh and benchmark");
  terrain->require_subcommand(1);

  auto mesh = std::make_shared<MeshOptions>();
  CLI::App* m = terrain->add_subcommand("mesh", "write the converged ROAM mesh for one eye point as OBJ and print JSON");
  add_terrain_options(m, *mesh);
  m->add_option("--eye", mesh->eye, "eye x,y,z in world metres (default: map centre, 2 m above ground)");
  m->add_option("--out", mesh->out, "OBJ file to write (default terrain.obj)");
  m->callback([mesh] { run_mesh(*mesh); });

  auto bench = std::make_shared<BenchOptions>();
  CLI::App* b = terrain->add_subcommand(
      "bench", "fly the eye along a circular course; ROAM update time against a full re-mesh of each view (JSON)");
  add_terrain_options(b, *bench);
  b->add_option("--speed", bench->speed_mps, "eye speed along the course, m/s (default 20)");
  b->add_option("--frames", bench->frames, "frames to run (default 1200)");
  b->add_option("--frame-s", bench->frame_s, "time between frames, s (default 1/60)");
  b->add_option("--remesh-every", bench->remesh_every, "re-mesh from scratch every N frames for the comparison, 0 = never (default 1)");
  b->callback([bench] { run_bench(*bench); });
}

}  // namespace cabsim
