#include "sim/terrain/roam.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <string>

#include "sim/core/error.hpp"

namespace cabsim::terrain {

namespace {

double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

Plane plane_through(const double n[3], const std::array<double, 3>& point, double offset) {
  Plane p;
  for (int i = 0; i < 3; ++i) p.n[i] = n[i];
  p.d = -(n[0] * point[0] + n[1] * point[1] + n[2] * point[2]) + offset;
  return p;
}

}  // namespace

Frustum make_frustum(const std::array<double, 3>& eye, double heading_rad, double pitch_rad, double hfov_rad,
                     double vfov_rad, double near_m, double far_m) {
  const double f[3] = {std::cos(heading_rad) * std::cos(pitch_rad), std::sin(heading_rad) * std::cos(pitch_rad),
                       std::sin(pitch_rad)};
  const double r[3] = {std::sin(heading_rad), -std::cos(heading_rad), 0.0};  // f x z, unit (f not vertical)
  const double u[3] = {r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0]};
  const double ca = std::cos(hfov_rad / 2), sa = std::sin(hfov_rad / 2);
  const double cb = std::cos(vfov_rad / 2), sb = std::sin(vfov_rad / 2);
  Frustum fr;
  double n[3];
  for (int i = 0; i < 3; ++i) n[i] = r[i] * ca + f[i] * sa;  // left side, normal points inwards
  fr.planes[0] = plane_through(n, eye, 0.0);
  for (int i = 0; i < 3; ++i) n[i] = -r[i] * ca + f[i] * sa;  // right side
  fr.planes[1] = plane_through(n, eye, 0.0);
  for (int i = 0; i < 3; ++i) n[i] = u[i] * cb + f[i] * sb;  // bottom
  fr.planes[2] = plane_through(n, eye, 0.0);
  for (int i = 0; i < 3; ++i) n[i] = -u[i] * cb + f[i] * sb;  // top
  fr.planes[3] = plane_through(n, eye, 0.0);
  fr.planes[4] = plane_through(f, eye, -near_m);
  const double back[3] = {-f[0], -f[1], -f[2]};
  fr.planes[5] = plane_through(back, eye, far_m);
  return fr;
}

std::vector<Frustum> cab_window_frusta(const std::array<double, 3>& eye, double heading_rad, double near_m,
                                       double far_m) {
  const double deg = M_PI / 180.0;
  std::vector<Frustum> out;
  for (double offset : {75.0, 25.0, -25.0, -75.0})
    out.push_back(make_frustum(eye, heading_rad + offset * deg, 0.0, 50.0 * deg, 35.0 * deg, near_m, far_m));
  return out;
}

Roam::Roam(const Heightmap& heightmap, const RoamSettings& settings) : map_(heightmap) {
  n_ = heightmap.columns();
  const int side = n_ - 1;
  if (heightmap.rows() != n_ || side < 2 || !std::has_single_bit(static_cast<unsigned>(side)))
    throw InputError("ROAM needs a square height map of (2^n+1) x (2^n+1) samples, got " +
                     std::to_string(heightmap.columns()) + " x " + std::to_string(heightmap.rows()));
  max_level_ = 2 * std::countr_zero(static_cast<unsigned>(side));
  set_settings(settings);
  for (int root = 0; root < 2; ++root) error_[root].assign(std::size_t(1) << max_level_, 0.0f);
  const std::uint32_t sw = 0, se = n_ - 1, nw = (n_ - 1) * n_, ne = nw + n_ - 1;
  const double everything[4] = {-1e300, -1e300, 1e300, 1e300};
  compute_error(0, 1, se, ne, sw, 0, everything, false);
  compute_error(1, 1, nw, sw, ne, 0, everything, false);
  blocks_ = std::min(64, side);
  block_cells_ = side / blocks_;
  block_zmin_.assign(static_cast<std::size_t>(blocks_) * blocks_, 0.0f);
  block_zmax_ = block_zmin_;
  block_sat_.assign(static_cast<std::size_t>(blocks_ + 1) * (blocks_ + 1), 0);
  block_ranges(-1e300, -1e300, 1e300, 1e300);
  for (int q = 1; q <= 2; ++q) heads_[q].assign(kBuckets, -1);
  reset();
}

