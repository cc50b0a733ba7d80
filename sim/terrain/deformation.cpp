#include "sim/terrain/deformation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <zlib.h>

namespace cabsim::terrain {

namespace {
constexpr double kUnit_m = 1e-4;  // one int16 step: 0.1 mm, so a 1 kHz edit of 0.5 mm/tick is 5 steps
std::int16_t to_units(double m) {
  return static_cast<std::int16_t>(std::clamp(std::lround(m / kUnit_m), -32767L, 32767L));
}
}  // namespace

DeformationLayer::DeformationLayer(const DeformationSettings& s, std::function<bool(double, double)> deformable)
    : settings_(s), deformable_(std::move(deformable)) {
  if (!(s.cell_m > 0.0) || s.tile_cells < 1 || s.tile_cells > 1024 || s.max_tiles < 1 || !(s.max_rate_mps > 0.0) ||
      !(s.berm_fraction >= 0.0 && s.berm_fraction <= 1.0) || !(s.berm_width_ratio > 0.0))
    throw std::invalid_argument("deformation settings out of range");
  if (!deformable_) throw std::invalid_argument("deformation layer needs a deformable(x, y) test");
}

std::uint64_t DeformationLayer::key(std::int64_t ti, std::int64_t tj) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(ti)) << 32) | static_cast<std::uint32_t>(tj);
}

std::int16_t* DeformationLayer::cell(std::int64_t i, std::int64_t j, bool create, bool& refused) {
  const std::int64_t n = settings_.tile_cells;
  const std::int64_t ti = i >= 0 ? i / n : -((-i - 1) / n) - 1, tj = j >= 0 ? j / n : -((-j - 1) / n) - 1;
  const std::uint64_t k = key(ti, tj);
  auto it = tiles_.find(k);
  if (it == tiles_.end() || !it->second->packed.empty()) {
    if (!create) return nullptr;
    if (live_tiles_ >= settings_.max_tiles) {
      refused = true;
      return nullptr;
    }
    if (it == tiles_.end()) {
      auto tile = std::make_unique<Tile>();
      tile->dz.assign(static_cast<std::size_t>(n * n), 0);
      it = tiles_.emplace(k, std::move(tile)).first;
    } else {
      unpack(*it->second);
      if (cache_key_ == k) cache_key_ = ~0ull;
    }
    ++live_tiles_;
  }
  it->second->stamp = stamp_;  // touched by this press (maybe unchanged: a copy too many is harmless)
  return &it->second->dz[static_cast<std::size_t>((j - tj * n) * n + (i - ti * n))];
}

std::int16_t DeformationLayer::cell_value(std::int64_t i, std::int64_t j) const {
  const std::int64_t n = settings_.tile_cells;
  const std::int64_t ti = i >= 0 ? i / n : -((-i - 1) / n) - 1, tj = j >= 0 ? j / n : -((-j - 1) / n) - 1;
  const std::uint64_t k = key(ti, tj);
  const auto it = tiles_.find(k);
  if (it == tiles_.end()) return 0;
  return cells_of(k, *it->second)[static_cast<std::size_t>((j - tj * n) * n + (i - ti * n))];
}

void DeformationLayer::mark(double x, double y) {
  if (changed_.empty()) {
    changed_ = {x, y, x, y};
  } else {
    changed_.x0 = std::min(changed_.x0, x);
    changed_.y0 = std::min(changed_.y0, y);
    changed_.x1 = std::max(changed_.x1, x);
    changed_.y1 = std::max(changed_.y1, y);
  }
}

