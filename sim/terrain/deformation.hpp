#pragma once
// The fine deformation layer (the DEXTER idea: resolution only where the soil is deformed). A sparse
// grid of small cells (default 5 cm) over the whole world, allocated in square tiles only where a
// wheel has pressed deformable ground. Each cell holds the height change from the base terrain in
// 0.1 mm steps: ruts below zero, the displaced berm beside them above. The depth below the
// undisturbed surface is also the soil's compaction memory (SoilState) at that place.
//
// Edits are gradual: a cell moves at most max_rate_mps * dt per call, so the collision surface under
// a resting or slow wheel never jumps. Memory is bounded by max_tiles; an edit that would need a tile
// beyond it is refused (counted), never silently reallocated over existing ruts.
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <unordered_map>
#include <vector>

#include "sim/terrain/soil.hpp"

namespace cabsim::terrain {

struct DeformationSettings {
  double cell_m = 0.05;
  int tile_cells = 64;              // a tile is tile_cells^2 cells (64 x 5 cm = 3.2 m)
  std::size_t max_tiles = 8192;     // 8192 tiles of 64^2 int16 cells = 64 MiB of heights
  // Fastest a cell may sink or rise: the rut reaches the wheel's depth while the patch passes over
  // it even at 10 m/s (0.12 m in a 30 ms pass needs 4 m/s); the vehicle keeps a wheel from riding
  // its own rut down (Vehicle::wheel_forces), so this only decides how closely the rut follows.
  double max_rate_mps = 4.0;
  double berm_fraction = 0.5;       // share of the rut's volume pushed to its sides (the rest compacts)
  double berm_width_ratio = 0.5;    // each berm's width as a fraction of the patch width
};

// A tyre's contact patch: a rectangle centred at (x, y), `length_m` along `heading_rad`.
struct WheelPatch {
  double x = 0.0, y = 0.0, heading_rad = 0.0;
  double length_m = 0.3, width_m = 0.3;
  double depth_m = 0.0;  // where the rut's bottom should end up, below the undisturbed surface
};

struct EditResult {
  double removed_m3 = 0.0;   // volume pressed out of the rut this call
  double berm_m3 = 0.0;      // volume added to the berms
  std::size_t cells = 0;     // cells changed
  std::size_t refused = 0;   // cells not edited because the tile budget was spent
};

struct Region {
  double x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // empty when x1 < x0
  bool empty() const { return x1 < x0; }
};

// When a moving wheel should press again. The layer's cells are 5 cm: re-pressing a patch that has
// moved by a millimetre changes nothing a cell can show, so a wheel presses once it has moved a
// quarter cell or 10 ms have passed, with the elapsed time (the rate limit scales with it, so the
// rut deepens as fast as with a press every tick). Pressing every 1 kHz tick was measured at about
// 4x the cost for the same ruts (tests/terrain/bench_deformation).
class RutSchedule {
public:
  // Adds dt; true (and the time to press with in `press_dt_s`) when a press is due at (x, y).
  bool due(double x, double y, double dt_s, double cell_m, double& press_dt_s) {
    pending_s_ += dt_s;
    const double moved = std::hypot(x - last_x_, y - last_y_);
    if (moved < 0.25 * cell_m && pending_s_ < 0.01) return false;
    press_dt_s = pending_s_;
    pending_s_ = 0.0;
    last_x_ = x;
    last_y_ = y;
    return true;
  }

private:
  double pending_s_ = 0.0;
  double last_x_ = 1e300, last_y_ = 1e300;
};

class DeformationLayer {
public:
  // `deformable(x, y)` says whether the material there can take a rut (false on roads).
  DeformationLayer(const DeformationSettings& settings, std::function<bool(double, double)> deformable);

  EditResult press(const WheelPatch& patch, double dt_s);

  // Height change from the base terrain at a point (bilinear between cell centres; 0 untouched).
  double delta(double x, double y) const;
  double height(double x, double y, double base_height_m) const { return base_height_m + delta(x, y); }
  // The soil's memory there: how deep it has been pressed.
  SoilState soil_state(double x, double y) const;

  std::size_t tiles() const { return tiles_.size(); }
  std::size_t memory_bytes() const;

  // DEXTER's merge: tiles whose centre is farther than `radius_m` from (x, y) (the eye, or the
  // vehicle) are packed (zlib) and their fine cells freed; their heights are kept exactly and a
  // tile is unpacked again when a wheel presses it. Returns the number of tiles packed now.
  // Reading a packed tile (delta, soil_state) decodes it into a one-tile cache: cheap for the
  // rare far query, and the values are the same. Not thread-safe (the simulation thread owns it).
  std::size_t pack_far_from(double x, double y, double radius_m);
  std::size_t packed_tiles() const { return tiles_.size() - live_tiles_; }
  // World box of everything changed since the last call (for the mesh and the physics to follow).
  Region take_changed();

  // Hand-over to another thread's copy (the live display's): every press() stamps the tiles it
  // touches with a new edit_stamp(); tiles_edited_after(s) copies, by value, the tiles stamped
  // after s, and a mirror layer apply()s them, tile for tile (so it reads the same delta() and
  // soil_state() there). A reader that keeps the stamp it last took gets each change once,
  // whoever else reads the layer. Packing stamps nothing: it changes no value.
  struct TileCopy {
    std::int32_t column = 0, row = 0;  // tile indices: the tile covers [column, column + 1) * tile side
    std::vector<std::int16_t> dz;      // tile_cells^2 cells in the layer's 0.1 mm units
  };
  std::uint64_t edit_stamp() const { return stamp_; }
  std::vector<TileCopy> tiles_edited_after(std::uint64_t stamp) const;
  // Takes the copies (std::invalid_argument on a copy of the wrong size); beyond max_tiles too,
  // since a mirror must show what its source has.
  void apply(const std::vector<TileCopy>& tiles);
  const DeformationSettings& settings() const { return settings_; }

private:
  struct Tile {
    std::vector<std::int16_t> dz;      // tile_cells^2, 0.1 mm units; empty while packed
    std::vector<std::uint8_t> packed;  // zlib of dz while far from the eye
    std::uint64_t stamp = 0;           // the edit_stamp() of the last press() that touched it
  };
  static std::uint64_t key(std::int64_t ti, std::int64_t tj);
  std::int16_t* cell(std::int64_t i, std::int64_t j, bool create, bool& refused);
  std::int16_t cell_value(std::int64_t i, std::int64_t j) const;
  void mark(double x, double y);

  DeformationSettings settings_;
  std::function<bool(double, double)> deformable_;
  std::unordered_map<std::uint64_t, std::unique_ptr<Tile>> tiles_;
  std::size_t live_tiles_ = 0;  // unpacked: what max_tiles limits
  Region changed_;
  std::uint64_t stamp_ = 0;
  void unpack(Tile& tile) const;
  const std::int16_t* cells_of(std::uint64_t key, const Tile& tile) const;
  mutable std::uint64_t cache_key_ = ~0ull;  // the packed tile last decoded for a read
  mutable std::vector<std::int16_t> cache_;
};

}  // namespace cabsim::terrain