void Roam::set_settings(const RoamSettings& settings) {
  if (settings.max_triangles < 2) throw InputError("ROAM triangle budget must be at least 2");
  if (!(settings.max_error_rad >= 0.0) || !std::isfinite(settings.max_error_rad))
    throw InputError("ROAM error threshold must be a finite number >= 0");
  if (!(settings.min_distance_m > 0.0)) throw InputError("ROAM minimum distance must be > 0");
  settings_ = settings;
}

float Roam::node_error_m(int root, std::uint32_t node) const {
  if (node >= error_[root].size()) return 0.0f;
  return error_[root][node];
}

// The nested wedgie bound of Duchaineau et al.: e_T = max(e_T0, e_T1) + |z(m) - (z(l) + z(r)) / 2|.
// Rejected: the plain "max of midpoint errors" variance (McNally's), which is cheaper to refine but
// is no bound: a leaf could be farther from the terrain than its stored value.
float Roam::compute_error(int root, std::uint32_t node, std::uint32_t a, std::uint32_t l, std::uint32_t r, int level,
                          const double box[4], bool only_box) {
  if (level >= max_level_) return 0.0f;
  if (only_box) {
    const auto xy = [&](std::uint32_t v, double& x, double& y) {
      x = map_.x_of(static_cast<int>(v % n_));
      y = map_.y_of(static_cast<int>(v / n_));
    };
    double xa, ya, xl, yl, xr, yr;
    xy(a, xa, ya);
    xy(l, xl, yl);
    xy(r, xr, yr);
    if (std::max({xa, xl, xr}) < box[0] || std::min({xa, xl, xr}) > box[2] || std::max({ya, yl, yr}) < box[1] ||
        std::min({ya, yl, yr}) > box[3])
      return error_[root][node];
  }
  const std::uint32_t m = (l + r) / 2;
  const float e0 = compute_error(root, 2 * node, m, a, l, level + 1, box, only_box);
  const float e1 = compute_error(root, 2 * node + 1, m, r, a, level + 1, box, only_box);
  const auto& h = map_.heights();
  const float mid = std::fabs(h[m] - 0.5f * (h[l] + h[r]));
  // Rounded up by a relative ulp so that float rounding never makes the bound smaller than the
  // error it bounds.
  const float e = (std::max(e0, e1) + mid) * (1.0f + 4.0f * std::numeric_limits<float>::epsilon());
  error_[root][node] = e;
  return e;
}

void Roam::set_geometry(Tri& t) {
  const auto& h = map_.heights();
  float x[3], y[3], z[3];
  const std::uint32_t v[3] = {t.a, t.l, t.r};
  for (int i = 0; i < 3; ++i) {
    x[i] = static_cast<float>(map_.x_of(static_cast<int>(v[i] % n_)));
    y[i] = static_cast<float>(map_.y_of(static_cast<int>(v[i] / n_)));
    z[i] = h[v[i]];
  }
  Box& g = t.g;
  g.e = node_error_m(t.root, t.node);
  const float x0 = std::min({x[0], x[1], x[2]}), x1 = std::max({x[0], x[1], x[2]});
  const float y0 = std::min({y[0], y[1], y[2]}), y1 = std::max({y[0], y[1], y[2]});
  const float z0 = std::min({z[0], z[1], z[2]}) - g.e, z1 = std::max({z[0], z[1], z[2]}) + g.e;
  g.cx = 0.5f * (x0 + x1);
  g.cy = 0.5f * (y0 + y1);
  g.cz = 0.5f * (z0 + z1);
  g.hx = 0.5f * (x1 - x0);
  g.hy = 0.5f * (y1 - y0);
  g.hz = 0.5f * (z1 - z0);
  const double size = block_cells_ * map_.cell_m();
  const auto index = [&](double v, double origin) {
    return static_cast<std::int16_t>(std::clamp(static_cast<int>(std::floor((v - origin) / size)), 0, blocks_ - 1));
  };
  g.i0 = index(x0, map_.x_of(0));
  g.i1 = static_cast<std::int16_t>(index(x1, map_.x_of(0)) + 1);
  g.j0 = index(y0, map_.y_of(0));
  g.j1 = static_cast<std::int16_t>(index(y1, map_.y_of(0)) + 1);
}