EditResult DeformationLayer::press(const WheelPatch& p, double dt_s) {
  if (!(p.length_m > 0.0) || !(p.width_m > 0.0) || !std::isfinite(p.x) || !std::isfinite(p.y) ||
      !std::isfinite(p.depth_m) || !(dt_s >= 0.0))
    throw std::invalid_argument("wheel patch needs positive size, finite position and depth, dt >= 0");
  EditResult r;
  ++stamp_;
  const double h = settings_.cell_m;
  const double step = settings_.max_rate_mps * dt_s;
  const double cu = std::cos(p.heading_rad), su = std::sin(p.heading_rad);
  const double half_l = p.length_m / 2, half_w = p.width_m / 2, berm_w = settings_.berm_width_ratio * p.width_m;
  const double reach = std::hypot(half_l, half_w + berm_w);
  const auto i0 = static_cast<std::int64_t>(std::floor((p.x - reach) / h)), i1 = static_cast<std::int64_t>(std::floor((p.x + reach) / h));
  const auto j0 = static_cast<std::int64_t>(std::floor((p.y - reach) / h)), j1 = static_cast<std::int64_t>(std::floor((p.y + reach) / h));
  const std::int16_t target = to_units(-p.depth_m);
  // Pass 1: the rut. Pass 2: the berms, a triangular profile falling off away from the rut, fed with
  // the volume pass 1 pressed out (so the berm grows only as fast as the rut deepens).
  struct BermCell {
    std::int64_t i, j;
    double weight;
  };
  std::vector<BermCell> berm;
  double weights = 0.0;
  for (std::int64_t j = j0; j <= j1; ++j)
    for (std::int64_t i = i0; i <= i1; ++i) {
      const double x = (static_cast<double>(i) + 0.5) * h, y = (static_cast<double>(j) + 0.5) * h;
      const double u = (x - p.x) * cu + (y - p.y) * su, v = -(x - p.x) * su + (y - p.y) * cu;
      if (std::fabs(u) > half_l) continue;
      const double side = std::fabs(v);
      if (side > half_w + berm_w) continue;
      if (!deformable_(x, y)) continue;
      if (side > half_w) {
        const double w = 1.0 - (side - half_w) / berm_w;
        berm.push_back({i, j, w});
        weights += w;
        continue;
      }
      bool refused = false;
      std::int16_t* c = cell(i, j, true, refused);
      if (!c) {
        r.refused += refused;
        continue;
      }
      if (*c <= target) continue;
      const std::int16_t next = std::max<std::int16_t>(target, to_units(*c * kUnit_m - step));
      if (next == *c) continue;
      r.removed_m3 += (*c - next) * kUnit_m * h * h;
      *c = next;
      ++r.cells;
      mark(x, y);
    }
  const double volume = r.removed_m3 * settings_.berm_fraction;
  if (volume > 0.0 && weights > 0.0) {
    for (const BermCell& b : berm) {
      const double rise = std::min(volume * b.weight / weights / (h * h), step);
      const std::int16_t units = to_units(rise);
      if (units == 0) continue;
      bool refused = false;
      std::int16_t* c = cell(b.i, b.j, true, refused);
      if (!c) {
        r.refused += refused;
        continue;
      }
      const std::int16_t next = static_cast<std::int16_t>(std::min(32767, *c + units));
      r.berm_m3 += (next - *c) * kUnit_m * h * h;
      *c = next;
      ++r.cells;
      mark((static_cast<double>(b.i) + 0.5) * h, (static_cast<double>(b.j) + 0.5) * h);
    }
  }
  return r;
}

double DeformationLayer::delta(double x, double y) const {
  if (tiles_.empty()) return 0.0;
  const double h = settings_.cell_m;
  const double u = x / h - 0.5, v = y / h - 0.5;
  const auto i = static_cast<std::int64_t>(std::floor(u)), j = static_cast<std::int64_t>(std::floor(v));
  const double fu = u - static_cast<double>(i), fv = v - static_cast<double>(j);
  const double d00 = cell_value(i, j), d10 = cell_value(i + 1, j), d01 = cell_value(i, j + 1), d11 = cell_value(i + 1, j + 1);
  return kUnit_m * ((d00 * (1 - fu) + d10 * fu) * (1 - fv) + (d01 * (1 - fu) + d11 * fu) * fv);
}

SoilState DeformationLayer::soil_state(double x, double y) const {
  const double h = settings_.cell_m;
  const std::int16_t c = cell_value(static_cast<std::int64_t>(std::floor(x / h)), static_cast<std::int64_t>(std::floor(y / h)));
  return {c < 0 ? -c * kUnit_m : 0.0};
}

std::size_t DeformationLayer::memory_bytes() const {
  const std::size_t cells = static_cast<std::size_t>(settings_.tile_cells) * settings_.tile_cells * sizeof(std::int16_t);
  std::size_t bytes = cache_.capacity() * sizeof(std::int16_t);
  for (const auto& [k, tile] : tiles_)
    bytes += sizeof(Tile) + sizeof(std::uint64_t) + 2 * sizeof(void*) + (tile->packed.empty() ? cells : tile->packed.capacity());
  return bytes;
}

