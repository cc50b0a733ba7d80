#include "render/rut_patches.hpp"

#include <algorithm>
#include <cmath>

namespace cabsim::render {

namespace {
constexpr double kUnit_m = 1e-4;       // the layer's int16 step (deformation.cpp)
constexpr double kAlphaRange_m = 0.2;  // the colour's alpha carries dz: 0.5 + dz / range

std::int64_t floor_div(std::int64_t a, std::int64_t b) { return a >= 0 ? a / b : -((-a - 1) / b) - 1; }

// The terrain's normal at a map sample by central differences, as the ROAM mesh shades it.
osg::Vec3 sample_normal(const terrain::Heightmap& hm, int c, int r) {
  const int n = hm.columns(), m = hm.rows();
  const int c0 = std::max(0, c - 1), c1 = std::min(n - 1, c + 1), r0 = std::max(0, r - 1), r1 = std::min(m - 1, r + 1);
  return osg::Vec3(static_cast<float>(-(hm.at(c1, r) - hm.at(c0, r)) / ((c1 - c0) * hm.cell_m())),
                   static_cast<float>(-(hm.at(c, r1) - hm.at(c, r0)) / ((r1 - r0) * hm.cell_m())), 1.0f);
}

// The base slope (dz/dx, dz/dy) at a point: the sample normals interpolated, so the fine mesh
// shades like the terrain it overlaps.
Eigen::Vector2d base_slope(const terrain::Heightmap& hm, double x, double y) {
  const double u = std::clamp((x - hm.x_of(0)) / hm.cell_m(), 0.0, hm.columns() - 1.0);
  const double v = std::clamp((y - hm.y_of(0)) / hm.cell_m(), 0.0, hm.rows() - 1.0);
  const int c = std::min(static_cast<int>(u), hm.columns() - 2), r = std::min(static_cast<int>(v), hm.rows() - 2);
  const double fu = u - c, fv = v - r;
  const osg::Vec3 n = sample_normal(hm, c, r) * ((1 - fu) * (1 - fv)) + sample_normal(hm, c + 1, r) * (fu * (1 - fv)) +
                      sample_normal(hm, c, r + 1) * ((1 - fu) * fv) + sample_normal(hm, c + 1, r + 1) * (fu * fv);
  return {-n.x() / n.z(), -n.y() / n.z()};
}
}  // namespace

RutPatches::RutPatches(const terrain::Heightmap& base, const terrain::DeformationLayer& layer)
    : base_(base),
      layer_(layer),
      cell_m_(layer.settings().cell_m),
      tile_cells_(layer.settings().tile_cells),
      lo_m_(base.min_height_m()),
      span_m_(std::max(1e-3, base.max_height_m() - base.min_height_m())) {
  geode_ = new osg::Geode;
  const int side = kWindowTiles * tile_cells_;
  mask_image_ = new osg::Image;
  mask_image_->allocateImage(side, side, 1, GL_LUMINANCE, GL_UNSIGNED_BYTE);
  std::fill_n(mask_image_->data(), static_cast<std::size_t>(side) * side, 0);
  mask_texture_ = new osg::Texture2D(mask_image_);
  mask_texture_->setResizeNonPowerOfTwoHint(false);
  mask_texture_->setFilter(osg::Texture::MIN_FILTER, osg::Texture::NEAREST);
  mask_texture_->setFilter(osg::Texture::MAG_FILTER, osg::Texture::NEAREST);
  mask_texture_->setWrap(osg::Texture::WRAP_S, osg::Texture::CLAMP_TO_BORDER);
  mask_texture_->setWrap(osg::Texture::WRAP_T, osg::Texture::CLAMP_TO_BORDER);
  mask_texture_->setBorderColor(osg::Vec4(0, 0, 0, 0));
  u_window_ = new osg::Uniform("u_rut_window", osg::Vec4(0, 0, static_cast<float>(side * cell_m_), 0));
}

bool RutPatches::read_tile(const Key& key, Tile& tile) const {
  const std::int64_t n = tile_cells_;
  std::vector<std::int16_t> cells(static_cast<std::size_t>(n * n));
  bool deformed = false;
  for (std::int64_t b = 0; b < n; ++b)
    for (std::int64_t a = 0; a < n; ++a) {
      // At a cell's centre delta() is that cell's value exactly.
      const double x = (static_cast<double>(key.first * n + a) + 0.5) * cell_m_;
      const double y = (static_cast<double>(key.second * n + b) + 0.5) * cell_m_;
      const auto units = static_cast<std::int16_t>(std::lround(layer_.delta(x, y) / kUnit_m));
      cells[static_cast<std::size_t>(b * n + a)] = units;
      deformed = deformed || units != 0;
    }
  if (cells == tile.dz_units) return false;
  tile.dz_units = std::move(cells);
  tile.deformed = deformed;
  return true;
}

std::vector<std::int16_t> RutPatches::gather(const Key& key, int pad) const {
  // The tile's cells with `pad` cells of its neighbours around (0 where a neighbour is flat).
  const std::int64_t n = tile_cells_, w = n + 2 * pad;
  const Tile* around[3][3] = {};
  for (int dj = -1; dj <= 1; ++dj)
    for (int di = -1; di <= 1; ++di) {
      const auto it = tiles_.find({key.first + di, key.second + dj});
      if (it != tiles_.end() && it->second.deformed) around[dj + 1][di + 1] = &it->second;
    }
  std::vector<std::int16_t> out(static_cast<std::size_t>(w * w), 0);
  for (std::int64_t b = -pad; b < n + pad; ++b)
    for (std::int64_t a = -pad; a < n + pad; ++a) {
      const std::int64_t di = floor_div(a, n), dj = floor_div(b, n);
      const Tile* t = around[dj + 1][di + 1];
      if (t) out[static_cast<std::size_t>((b + pad) * w + (a + pad))] = t->dz_units[static_cast<std::size_t>((b - dj * n) * n + (a - di * n))];
    }
  return out;
}

std::vector<char> RutPatches::near_deformed(const std::vector<std::int16_t>& cells, int pad, int ring) const {
  // Cells of the tile within `ring` cells (a square) of a deformed cell: a separable dilation.
  const std::int64_t n = tile_cells_, w = n + 2 * pad;
  std::vector<char> rows(static_cast<std::size_t>(w * w), 0), out(static_cast<std::size_t>(n * n), 0);
  for (std::int64_t b = 0; b < w; ++b)
    for (std::int64_t a = ring; a < w - ring; ++a) {
      char any = 0;
      for (std::int64_t k = -ring; k <= ring && !any; ++k) any = cells[static_cast<std::size_t>(b * w + a + k)] != 0;
      rows[static_cast<std::size_t>(b * w + a)] = any;
    }
  for (std::int64_t b = 0; b < n; ++b)
    for (std::int64_t a = 0; a < n; ++a) {
      char any = 0;
      for (std::int64_t k = -ring; k <= ring && !any; ++k) any = rows[static_cast<std::size_t>((b + pad + k) * w + a + pad)];
      out[static_cast<std::size_t>(b * n + a)] = any;
    }
  return out;
}

void RutPatches::rebuild(const Key& key, Tile& tile) {
  if (tile.geometry) geode_->removeDrawable(tile.geometry.get());
  tile.geometry = nullptr;
  const std::int64_t n = tile_cells_, i0 = key.first * n, j0 = key.second * n;
  // Quads over the cells within two cells of a deformed one (the neighbour tiles' cells count).
  constexpr int pad = 3;
  const std::vector<std::int16_t> cells = gather(key, pad);
  const std::vector<char> quad = near_deformed(cells, pad, 2);
  if (std::find(quad.begin(), quad.end(), 1) == quad.end()) return;
  const std::int64_t w = n + 2 * pad;
  auto cell = [&](std::int64_t i, std::int64_t j) {  // i, j: the layer's cell indices
    return cells[static_cast<std::size_t>((j - j0 + pad) * w + (i - i0 + pad))];
  };

  osg::ref_ptr<osg::Vec3Array> v = new osg::Vec3Array;
  osg::ref_ptr<osg::Vec3Array> normals = new osg::Vec3Array;
  osg::ref_ptr<osg::Vec4ubArray> colors = new osg::Vec4ubArray;
  osg::ref_ptr<osg::DrawElementsUInt> tris = new osg::DrawElementsUInt(GL_TRIANGLES);
  std::vector<std::uint32_t> index(static_cast<std::size_t>((n + 1) * (n + 1)), ~0u);
  // A cell corner's dz: the mean of the four cells around it (delta()'s bilinear surface there).
  auto corner_dz = [&](std::int64_t i, std::int64_t j) {
    return kUnit_m * 0.25 * (cell(i - 1, j - 1) + cell(i, j - 1) + cell(i - 1, j) + cell(i, j));
  };
  auto vertex = [&](std::int64_t a, std::int64_t b) {
    std::uint32_t& slot = index[static_cast<std::size_t>(b * (n + 1) + a)];
    if (slot != ~0u) return slot;
    const std::int64_t i = i0 + a, j = j0 + b;
    const double x = static_cast<double>(i) * cell_m_, y = static_cast<double>(j) * cell_m_;
    const double dz = corner_dz(i, j), h = base_.height(x, y);
    const Eigen::Vector2d slope = base_slope(base_, x, y) +
                                  Eigen::Vector2d(corner_dz(i + 1, j) - corner_dz(i - 1, j), corner_dz(i, j + 1) - corner_dz(i, j - 1)) /
                                      (2.0 * cell_m_);
    osg::Vec3 normal(static_cast<float>(-slope.x()), static_cast<float>(-slope.y()), 1.0f);
    normal.normalize();
    const double t = (h - lo_m_) / span_m_;
    const double alpha = std::clamp(0.5 + dz / kAlphaRange_m, 0.0, 1.0);
    slot = static_cast<std::uint32_t>(v->size());
    v->push_back(osg::Vec3(static_cast<float>(x), static_cast<float>(y), static_cast<float>(h + dz)));
    normals->push_back(normal);
    colors->push_back(osg::Vec4ub(static_cast<unsigned char>(255 * (0.30 + 0.35 * t)), static_cast<unsigned char>(255 * (0.45 + 0.15 * t)),
                                  static_cast<unsigned char>(255 * (0.20 + 0.30 * t)),
                                  static_cast<unsigned char>(std::lround(255 * alpha))));
    return slot;
  };
  for (std::int64_t b = 0; b < n; ++b)
    for (std::int64_t a = 0; a < n; ++a) {
      if (!quad[static_cast<std::size_t>(b * n + a)]) continue;
      const std::uint32_t p = vertex(a, b), q = vertex(a + 1, b), r = vertex(a + 1, b + 1), s = vertex(a, b + 1);
      for (std::uint32_t k : {p, q, r, p, r, s}) tris->push_back(k);
    }
  tile.geometry = new osg::Geometry;
  tile.geometry->setVertexArray(v);
  tile.geometry->setNormalArray(normals, osg::Array::BIND_PER_VERTEX);
  tile.geometry->setColorArray(colors, osg::Array::BIND_PER_VERTEX);
  tile.geometry->addPrimitiveSet(tris);
  tile.geometry->setUseDisplayList(false);
  tile.geometry->setUseVertexBufferObjects(true);
  geode_->addDrawable(tile.geometry);
}

void RutPatches::rebuild_mask() {
  // Cells the terrain must not draw: the deformed ones and the first ring around them.
  const std::int64_t side = static_cast<std::int64_t>(kWindowTiles) * tile_cells_;
  const std::int64_t i0 = ti0_ * tile_cells_, j0 = tj0_ * tile_cells_;
  std::uint8_t* data = mask_image_->data();
  std::fill_n(data, static_cast<std::size_t>(side * side), 0);
  for (const auto& [key, tile] : tiles_) {
    if (!tile.geometry) continue;  // no deformed cell within two cells of this tile
    const std::vector<char> masked = near_deformed(gather(key, 1), 1, 1);
    for (std::int64_t b = 0; b < tile_cells_; ++b)
      for (std::int64_t a = 0; a < tile_cells_; ++a) {
        const std::int64_t i = key.first * tile_cells_ + a - i0, j = key.second * tile_cells_ + b - j0;
        if (masked[static_cast<std::size_t>(b * tile_cells_ + a)]) data[j * side + i] = 255;
      }
  }
  mask_image_->dirty();
}

void RutPatches::move_window(std::int64_t ti0, std::int64_t tj0) {
  ti0_ = ti0;
  tj0_ = tj0;
  placed_ = true;
  for (auto it = tiles_.begin(); it != tiles_.end();) {
    const bool inside = it->first.first >= ti0 && it->first.first < ti0 + kWindowTiles && it->first.second >= tj0 &&
                        it->first.second < tj0 + kWindowTiles;
    if (inside) {
      ++it;
      continue;
    }
    if (it->second.geometry) geode_->removeDrawable(it->second.geometry.get());
    it = tiles_.erase(it);
  }
  const double side_m = kWindowTiles * tile_cells_ * cell_m_;
  u_window_->set(osg::Vec4(static_cast<float>(ti0 * tile_cells_ * cell_m_), static_cast<float>(tj0 * tile_cells_ * cell_m_),
                           static_cast<float>(side_m), 1.0f));
}

void RutPatches::update(const Eigen::Vector3d& eye, const Eigen::Vector2d& vehicle_xy, double vehicle_radius_m) {
  tiles_read_ = 0;
  const double tile_m = tile_cells_ * cell_m_;
  const auto eye_ti = static_cast<std::int64_t>(std::floor(eye.x() / tile_m));
  const auto eye_tj = static_cast<std::int64_t>(std::floor(eye.y() / tile_m));
  // Recentred only when the eye is more than two tiles off the window's centre: moving it reads
  // the tiles that enter (4096 delta() calls each), so not on every tile crossed.
  const std::int64_t half = kWindowTiles / 2;
  if (!placed_ || std::abs(eye_ti - (ti0_ + half)) > 2 || std::abs(eye_tj - (tj0_ + half)) > 2)
    move_window(eye_ti - half, eye_tj - half);

  // What to read: tiles new to the window, and those the vehicle covered since the last frame.
  const Eigen::Vector2d from = have_vehicle_ ? last_vehicle_ : vehicle_xy;
  last_vehicle_ = vehicle_xy;
  have_vehicle_ = true;
  const double r = vehicle_radius_m;
  const Eigen::Vector2d lo = from.cwiseMin(vehicle_xy).array() - r, hi = from.cwiseMax(vehicle_xy).array() + r;
  const bool empty_layer = layer_.tiles() == 0;
  std::vector<Key> changed;
  for (std::int64_t tj = tj0_; tj < tj0_ + kWindowTiles; ++tj)
    for (std::int64_t ti = ti0_; ti < ti0_ + kWindowTiles; ++ti) {
      const Key key{ti, tj};
      auto it = tiles_.find(key);
      const bool fresh = it == tiles_.end();
      const bool swept = ti * tile_m <= hi.x() && (ti + 1) * tile_m >= lo.x() && tj * tile_m <= hi.y() && (tj + 1) * tile_m >= lo.y();
      if (fresh) it = tiles_.emplace(key, Tile{}).first;
      if (empty_layer) {  // nothing pressed anywhere: every cell reads 0, no need to ask
        if (it->second.deformed) {
          it->second.dz_units.clear();
          it->second.deformed = false;
          changed.push_back(key);
        }
        continue;
      }
      if (!fresh && !swept) continue;
      ++tiles_read_;
      if (read_tile(key, it->second) && (it->second.deformed || !fresh)) changed.push_back(key);
    }
  if (changed.empty()) return;
  // A tile's ring reaches two cells into its neighbours: rebuild them too.
  std::vector<Key> rebuild_keys;
  for (const Key& k : changed)
    for (std::int64_t dj = -1; dj <= 1; ++dj)
      for (std::int64_t di = -1; di <= 1; ++di) rebuild_keys.push_back({k.first + di, k.second + dj});
  std::sort(rebuild_keys.begin(), rebuild_keys.end());
  rebuild_keys.erase(std::unique(rebuild_keys.begin(), rebuild_keys.end()), rebuild_keys.end());
  for (const Key& k : rebuild_keys) {
    auto it = tiles_.find(k);
    if (it != tiles_.end()) rebuild(k, it->second);
  }
  rebuild_mask();
}

std::size_t RutPatches::tiles_drawn() const {
  std::size_t n = 0;
  for (const auto& [key, tile] : tiles_) n += tile.geometry != nullptr;
  return n;
}

std::size_t RutPatches::triangles() const {
  std::size_t n = 0;
  for (const auto& [key, tile] : tiles_)
    if (tile.geometry) n += tile.geometry->getPrimitiveSet(0)->getNumIndices() / 3;
  return n;
}

}  // namespace cabsim::render