void Roam::block_ranges(double x0, double y0, double x1, double y1) {
  const double size = block_cells_ * map_.cell_m();
  const auto index = [&](double v, double origin) {
    return std::clamp(static_cast<int>(std::floor((v - origin) / size)), 0, blocks_ - 1);
  };
  const int i0 = index(x0, map_.x_of(0)), i1 = index(x1, map_.x_of(0));
  const int j0 = index(y0, map_.y_of(0)), j1 = index(y1, map_.y_of(0));
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      float lo = std::numeric_limits<float>::max(), hi = -lo;
      for (int r = j * block_cells_; r <= (j + 1) * block_cells_; ++r)
        for (int c = i * block_cells_; c <= (i + 1) * block_cells_; ++c) {
          lo = std::min(lo, map_.at(c, r));
          hi = std::max(hi, map_.at(c, r));
        }
      block_zmin_[static_cast<std::size_t>(j) * blocks_ + i] = lo;
      block_zmax_[static_cast<std::size_t>(j) * blocks_ + i] = hi;
    }
}

bool Roam::visible(const Box& b) const {
  if (!cull_) return true;
  const std::size_t w = static_cast<std::size_t>(blocks_) + 1;
  return block_sat_[b.j1 * w + b.i1] - block_sat_[b.j0 * w + b.i1] - block_sat_[b.j1 * w + b.i0] +
             block_sat_[b.j0 * w + b.i0] > 0;
}

float Roam::priority(const Box& b) const {
  if (b.e <= 0.0f || !visible(b)) return 0.0f;
  const float dx = std::max(std::fabs(static_cast<float>(view_.eye[0]) - b.cx) - b.hx, 0.0f);
  const float dy = std::max(std::fabs(static_cast<float>(view_.eye[1]) - b.cy) - b.hy, 0.0f);
  const float dz = std::max(std::fabs(static_cast<float>(view_.eye[2]) - b.cz) - b.hz, 0.0f);
  const float d = std::max(std::sqrt(dx * dx + dy * dy + dz * dz), static_cast<float>(settings_.min_distance_m));
  return b.e / d;
}

void Roam::fill_merge_entry(MergeEntry& m) const {
  m.a = pool_[m.id].g;
  const std::int32_t b = pool_[m.id].base;
  m.b = b >= 0 ? pool_[b].g : Box{};
}

float Roam::diamond_priority(std::int32_t rep) const {
  const std::int32_t b = pool_[rep].base;
  return std::max(priority(pool_[rep].g), b >= 0 ? priority(pool_[b].g) : 0.0f);
}

// 32 buckets per octave from the float's exponent and top mantissa bits: monotonic, no log().
int Roam::bucket_of(float p) {
  if (!(p > 0.0f)) return 0;
  const int raw = static_cast<int>(std::bit_cast<std::uint32_t>(p) >> 18) - (80 << 5);
  return std::clamp(raw, 1, kBuckets - 1);
}

void Roam::queue_insert(std::int32_t id, int queue, float p) {
  Tri& t = pool_[id];
  t.queue = static_cast<std::uint8_t>(queue);
  t.bucket = bucket_of(p);
  t.qprev = -1;
  t.qnext = heads_[queue][t.bucket];
  if (t.qnext >= 0) pool_[t.qnext].qprev = id;
  heads_[queue][t.bucket] = id;
  if (queue == 1) {
    t.member = static_cast<std::int32_t>(split_members_.size());
    split_members_.push_back({t.g, p, t.bucket, id});
    split_hint_ = std::max(split_hint_, t.bucket);
  } else {
    t.member = static_cast<std::int32_t>(merge_members_.size());
    MergeEntry m;
    m.id = id;
    fill_merge_entry(m);
    m.p = p;
    m.bucket = t.bucket;
    merge_members_.push_back(m);
    merge_hint_ = std::min(merge_hint_, t.bucket);
  }
}

