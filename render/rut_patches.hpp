#pragma once
// Internal to render/: the ruts (sim/terrain/deformation.hpp) drawn as fine local meshes.
//
// The terrain mesh (ROAM or grid) is far coarser than the layer's 5 cm cells, so the deformed
// ground is drawn separately: for the layer's tiles in a window around the eye, a mesh at the
// layer's own cells, only over the deformed cells and a ring of two cells around them; the
// terrain shader discards its fragments over the deformed cells and the first ring (a mask
// texture at cell resolution over the window), and the outer ring overlaps the terrain, so no
// crack opens where the terrain's triangles and the fine mesh do not meet exactly. Rejected:
// feeding the ruts into the ROAM heights (its samples are metres apart; a 30 cm rut vanishes) and
// a stencil cut-out (a rut behind a hill would punch through the hill).
//
// Reading, never writing: the layer is read with delta() only (take_changed() consumes its
// change record, which belongs to whoever else follows it). So the renderer re-reads (a) a layer
// tile once when it enters the window and (b) every frame the tiles the vehicle covered since the
// last frame (the only thing that presses ruts is the vehicle's wheels: sim/vehicle). A tile's
// mesh is rebuilt only when its cells changed.
#include <cstdint>
#include <map>
#include <vector>

#include <Eigen/Core>
#include <osg/Geode>
#include <osg/Geometry>
#include <osg/Image>
#include <osg/Texture2D>
#include <osg/Uniform>

#include "sim/terrain/deformation.hpp"
#include "sim/terrain/heightmap.hpp"

namespace cabsim::render {

class RutPatches {
public:
  // Both are read for the renderer's lifetime (the caller keeps them alive).
  RutPatches(const terrain::Heightmap& base, const terrain::DeformationLayer& layer);

  osg::Geode* geode() const { return geode_.get(); }
  // The mask (texture unit 1) and window (origin x, y, side m, 1) the terrain shader reads.
  osg::Texture2D* mask() const { return mask_texture_.get(); }
  osg::Uniform* window_uniform() const { return u_window_.get(); }

  // Moves the window to the eye and re-reads the tiles the vehicle's circle (centre, radius)
  // swept since the last call.
  void update(const Eigen::Vector3d& eye, const Eigen::Vector2d& vehicle_xy, double vehicle_radius_m);

  std::size_t tiles_drawn() const;            // window tiles with deformed cells
  std::size_t tiles_read_last_update() const { return tiles_read_; }
  std::size_t triangles() const;

  static constexpr int kWindowTiles = 16;  // layer tiles per side of the window (16 x 3.2 m)

private:
  struct Tile {
    std::vector<std::int16_t> dz_units;  // tile_cells^2, 0.1 mm as the layer keeps them
    bool deformed = false;
    osg::ref_ptr<osg::Geometry> geometry;
  };
  using Key = std::pair<std::int64_t, std::int64_t>;  // tile column, row in the layer's grid

  bool read_tile(const Key& key, Tile& tile) const;  // true when the cells differ
  std::vector<std::int16_t> gather(const Key& key, int pad) const;
  std::vector<char> near_deformed(const std::vector<std::int16_t>& cells, int pad, int ring) const;
  void rebuild(const Key& key, Tile& tile);
  void rebuild_mask();
  void move_window(std::int64_t ti0, std::int64_t tj0);

  const terrain::Heightmap& base_;
  const terrain::DeformationLayer& layer_;
  double cell_m_;
  int tile_cells_;
  double lo_m_, span_m_;  // the terrain's colour by height (roam_terrain.cpp)
  std::map<Key, Tile> tiles_;
  std::int64_t ti0_ = 0, tj0_ = 0;  // window's first tile
  bool placed_ = false;
  Eigen::Vector2d last_vehicle_{0, 0};
  bool have_vehicle_ = false;
  std::size_t tiles_read_ = 0;
  osg::ref_ptr<osg::Geode> geode_;
  osg::ref_ptr<osg::Image> mask_image_;
  osg::ref_ptr<osg::Texture2D> mask_texture_;
  osg::ref_ptr<osg::Uniform> u_window_;
};

}  // namespace cabsim::render
