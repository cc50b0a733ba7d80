#pragma once
// OpenCRG road files (.crg): a curved regular grid of heights along a reference line.
// u runs along the reference line, v across it (positive to the left). The header blocks are
// $CT (comment), $ROAD_CRG (reference line start/end/increment, long-section positions, start
// heading, slope, banking, map offsets), $KD_Definition (channels: a virtual U channel with its
// start and increment, D channels for the reference line's heading phi, slope and banking and
// one per long section); $ROAD_CRG_OPTS is accepted and not applied; $ROAD_CRG_MODS and include
// files are refused. Data formats: LRFI and LDFI (text, 10- and 20-character fields) and KRBI
// and KDBI (big-endian float32 / float64 records, padded to 80 bytes). The ../shared/data roads
// use LRFI (handmade_curved_banked_sloped.crg) and KRBI (Horstwalde, detrended_rms_course_2in).
#include <filesystem>
#include <string>
#include <vector>

#include "sim/terrain/static_surface.hpp"

namespace cabsim::terrain {

class CrgRoad {
public:
  std::string file;
  std::string data_format;  // "LRFI", "LDFI", "KRBI", "KDBI"
  double u_start_m = 0.0, u_end_m = 0.0, u_increment_m = 1.0;
  std::vector<double> v_m;  // long-section positions, right (negative) to left
  int nu = 0;
  // Per u sample i. phi and slope belong to the interval (i-1, i) as OpenCRG defines them
  // (index 0 repeats index 1); x, y, z are the reference line's samples after the map offset.
  std::vector<double> x_m, y_m, z_m, phi_rad, banking, slope;
  std::vector<float> grid_m;  // nu * v_m.size(), one row per u, missing values filled
  int missing_filled = 0;     // how many missing (NaN) grid values were filled
  double offset_x_m = 0.0, offset_y_m = 0.0, offset_z_m = 0.0, offset_phi_rad = 0.0;

  int nv() const { return static_cast<int>(v_m.size()); }
  // Road height at (u, v), clamped to the grid: grid height + reference-line z + banking * v,
  // bilinear between samples.
  double height_uv(double u, double v) const;
  // World x, y of (u, v): along the piecewise-straight reference line, v to its left.
  void world_xy(double u, double v, double& x, double& y) const;
  // Heading of the reference line at u (interval heading, offset included).
  double heading_at(double u) const;

private:
  double interval(double u, int& i) const;
};

CrgRoad load_crg(const std::filesystem::path& file);

// The grid as a world-space mesh, one vertex per grid sample, two triangles per cell.
SurfaceMesh crg_mesh(const CrgRoad& road, const std::string& surface = "asphalt_dry");

}  // namespace cabsim::terrain
