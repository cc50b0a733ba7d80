#include "render/roam_terrain.hpp"

#include <algorithm>
#include <cmath>

#include <osg/CullFace>

namespace cabsim::render {

namespace {

// A tile's bounds are what it is given (setInitialBound), not the shared vertex array's extent.
struct GivenBound : osg::Drawable::ComputeBoundingBoxCallback {
  osg::BoundingBox computeBound(const osg::Drawable&) const override { return osg::BoundingBox(); }
};

constexpr int kTilesPerSide = 16;

}  // namespace

bool RoamTerrain::roam_applicable(const terrain::Heightmap& hm) {
  const int n = hm.columns();
  return n == hm.rows() && n >= 3 && ((n - 1) & (n - 2)) == 0;
}

RoamTerrain::RoamTerrain(const terrain::Heightmap& heightmap, const terrain::RoamSettings& settings)
    : map_(std::make_unique<terrain::Heightmap>(heightmap)) {
  const terrain::Heightmap& hm = *map_;
  roam_ = std::make_unique<terrain::Roam>(hm, settings);
  const int n = hm.columns();
  const std::size_t samples = static_cast<std::size_t>(n) * n;
  positions_.reserve(samples);
  normals_.reserve(samples);
  colors_.reserve(samples);
  remap_.assign(samples, ~0u);
  const double lo = hm.min_height_m(), span = std::max(1e-3, hm.max_height_m() - hm.min_height_m());
  for (int r = 0; r < n; ++r)  // the order of Roam::vertex(): index = row * n + column
    for (int c = 0; c < n; ++c) {
      positions_.push_back(osg::Vec3(static_cast<float>(hm.x_of(c)), static_cast<float>(hm.y_of(r)), hm.at(c, r)));
      // The finest surface's normal, so coarse triangles still shade like the full map.
      const int c0 = std::max(0, c - 1), c1 = std::min(n - 1, c + 1), r0 = std::max(0, r - 1), r1 = std::min(n - 1, r + 1);
      osg::Vec3 normal(static_cast<float>(-(hm.at(c1, r) - hm.at(c0, r)) / ((c1 - c0) * hm.cell_m())),
                       static_cast<float>(-(hm.at(c, r1) - hm.at(c, r0)) / ((r1 - r0) * hm.cell_m())), 1.0f);
      normal.normalize();
      normals_.push_back(normal);
      const double t = (hm.at(c, r) - lo) / span;
      colors_.push_back(osg::Vec4ub(static_cast<unsigned char>(255 * (0.30 + 0.35 * t)),
                                    static_cast<unsigned char>(255 * (0.45 + 0.15 * t)),
                                    static_cast<unsigned char>(255 * (0.20 + 0.30 * t)), 255));
    }
  tiles_per_side_ = std::min(kTilesPerSide, n - 1);
  geode_ = new osg::Geode;
  // Back faces culled: ROAM winds every triangle counter-clockwise seen from above, and from an
  // eye above a height field a back face is always behind a front face nearer the eye.
  geode_->getOrCreateStateSet()->setAttributeAndModes(new osg::CullFace(osg::CullFace::BACK));
  tiles_.resize(static_cast<std::size_t>(tiles_per_side_) * tiles_per_side_);
  for (Tile& tile : tiles_) {
    tile.indices = new osg::DrawElementsUInt(GL_TRIANGLES);
    tile.geometry = new osg::Geometry;
    tile.geometry->setVertexArray(new osg::Vec3Array);
    tile.geometry->setNormalArray(new osg::Vec3Array, osg::Array::BIND_PER_VERTEX);
    tile.geometry->setColorArray(new osg::Vec4ubArray, osg::Array::BIND_PER_VERTEX);
    tile.geometry->addPrimitiveSet(tile.indices);
    tile.geometry->setUseDisplayList(false);
    tile.geometry->setUseVertexBufferObjects(true);
    tile.geometry->setDataVariance(osg::Object::DYNAMIC);
    tile.geometry->setComputeBoundingBoxCallback(new GivenBound);
    tile.geometry->setNodeMask(0u);
    geode_->addDrawable(tile.geometry);
  }
}

int RoamTerrain::tile_of(const std::array<std::uint32_t, 3>& v) const {
  const std::uint32_t n = static_cast<std::uint32_t>(map_->columns());
  const double c = ((v[0] % n) + (v[1] % n) + (v[2] % n)) / 3.0, r = ((v[0] / n) + (v[1] / n) + (v[2] / n)) / 3.0;
  const double cells = static_cast<double>(n - 1) / tiles_per_side_;
  const int i = std::min(tiles_per_side_ - 1, static_cast<int>(c / cells));
  const int j = std::min(tiles_per_side_ - 1, static_cast<int>(r / cells));
  return j * tiles_per_side_ + i;
}

void RoamTerrain::add(const terrain::RoamTriangle& t) {
  const int ti = tile_of(t.v);
  Tile& tile = tiles_[ti];
  if (places_.size() <= t.id) places_.resize(t.id + 1);
  places_[t.id] = Place{ti, static_cast<std::uint32_t>(tile.ids.size())};
  tile.ids.push_back(t.id);
  for (std::uint32_t v : t.v) tile.corners.push_back(v);
  tile.dirty = true;
}

void RoamTerrain::remove(std::uint32_t id) {
  Place& p = places_[id];
  Tile& tile = tiles_[p.tile];
  // Swap-remove: the last triangle of the tile moves into the freed slot.
  const std::uint32_t last = static_cast<std::uint32_t>(tile.ids.size() - 1);
  if (p.slot != last) {
    const std::uint32_t moved = tile.ids[last];
    tile.ids[p.slot] = moved;
    for (int k = 0; k < 3; ++k) tile.corners[3 * p.slot + k] = tile.corners[3 * last + k];
    places_[moved].slot = p.slot;
  }
  tile.ids.pop_back();
  tile.corners.resize(3 * tile.ids.size());
  tile.dirty = true;
  p = Place{};
}

void RoamTerrain::rebuild(Tile& tile) {
  auto* v = static_cast<osg::Vec3Array*>(tile.geometry->getVertexArray());
  auto* n = static_cast<osg::Vec3Array*>(tile.geometry->getNormalArray());
  auto* c = static_cast<osg::Vec4ubArray*>(tile.geometry->getColorArray());
  v->clear();
  n->clear();
  c->clear();
  tile.indices->clear();
  osg::BoundingBox box;
  for (std::uint32_t sample : tile.corners) {
    std::uint32_t& local = remap_[sample];
    if (local == ~0u) {
      local = static_cast<std::uint32_t>(v->size());
      v->push_back(positions_[sample]);
      n->push_back(normals_[sample]);
      c->push_back(colors_[sample]);
      box.expandBy(positions_[sample]);
    }
    tile.indices->push_back(local);
  }
  for (std::uint32_t sample : tile.corners) remap_[sample] = ~0u;
  v->dirty();
  n->dirty();
  c->dirty();
  tile.indices->dirty();
  tile.geometry->setInitialBound(box);
  tile.geometry->dirtyBound();
  tile.geometry->setNodeMask(tile.ids.empty() ? 0u : ~0u);
}

terrain::RoamStats RoamTerrain::update(const terrain::RoamView& view) {
  const terrain::RoamStats stats = roam_->update(view);
  const terrain::RoamChanges& changes = roam_->changes();
  for (std::uint32_t id : changes.removed) remove(id);
  for (const terrain::RoamTriangle& t : changes.added) add(t);
  tiles_changed_ = 0;
  for (Tile& tile : tiles_)
    if (tile.dirty) {
      rebuild(tile);
      tile.dirty = false;
      ++tiles_changed_;
    }
  return stats;
}

}  // namespace cabsim::render