void Roam::queue_remove(std::int32_t id) {
  Tri& t = pool_[id];
  if (t.queue == 0) return;
  const int q = t.queue;
  if (t.qprev >= 0) pool_[t.qprev].qnext = t.qnext;
  else heads_[q][t.bucket] = t.qnext;
  if (t.qnext >= 0) pool_[t.qnext].qprev = t.qprev;
  const auto swap_out = [&](auto& members) {
    members[t.member] = members.back();
    pool_[members[t.member].id].member = t.member;
    members.pop_back();
  };
  if (q == 1) swap_out(split_members_);
  else swap_out(merge_members_);
  t.queue = 0;
  t.member = -1;
  t.qprev = t.qnext = -1;
}

void Roam::relink(std::int32_t id, int b) {
  Tri& t = pool_[id];
  const int q = t.queue;
  if (t.qprev >= 0) pool_[t.qprev].qnext = t.qnext;
  else heads_[q][t.bucket] = t.qnext;
  if (t.qnext >= 0) pool_[t.qnext].qprev = t.qprev;
  t.bucket = b;
  t.qprev = -1;
  t.qnext = heads_[q][b];
  if (t.qnext >= 0) pool_[t.qnext].qprev = id;
  heads_[q][b] = id;
  if (q == 1) split_hint_ = std::max(split_hint_, b);
  else merge_hint_ = std::min(merge_hint_, b);
}

std::int32_t Roam::top_split() const {
  for (int b = split_hint_; b >= 0; --b)
    if (heads_[1][b] >= 0) {
      split_hint_ = b;
      return heads_[1][b];
    }
  split_hint_ = 0;
  return -1;
}

std::int32_t Roam::bottom_merge() const {
  for (int b = std::max(merge_hint_, 0); b < kBuckets; ++b)
    if (heads_[2][b] >= 0) {
      merge_hint_ = b;
      return heads_[2][b];
    }
  merge_hint_ = kBuckets;
  return -1;
}

std::int32_t Roam::alloc_pair() {
  if (!free_pairs_.empty()) {
    const std::int32_t id = free_pairs_.back();
    free_pairs_.pop_back();
    return id;
  }
  const auto id = static_cast<std::int32_t>(pool_.size());
  pool_.resize(pool_.size() + 2);
  return id;
}

void Roam::free_pair(std::int32_t first) {
  for (std::int32_t id : {first, first + 1}) {
    const std::uint32_t epoch = pool_[id].epoch;
    pool_[id] = Tri{};
    pool_[id].epoch = epoch;  // keeps stale change records recognisable
  }
  free_pairs_.push_back(first);
}

void Roam::leaf_begins(std::int32_t id) {
  Tri& t = pool_[id];
  t.leaf_frame = frame_;
  ++t.epoch;
  added_raw_.emplace_back(id, t.epoch);
  ++leaf_count_;
  if (t.level < max_level_) queue_insert(id, 1, priority(t.g));
}

void Roam::leaf_ends(std::int32_t id) {
  Tri& t = pool_[id];
  if (t.queue == 1) queue_remove(id);
  if (t.leaf_frame != frame_) removed_raw_.push_back(static_cast<std::uint32_t>(id));
  t.leaf_frame = std::numeric_limits<std::uint32_t>::max();  // not a leaf any more
  --leaf_count_;
}

void Roam::replace_neighbour(std::int32_t in, std::int32_t old_id, std::int32_t new_id) {
  Tri& n = pool_[in];
  if (n.base == old_id) n.base = new_id;
  else if (n.left == old_id) n.left = new_id;
  else if (n.right == old_id) n.right = new_id;
}

