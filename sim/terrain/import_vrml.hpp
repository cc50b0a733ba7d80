#pragma once
// VRML 2.0 (VRML97) terrain: the geometry of every Shape under the scene's grouping nodes
// (Group, Transform with translation/rotation/scale/center/scaleOrientation, Collision, Anchor,
// Billboard, Switch's chosen child, LOD's first level), from ElevationGrid and IndexedFaceSet
// (convex polygons fan-triangulated, `convex FALSE` ones ear-clipped; faces of fewer than three
// indices are skipped as VRML allows).
// Plain or gzip-compressed (read through zlib, which passes plain files through). PROTO,
// EXTERNPROTO and ROUTE are parsed and skipped; Inline files are not followed.
#include <filesystem>
#include <string>

#include "sim/terrain/static_surface.hpp"

namespace cabsim::terrain {

struct VrmlOptions {
  char up_axis = 'y';  // 'y' (the VRML specification) or 'z' (exporters that write z-up)
  std::string surface = "asphalt_dry";
};

SurfaceMesh load_vrml(const std::filesystem::path& file, const VrmlOptions& options = {});

// The text of a file, gunzipped when it is gzip-compressed; InputError when unreadable.
std::string read_maybe_gzip(const std::filesystem::path& file);

}  // namespace cabsim::terrain
