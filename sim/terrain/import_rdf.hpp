#pragma once
// Adams road data files (.rdf, TeimOrbit syntax: [SECTION]s, KEY = value, `$` comments,
// `{ column ... }` table headers and `(XZ_DATA)` blocks).
// - METHOD '3D': [NODES] (NUMBER_OF_NODES, `{ node x_value y_value z_value }`) and [ELEMENTS]
//   (NUMBER_OF_ELEMENTS, `{ node_1 node_2 node_3 mu }`): a triangle mesh, MU per element.
// - METHOD '2D', ROAD_TYPE 'poly_line': (XZ_DATA) rows `x z_left z_right` along the road's x
//   axis, laid out `width_2d_m` wide (right profile at y = -width/2, left at +width/2).
// [UNITS] LENGTH and ANGLE are honoured; [PARAMETERS] MU scales every element's friction,
// OFFSET lifts the road and ROTATION_ANGLE_XY_PLANE turns it about z (positive x towards y).
#include <filesystem>
#include <string>

#include "sim/terrain/static_surface.hpp"

namespace cabsim::terrain {

struct RdfOptions {
  double width_2d_m = 10.0;
  std::string surface = "asphalt_dry";
};

SurfaceMesh load_rdf(const std::filesystem::path& file, const RdfOptions& options = {});

// Writes a mesh as an Adams 3D road file in metres, MU per element from triangle_friction.
void write_rdf_3d(const std::filesystem::path& file, const SurfaceMesh& mesh, const std::string& comment);

}  // namespace cabsim::terrain