void DeformationLayer::unpack(Tile& tile) const {
  const std::size_t n = static_cast<std::size_t>(settings_.tile_cells) * settings_.tile_cells;
  std::vector<std::int16_t> dz(n);
  uLongf size = static_cast<uLongf>(n * sizeof(std::int16_t));
  if (uncompress(reinterpret_cast<Bytef*>(dz.data()), &size, tile.packed.data(), static_cast<uLong>(tile.packed.size())) != Z_OK ||
      size != n * sizeof(std::int16_t))
    throw std::logic_error("deformation layer: a packed tile does not decode (memory corrupted?)");
  tile.dz = std::move(dz);
  tile.packed.clear();
  tile.packed.shrink_to_fit();
}

const std::int16_t* DeformationLayer::cells_of(std::uint64_t k, const Tile& tile) const {
  if (tile.packed.empty()) return tile.dz.data();
  if (cache_key_ != k) {
    Tile copy;
    copy.packed = tile.packed;
    unpack(copy);
    cache_ = std::move(copy.dz);
    cache_key_ = k;
  }
  return cache_.data();
}

std::size_t DeformationLayer::pack_far_from(double x, double y, double radius_m) {
  const double span = settings_.cell_m * settings_.tile_cells;
  std::size_t packed = 0;
  for (auto& [k, tile] : tiles_) {
    if (!tile->packed.empty()) continue;
    // The key holds the tile indices as two 32-bit halves (see key()).
    const auto ti = static_cast<std::int32_t>(static_cast<std::uint32_t>(k >> 32));
    const auto tj = static_cast<std::int32_t>(static_cast<std::uint32_t>(k & 0xffffffffu));
    const double cx = (ti + 0.5) * span, cy = (tj + 0.5) * span;
    if (std::hypot(cx - x, cy - y) <= radius_m) continue;
    const uLong raw = static_cast<uLong>(tile->dz.size() * sizeof(std::int16_t));
    std::vector<std::uint8_t> out(compressBound(raw));
    uLongf size = static_cast<uLongf>(out.size());
    if (compress2(out.data(), &size, reinterpret_cast<const Bytef*>(tile->dz.data()), raw, 1) != Z_OK) continue;
    out.resize(size);
    out.shrink_to_fit();
    tile->packed = std::move(out);
    tile->dz.clear();
    tile->dz.shrink_to_fit();
    --live_tiles_;
    ++packed;
  }
  return packed;
}

std::vector<DeformationLayer::TileCopy> DeformationLayer::tiles_edited_after(std::uint64_t stamp) const {
  std::vector<TileCopy> out;
  const std::size_t n = static_cast<std::size_t>(settings_.tile_cells) * settings_.tile_cells;
  for (const auto& [k, tile] : tiles_) {
    if (tile->stamp <= stamp) continue;
    const std::int16_t* cells = cells_of(k, *tile);
    out.push_back({static_cast<std::int32_t>(static_cast<std::uint32_t>(k >> 32)),
                   static_cast<std::int32_t>(static_cast<std::uint32_t>(k & 0xffffffffu)), {cells, cells + n}});
  }
  return out;
}

void DeformationLayer::apply(const std::vector<TileCopy>& tiles) {
  const std::size_t n = static_cast<std::size_t>(settings_.tile_cells) * settings_.tile_cells;
  for (const TileCopy& c : tiles) {
    if (c.dz.size() != n) throw std::invalid_argument("deformation tile copy of the wrong size");
    const std::uint64_t k = key(c.column, c.row);
    auto& tile = tiles_[k];
    if (!tile) tile = std::make_unique<Tile>();
    if (tile->dz.empty()) ++live_tiles_;
    tile->dz = c.dz;
    tile->packed.clear();
    tile->stamp = ++stamp_;
    if (cache_key_ == k) cache_key_ = ~0ull;
    const double span = settings_.cell_m * settings_.tile_cells;
    mark(c.column * span, c.row * span);
    mark((c.column + 1) * span, (c.row + 1) * span);
  }
}

Region DeformationLayer::take_changed() {
  Region out = changed_;
  if (!out.empty()) {
    // Cells are h wide: the box covers their extent, not only their centres.
    const double h = settings_.cell_m;
    out = {out.x0 - h, out.y0 - h, out.x1 + h, out.y1 + h};
  }
  changed_ = Region{};
  return out;
}

}  // namespace cabsim::terrain
