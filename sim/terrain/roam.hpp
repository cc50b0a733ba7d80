#pragma once
// ROAM level of detail (Duchaineau et al., "ROAMing Terrain: Real-time Optimally Adapting Meshes",
// IEEE Visualization 1997) over a Heightmap of (2^n+1) x (2^n+1) samples.
//
// The mesh is a binary triangle tree: two right isosceles root triangles cover the square, a split
// halves a triangle at its hypotenuse midpoint. Each node carries a precomputed error bound (the
// paper's nested "wedgie" thickness: the hypotenuse-midpoint error plus the larger bound of the
// two children, so the true vertical distance of the finest surface from the node's plane never
// exceeds it). The priority of a triangle is that bound seen from the eye: bound / distance from the
// eye to the wedgie's box, i.e. an upper bound of its angular (screen-space) error in radians.
// Triangles outside every frustum get priority 0: they are not refined and are merged first.
//
// Each update keeps two priority queues (bucketed, as in the paper) from the previous frame: the
// split queue (leaves) and the merge queue (mergeable diamonds). It recomputes their priorities for
// the new view, then splits the worst leaf (forced splits of base neighbours keep the mesh free of
// cracks and T-junctions) or merges the best diamond until the error threshold is met within the
// triangle budget. A renderer keeps its copy of the mesh current with the added/removed lists.
#include <array>
#include <cstdint>
#include <vector>

#include "sim/terrain/heightmap.hpp"

namespace cabsim::terrain {

// Plane n.p + d = 0; a point is inside when n.p + d >= 0. n need not be unit length.
struct Plane {
  double n[3] = {0.0, 0.0, 1.0};
  double d = 0.0;
};
// Six planes bounding a view volume (left, right, bottom, top, near, far in any order).
struct Frustum {
  std::array<Plane, 6> planes;
};

// A symmetric perspective frustum from `eye`, looking along heading (radians from +x towards +y)
// and pitch (radians, positive up), with full horizontal and vertical fields of view.
Frustum make_frustum(const std::array<double, 3>& eye, double heading_rad, double pitch_rad, double hfov_rad,
                     double vfov_rad, double near_m, double far_m);
// The cab's four windows as frusta sharing one eye: four 50 x 35 degree windows side by side at
// -75, -25, 25 and 75 degrees from the heading (the four-LCD cab, 200 degrees across). Used by the
// CLI when no calibrated frusta are given.
std::vector<Frustum> cab_window_frusta(const std::array<double, 3>& eye, double heading_rad, double near_m = 0.1,
                                       double far_m = 5000.0);

struct RoamView {
  std::array<double, 3> eye{0.0, 0.0, 0.0};
  // Refinement only inside the union of these; empty means everything is visible.
  std::vector<Frustum> frusta;
};

struct RoamSettings {
  std::size_t max_triangles = 40000;   // budget of leaf triangles (at least 2)
  double max_error_rad = 1.0 / 1200.0; // frame variance threshold: angular error bound (1 px at 1200 px/rad)
  double min_distance_m = 0.1;         // distance used when the eye is inside a node's box
  // Split/merge operations per update; 0 = until converged. A renderer at a fixed frame rate caps
  // the work per frame and lets the mesh converge over a few frames (the paper's time limit, but
  // counted in operations so that the result does not depend on the machine's speed).
  std::size_t max_ops_per_update = 0;
};

struct RoamTriangle {
  std::uint32_t id;                 // stable while the triangle is in the mesh
  std::array<std::uint32_t, 3> v;   // vertex indices, counter-clockwise seen from above (+z)
};

struct RoamChanges {
  std::vector<std::uint32_t> removed;  // ids to drop (apply first)
  std::vector<RoamTriangle> added;     // triangles to add (an id may be reused after removal)
};

struct RoamStats {
  std::size_t triangles = 0;
  std::size_t splits = 0;         // this update, forced splits included
  std::size_t merges = 0;         // diamonds merged this update
  bool converged = true;          // false when max_ops_per_update stopped the update
  double max_error_rad = 0.0;     // largest priority among leaves (bound of the angular error)
};

class Roam {
public:
  // Keeps a reference to `heightmap`; it must outlive this object. Refuses sizes other than
  // (2^n+1) x (2^n+1), n >= 1.
  explicit Roam(const Heightmap& heightmap, const RoamSettings& settings = {});

  void set_settings(const RoamSettings& settings);
  const RoamSettings& settings() const { return settings_; }

  // Adapts the mesh of the previous update to `view`. Changes since the previous update are
  // available from changes() until the next update.
  RoamStats update(const RoamView& view);
  const RoamChanges& changes() const { return changes_; }

  // Back to the two root triangles (everything merged) without touching the error bounds.
  void reset();

  // After the height map changed inside [x0,x1] x [y0,y1] (world metres): recompute the error
  // bounds there and the cached geometry of triangles in the mesh that touch it. The next
  // update re-refines for the new heights.
  void heights_changed(double x0, double y0, double x1, double y1);