void Roam::split_one(std::int32_t id) {
  const std::int32_t c = alloc_pair();  // may move pool_: take references afterwards
  Tri& t = pool_[id];
  Tri& lc = pool_[c];
  Tri& rc = pool_[c + 1];
  const std::uint32_t m = (t.l + t.r) / 2;  // both coordinates of l + r are even
  lc = Tri{};
  rc = Tri{};
  lc.epoch = pool_[c].epoch;
  lc.live = rc.live = 1;
  lc.a = m, lc.l = t.a, lc.r = t.l;
  rc.a = m, rc.l = t.r, rc.r = t.a;
  lc.parent = rc.parent = id;
  lc.root = rc.root = t.root;
  lc.level = rc.level = static_cast<std::uint8_t>(t.level + 1);
  lc.node = 2 * t.node;
  rc.node = 2 * t.node + 1;
  lc.base = t.left;
  lc.left = c + 1;
  rc.right = c;
  rc.base = t.right;
  t.child = c;
  if (t.left >= 0) replace_neighbour(t.left, id, c);
  if (t.right >= 0) replace_neighbour(t.right, id, c + 1);
  set_geometry(lc);
  set_geometry(rc);
  leaf_ends(id);
  leaf_begins(c);
  leaf_begins(c + 1);
  touched_.push_back(id);
}

// McNally's form of the paper's forced split: a triangle whose base neighbour is coarser first
// splits that neighbour (recursively) so that the two form a diamond, then the diamond splits.
void Roam::split(std::int32_t id) {
  if (pool_[id].child >= 0) return;
  if (pool_[id].base >= 0 && pool_[pool_[id].base].base != id) split(pool_[id].base);
  split_one(id);
  const std::int32_t b = pool_[id].base;
  if (b >= 0) {
    if (pool_[b].child >= 0) {
      const std::int32_t c = pool_[id].child, bc = pool_[b].child;
      pool_[bc].right = c + 1;
      pool_[bc + 1].left = c;
      pool_[c].right = bc + 1;
      pool_[c + 1].left = bc;
    } else {
      split(b);
    }
  }
}

std::size_t Roam::split_cost(std::int32_t id) const {
  const std::int32_t b = pool_[id].base;
  if (b < 0) return 1;
  if (pool_[b].base == id) return 2;
  return split_cost(b) + 2;
}

void Roam::merge_one(std::int32_t id) {
  const std::int32_t c = pool_[id].child;
  Tri& t = pool_[id];
  t.left = pool_[c].base;
  t.right = pool_[c + 1].base;
  if (t.left >= 0) replace_neighbour(t.left, c, id);
  if (t.right >= 0) replace_neighbour(t.right, c + 1, id);
  leaf_ends(c);
  leaf_ends(c + 1);
  free_pair(c);
  pool_[id].child = -1;
  leaf_begins(id);
  touched_.push_back(id);
}

void Roam::merge_diamond(std::int32_t rep) {
  queue_remove(rep);
  const std::int32_t b = pool_[rep].base;
  merge_one(rep);
  if (b >= 0) merge_one(b);
}

std::int32_t Roam::diamond_rep(std::int32_t id) const {
  const std::int32_t b = pool_[id].base;
  if (b >= 0 && pool_[b].base == id && pool_[b].child >= 0) return std::min(id, b);
  return id;
}

bool Roam::mergeable(std::int32_t rep) const {
  const auto children_are_leaves = [&](std::int32_t t) {
    const std::int32_t c = pool_[t].child;
    return c >= 0 && pool_[c].child < 0 && pool_[c + 1].child < 0;
  };
  if (!children_are_leaves(rep)) return false;
  const std::int32_t b = pool_[rep].base;
  if (b < 0) return true;
  return pool_[b].base == rep && children_are_leaves(b);
}

void Roam::refresh_diamond(std::int32_t id) {
  if (id < 0 || !pool_[id].live || pool_[id].child < 0) return;
  const std::int32_t rep = diamond_rep(id);
  const bool should = mergeable(rep);
  if (should && pool_[rep].queue != 2) {
    queue_insert(rep, 2, diamond_priority(rep));
  } else if (!should && pool_[rep].queue == 2) {
    queue_remove(rep);
  }
}

