#pragma once
// Internal to render/: the terrain drawn from the ROAM mesh (sim/terrain/roam.hpp).
//
// Each frame the mesh is adapted to the eye and the channels' frusta and only the triangles ROAM
// added or removed change: they live in the lists of a fixed grid of tiles (a triangle belongs to
// the tile of its centroid), each tile its own drawable with its own bounds, so every camera culls
// the tiles it cannot see, and only the tiles that changed are rebuilt and sent to the GPU again
// (their own compact vertex arrays: the vertices their triangles use, with the normal of the
// full-resolution map and a colour by height). Rejected: one index list for the whole mesh
// (re-sent whole on any change and never culled per camera); one vertex buffer of every sample
// shared by all tiles (uploaded once, but each tile's draw then spans a huge index range that
// llvmpipe walks, and the whole map sits in GPU memory).
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <osg/Geode>
#include <osg/Geometry>
#include <osg/PrimitiveSet>

#include "sim/terrain/heightmap.hpp"
#include "sim/terrain/roam.hpp"

namespace cabsim::render {

class RoamTerrain {
public:
  // Copies the heightmap (the renderer must not depend on the caller's lifetime). The map must be
  // (2^n+1) x (2^n+1) (roam_applicable()).
  RoamTerrain(const terrain::Heightmap& heightmap, const terrain::RoamSettings& settings);
  static bool roam_applicable(const terrain::Heightmap& heightmap);

  osg::Geode* geode() const { return geode_.get(); }
  const terrain::Heightmap& heightmap() const { return *map_; }
  // Adapts the mesh to the view and moves the changes into the tiles' index lists.
  terrain::RoamStats update(const terrain::RoamView& view);
  std::size_t triangles() const { return roam_->triangle_count(); }
  std::size_t tiles_changed_last_update() const { return tiles_changed_; }

private:
  struct Tile {
    osg::ref_ptr<osg::Geometry> geometry;
    osg::ref_ptr<osg::DrawElementsUInt> indices;  // into the tile's own vertex arrays
    std::vector<std::uint32_t> corners;           // map sample indices, 3 a slot
    std::vector<std::uint32_t> ids;               // triangle id in each slot
    bool dirty = false;
  };
  struct Place {
    std::int32_t tile = -1;
    std::uint32_t slot = 0;
  };
  int tile_of(const std::array<std::uint32_t, 3>& v) const;
  void add(const terrain::RoamTriangle& t);
  void remove(std::uint32_t id);
  void rebuild(Tile& tile);

  std::unique_ptr<terrain::Heightmap> map_;
  std::unique_ptr<terrain::Roam> roam_;
  std::vector<osg::Vec3> positions_, normals_;  // per map sample
  std::vector<osg::Vec4ub> colors_;
  std::vector<std::uint32_t> remap_;  // sample -> tile vertex while a tile is rebuilt (~0u: none)
  osg::ref_ptr<osg::Geode> geode_;
  std::vector<Tile> tiles_;
  std::vector<Place> places_;  // by triangle id
  int tiles_per_side_ = 1;
  std::size_t tiles_changed_ = 0;
};

}  // namespace cabsim::render