  // The whole current mesh.
  std::vector<RoamTriangle> triangles() const;
  std::size_t triangle_count() const { return leaf_count_; }
  std::array<double, 3> vertex(std::uint32_t index) const;
  // Error bound (metres) of the largest leaf visible in the last update's view.
  double max_visible_error_m() const;

  const Heightmap& heightmap() const { return map_; }
  int levels() const { return max_level_; }
  // The precomputed error bound of the root's node at heap index `node` (1 = root), metres.
  float node_error_m(int root, std::uint32_t node) const;

private:
  // A node's wedgie as an axis-aligned box (centre, half extents) and its error bound e (m).
  struct Box {
    float cx = 0, cy = 0, cz = 0, hx = 0, hy = 0, hz = 0, e = 0;
    std::int16_t i0 = 0, i1 = 0, j0 = 0, j1 = 0;  // visibility blocks under it, summed-area corners
  };
  // Queue members in dense arrays, geometry copied in, so the per-frame priority pass streams
  // through memory and touches the tree only where a bucket changes.
  struct SplitEntry {
    Box box;
    float p = 0;
    std::int32_t bucket = 0, id = -1;
  };
  struct MergeEntry {
    Box a, b;  // the diamond's two halves (b.e = 0 on the map's border)
    float p = 0;
    std::int32_t bucket = 0, id = -1;
  };
  struct Tri {
    std::uint32_t a, l, r;  // apex, then the hypotenuse from l to r; (a, l, r) counter-clockwise
    std::int32_t left = -1, right = -1, base = -1;  // neighbours across a-l, a-r and l-r
    std::int32_t parent = -1, child = -1;           // left child; the right child is child + 1
    std::uint32_t node = 1;                         // heap index in its root's tree
    std::uint8_t root = 0, level = 0;
    std::uint8_t queue = 0;   // 0 none, 1 split queue (a leaf), 2 merge queue (a diamond's representative)
    std::uint8_t live = 0;
    std::int32_t qprev = -1, qnext = -1, bucket = -1, member = -1;
    Box g;  // the wedgie's box and error bound
    std::uint32_t leaf_frame = 0, epoch = 0;
  };

  float priority(const Box& b) const;
  float diamond_priority(std::int32_t rep) const;
  void fill_merge_entry(MergeEntry& m) const;
  void set_geometry(Tri& t);
  std::int32_t alloc_pair();
  void free_pair(std::int32_t first);
  void split(std::int32_t t);
  void split_one(std::int32_t t);
  void merge_diamond(std::int32_t t);
  void merge_one(std::int32_t t);
  std::size_t split_cost(std::int32_t t) const;
  bool mergeable(std::int32_t t) const;
  std::int32_t diamond_rep(std::int32_t t) const;
  void refresh_diamond(std::int32_t t);
  void leaf_begins(std::int32_t t);
  void leaf_ends(std::int32_t t);
  void queue_insert(std::int32_t t, int queue, float p);
  void queue_remove(std::int32_t t);
  void relink(std::int32_t t, int bucket);
  static int bucket_of(float p);
  std::int32_t top_split() const;
  std::int32_t bottom_merge() const;
  void replace_neighbour(std::int32_t in, std::int32_t old_id, std::int32_t new_id);
  float compute_error(int root, std::uint32_t node, std::uint32_t a, std::uint32_t l, std::uint32_t r, int level,
                      const double box[4], bool only_box);
  bool visible(const Box& b) const;
  void block_ranges(double x0, double y0, double x1, double y1);

  const Heightmap& map_;
  RoamSettings settings_;
  int n_ = 0;          // samples per side = 2^k + 1
  int max_level_ = 0;  // level of the finest triangles (2k)
  std::array<std::vector<float>, 2> error_;  // per root, heap index 1 .. 2^max_level - 1

  std::vector<Tri> pool_;
  std::vector<std::int32_t> free_pairs_;
  std::size_t leaf_count_ = 0;

  static constexpr int kBuckets = 2560;
  std::array<std::vector<std::int32_t>, 3> heads_;   // bucket list heads per queue (index 1, 2)
  std::vector<SplitEntry> split_members_;
  std::vector<MergeEntry> merge_members_;
  mutable int split_hint_ = 0;
  mutable int merge_hint_ = kBuckets;

  // The view being served (frusta and eye in float for the per-frame recompute).
  RoamView view_;
  // Visibility in blocks of the map: each block's box (its samples' height range) is tested against
  // the frusta once per frame; a node is visible when any block under it is (a summed-area table
  // answers that in four reads). Conservative: a visible terrain point always lies in a visible
  // block. Rejected: testing every queue member's box against all 24 planes each frame, which
  // cost ~3x the rest of the update on the 1025^2 map.
  int blocks_ = 1, block_cells_ = 1;
  std::vector<float> block_zmin_, block_zmax_;
  std::vector<std::int32_t> block_sat_;  // (blocks_+1)^2 prefix sums of visible blocks
  bool cull_ = false;
  std::uint32_t frame_ = 0;
  std::vector<std::int32_t> touched_;
  RoamChanges changes_;
  std::vector<std::pair<std::int32_t, std::uint32_t>> added_raw_;
  std::vector<std::uint32_t> removed_raw_;
};

}  // namespace cabsim::terrain