void Roam::reset() {
  for (const Tri& t : pool_)
    if (t.live && t.child < 0 && t.leaf_frame != frame_)
      removed_raw_.push_back(static_cast<std::uint32_t>(&t - pool_.data()));
  std::vector<std::uint32_t> epochs;
  for (const Tri& t : pool_) epochs.push_back(t.epoch);
  pool_.clear();
  free_pairs_.clear();
  for (int q = 1; q <= 2; ++q) {
    std::fill(heads_[q].begin(), heads_[q].end(), -1);
  }
  split_members_.clear();
  merge_members_.clear();
  split_hint_ = 0;
  merge_hint_ = kBuckets;
  leaf_count_ = 0;
  pool_.resize(2);
  for (std::size_t i = 0; i < 2 && i < epochs.size(); ++i) pool_[i].epoch = epochs[i];
  const std::uint32_t sw = 0, se = n_ - 1, nw = (n_ - 1) * n_, ne = nw + n_ - 1;
  Tri& r0 = pool_[0];
  r0.a = se, r0.l = ne, r0.r = sw, r0.root = 0, r0.base = 1;
  Tri& r1 = pool_[1];
  r1.a = nw, r1.l = sw, r1.r = ne, r1.root = 1, r1.base = 0;
  for (std::int32_t id : {0, 1}) {
    pool_[id].live = 1;
    set_geometry(pool_[id]);
    leaf_begins(id);
  }
}

RoamStats Roam::update(const RoamView& view) {
  view_ = view;
  cull_ = !view.frusta.empty();
  if (cull_) {
    const std::size_t w = static_cast<std::size_t>(blocks_) + 1;
    const double size = block_cells_ * map_.cell_m();
    for (int j = 0; j < blocks_; ++j)
      for (int i = 0; i < blocks_; ++i) {
        const std::size_t k = static_cast<std::size_t>(j) * blocks_ + i;
        const double h[3] = {size / 2, size / 2, 0.5 * (block_zmax_[k] - block_zmin_[k])};
        const double c[3] = {map_.x_of(0) + (i + 0.5) * size, map_.y_of(0) + (j + 0.5) * size,
                             0.5 * (block_zmax_[k] + block_zmin_[k])};
        bool seen = false;
        for (const Frustum& f : view.frusta) {
          bool inside = true;
          for (const Plane& p : f.planes)
            if (dot3(p.n, c) + p.d + std::fabs(p.n[0]) * h[0] + std::fabs(p.n[1]) * h[1] + std::fabs(p.n[2]) * h[2] < 0.0) {
              inside = false;
              break;
            }
          if (inside) {
            seen = true;
            break;
          }
        }
        block_sat_[(j + 1) * w + i + 1] = (seen ? 1 : 0) + block_sat_[j * w + i + 1] + block_sat_[(j + 1) * w + i] -
                                          block_sat_[j * w + i];
      }
  }
  // Frame-to-frame: the queues stay, only their priorities are recomputed for the new eye, and
  // only members whose bucket changed are relinked.
  for (SplitEntry& m : split_members_) {
    m.p = priority(m.box);
    const int b = bucket_of(m.p);
    if (b != m.bucket) {
      m.bucket = b;
      relink(m.id, b);
    }
  }
  for (MergeEntry& m : merge_members_) {
    m.p = std::max(priority(m.a), priority(m.b));
    const int b = bucket_of(m.p);
    if (b != m.bucket) {
      m.bucket = b;
      relink(m.id, b);
    }
  }

  RoamStats stats;
  // Splits need bucket >= threshold's bucket (over-refining by at most one bucket, 2 %); merges need
  // bucket < it, so no leaf left in the mesh exceeds the threshold unless the budget forbids.
  const int threshold = settings_.max_error_rad > 0.0 ? bucket_of(static_cast<float>(settings_.max_error_rad)) : 1;
  const std::size_t budget = settings_.max_triangles;
  const std::size_t cap = settings_.max_ops_per_update;
  std::size_t ops = 0;
  // A hard stop against any cycle the float rounding of priorities could make possible.
  const std::size_t hard_cap = 64 * (budget + pool_.size()) + 4096;
  for (;;) {
    if ((cap > 0 && ops >= cap) || ops >= hard_cap) {
      stats.converged = false;
      break;
    }
    touched_.clear();
    bool did = false;
    if (leaf_count_ > budget) {
      const std::int32_t m = bottom_merge();
      if (m < 0) break;
      merge_diamond(m);
      ++stats.merges;
      did = true;
    } else {
      const std::int32_t s = top_split();
      const int sb = s >= 0 ? pool_[s].bucket : -1;
      if (s >= 0 && sb >= threshold) {
        if (leaf_count_ + split_cost(s) <= budget) {
          const std::size_t before = touched_.size();
          split(s);
          stats.splits += touched_.size() - before;
          did = true;
        } else {
          const std::int32_t m = bottom_merge();
          const std::int32_t parent = pool_[s].parent;
          const bool own = parent >= 0 && (m == parent || m == pool_[parent].base);
          if (m >= 0 && pool_[m].bucket < sb && !own) {
            merge_diamond(m);
            ++stats.merges;
            did = true;
          }
        }
      } else {
        const std::int32_t m = bottom_merge();
        if (m >= 0 && pool_[m].bucket < threshold) {
          merge_diamond(m);
          ++stats.merges;
          did = true;
        }
      }
    }
    if (!did) break;
    ++ops;
    const std::vector<std::int32_t> touched = touched_;
    for (std::int32_t id : touched) {
      refresh_diamond(id);
      refresh_diamond(pool_[id].parent);
    }
  }

  stats.triangles = leaf_count_;
  const std::int32_t top = top_split();
  if (top >= 0)
    for (std::int32_t id = heads_[1][pool_[top].bucket]; id >= 0; id = pool_[id].qnext)
      stats.max_error_rad = std::max(stats.max_error_rad, static_cast<double>(split_members_[pool_[id].member].p));

  changes_.removed = std::move(removed_raw_);
  removed_raw_.clear();
  changes_.added.clear();
  for (const auto& [id, epoch] : added_raw_) {
    const Tri& t = pool_[id];
    if (t.live && t.child < 0 && t.epoch == epoch && t.leaf_frame == frame_)
      changes_.added.push_back({static_cast<std::uint32_t>(id), {t.a, t.l, t.r}});
  }
  added_raw_.clear();
  ++frame_;
  return stats;
}

void Roam::heights_changed(double x0, double y0, double x1, double y1) {
  const std::uint32_t sw = 0, se = n_ - 1, nw = (n_ - 1) * n_, ne = nw + n_ - 1;
  // One cell of margin: a sample on the region's edge changes the triangles on both sides.
  const double box[4] = {x0 - map_.cell_m(), y0 - map_.cell_m(), x1 + map_.cell_m(), y1 + map_.cell_m()};
  compute_error(0, 1, se, ne, sw, 0, box, true);
  compute_error(1, 1, nw, sw, ne, 0, box, true);
  block_ranges(box[0], box[1], box[2], box[3]);
  for (std::size_t id = 0; id < pool_.size(); ++id) {
    Tri& t = pool_[id];
    if (!t.live) continue;
    const Box& g = t.g;
    if (g.cx + g.hx < box[0] || g.cx - g.hx > box[2] || g.cy + g.hy < box[1] || g.cy - g.hy > box[3]) continue;
    set_geometry(t);
    if (t.queue == 1) split_members_[t.member].box = t.g;
  }
  for (MergeEntry& m : merge_members_) fill_merge_entry(m);
}

std::vector<RoamTriangle> Roam::triangles() const {
  std::vector<RoamTriangle> out;
  out.reserve(leaf_count_);
  for (std::size_t id = 0; id < pool_.size(); ++id) {
    const Tri& t = pool_[id];
    if (t.live && t.child < 0) out.push_back({static_cast<std::uint32_t>(id), {t.a, t.l, t.r}});
  }
  return out;
}

std::array<double, 3> Roam::vertex(std::uint32_t index) const {
  const int c = static_cast<int>(index % n_), r = static_cast<int>(index / n_);
  return {map_.x_of(c), map_.y_of(r), map_.at(c, r)};
}

double Roam::max_visible_error_m() const {
  double worst = 0.0;
  for (const Tri& t : pool_)
    if (t.live && t.child < 0 && visible(t.g)) worst = std::max(worst, static_cast<double>(t.g.e));
  return worst;
}

}  // namespace cabsim::terrain
