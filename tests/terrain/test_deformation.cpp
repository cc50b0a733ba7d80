// The sparse fine deformation layer: ruts only on deformable ground, gradual edits, berms fed by
// the rut's volume, bounded memory, and the soil's memory of the rut.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/terrain/deformation.hpp"
#include "sim/terrain/soil.hpp"

using namespace cabsim::terrain;

TEST(Deformation, RutsOnlyWhereTheMaterialIsDeformable) {
  // Road (not deformable) west of x = 10 m, mud east of it; a wheel drives east across the edge.
  DeformationLayer layer({}, [](double x, double) { return x >= 10.0; });
  for (int k = 0; k < 4000; ++k) {
    WheelPatch p;
    p.x = 8.0 + 0.001 * k;  // 4 m at 1 m/s, 1 kHz
    p.y = 5.0;
    p.depth_m = 0.08;
    layer.press(p, 0.001);
  }
  for (double x = 7.9; x < 9.99; x += 0.05) EXPECT_EQ(layer.delta(x, 5.0), 0.0) << "road at x = " << x;
  EXPECT_NEAR(layer.delta(11.0, 5.0), -0.08, 1e-4) << "the rut reached its depth in the mud";
  EXPECT_GT(layer.delta(11.0, 5.0 + 0.2), 0.0) << "berm beside the rut";
  EXPECT_EQ(layer.delta(11.0, 5.0 + 0.5), 0.0) << "beyond the berm nothing changed";
  EXPECT_NEAR(layer.soil_state(11.0, 5.0).compacted_depth_m, 0.08, 1e-4);
  EXPECT_EQ(layer.soil_state(9.0, 5.0).compacted_depth_m, 0.0);
}

TEST(Deformation, EditsAreGradualAndBermTakesItsShareOfTheVolume) {
  DeformationSettings s;
  s.max_rate_mps = 0.5;
  s.berm_fraction = 0.5;
  DeformationLayer layer(s, [](double, double) { return true; });
  WheelPatch p;
  p.x = 1.0;
  p.y = 1.0;
  p.depth_m = 0.1;
  double removed = 0.0, berm = 0.0;
  for (int k = 0; k < 10; ++k) {
    const EditResult r = layer.press(p, 0.001);
    removed += r.removed_m3;
    berm += r.berm_m3;
    // 0.5 m/s for 1 ms: at most 0.5 mm deeper per call.
    EXPECT_NEAR(layer.delta(1.0, 1.0), -0.0005 * (k + 1), 1e-4 + 1e-9);
  }
  EXPECT_GT(removed, 0.0);
  EXPECT_NEAR(berm, 0.5 * removed, 0.05 * removed);
  for (int k = 0; k < 1000; ++k) layer.press(p, 0.001);
  EXPECT_NEAR(layer.delta(1.0, 1.0), -0.1, 1e-4) << "reaches the target and stops there";
  const Region changed = layer.take_changed();
  EXPECT_FALSE(changed.empty());
  EXPECT_LT(changed.x0, 0.85);
  EXPECT_GT(changed.x1, 1.15);
  EXPECT_TRUE(layer.take_changed().empty());
}

TEST(Deformation, MemoryIsBoundedByTheTileBudget) {
  DeformationSettings s;
  s.max_tiles = 4;
  s.max_rate_mps = 0.5;
  DeformationLayer layer(s, [](double, double) { return true; });
  std::size_t refused = 0;
  for (int k = 0; k < 20; ++k) {
    WheelPatch p;
    p.x = 1.6 + 10.0 * k;  // one tile each, far apart
    p.y = 1.6;
    p.depth_m = 0.05;
    refused += layer.press(p, 0.01).refused;
  }
  EXPECT_EQ(layer.tiles(), 4u);
  EXPECT_GT(refused, 0u);
  EXPECT_LT(layer.memory_bytes(), 4 * (64 * 64 * 2 + 256));
  EXPECT_NEAR(layer.delta(1.6, 1.6), -0.005, 1e-4) << "earlier ruts are kept";
}

TEST(Deformation, SoilAndRutTogetherMakeTheSecondPassSinkLess) {
  // The soil's compaction memory is the rut depth stored in the layer.
  const SoilParams soft{};  // the defaults: about Chrono's scm_soft.json
  DeformationLayer layer({}, [](double, double) { return true; });
  WheelOnSoil w;
  w.load_n = 8000.0;
  const SoilContact first = wheel_on_soil(soft, layer.soil_state(2.0, 2.0), w);
  WheelPatch p;
  p.x = 2.0;
  p.y = 2.0;
  p.depth_m = first.after.compacted_depth_m;
  for (int k = 0; k < 1000; ++k) layer.press(p, 0.001);
  const SoilContact second = wheel_on_soil(soft, layer.soil_state(2.0, 2.0), w);
  EXPECT_LT(second.sinkage_m, first.sinkage_m / 5);
}

// DEXTER's merge: ruts far from the eye are packed away and their memory freed, yet every height
// reads back exactly, and a wheel pressing a packed tile again deepens the same rut.
TEST(Deformation, FarTilesArePackedWithoutLosingHeights) {
  DeformationLayer layer({}, [](double, double) { return true; });
  WheelPatch near_rut, far_rut;
  near_rut.depth_m = far_rut.depth_m = 0.06;
  far_rut.x = 500.0;
  far_rut.y = -300.0;
  for (int k = 0; k < 100; ++k) {
    layer.press(near_rut, 0.001);
    layer.press(far_rut, 0.001);
  }
  std::vector<double> before;
  for (double d = -0.5; d <= 0.5; d += 0.013) {
    before.push_back(layer.delta(near_rut.x + d, near_rut.y + 0.7 * d));
    before.push_back(layer.delta(far_rut.x + d, far_rut.y - 0.4 * d));
  }
  const std::size_t memory = layer.memory_bytes(), tiles = layer.tiles();
  ASSERT_GE(tiles, 5u) << "four tiles meet under the near rut, one holds the far one";
  const std::size_t packed = layer.pack_far_from(0.0, 0.0, 100.0);
  EXPECT_GE(packed, 1u);
  EXPECT_EQ(layer.packed_tiles(), packed);
  EXPECT_EQ(layer.tiles(), tiles);
  // Each packed tile frees its 64 x 64 cells (8 KiB) for a few hundred bytes of zlib.
  EXPECT_LT(layer.memory_bytes(), memory - packed * 7000) << "packing must free the far tiles' cells";
  std::size_t k = 0;
  for (double d = -0.5; d <= 0.5; d += 0.013) {
    EXPECT_EQ(layer.delta(near_rut.x + d, near_rut.y + 0.7 * d), before[k++]);
    EXPECT_EQ(layer.delta(far_rut.x + d, far_rut.y - 0.4 * d), before[k++]);
  }
  EXPECT_NEAR(layer.soil_state(far_rut.x, far_rut.y).compacted_depth_m, 0.06, 1e-3);
  // Pressing the packed place again unpacks it and deepens the rut there.
  far_rut.depth_m = 0.09;
  for (int i = 0; i < 100; ++i) layer.press(far_rut, 0.001);
  EXPECT_LT(layer.packed_tiles(), tiles);
  EXPECT_NEAR(layer.delta(far_rut.x, far_rut.y), -0.09, 1e-3);
}

TEST(Deformation, AMirrorFedTheEditedTilesReadsTheSame) {
  // The live display's copy: after each 10 ms step the mirror takes the tiles edited since the
  // stamp it last saw, and nothing else.
  DeformationLayer source({}, [](double, double) { return true; });
  DeformationLayer mirror({}, [](double, double) { return false; });  // never pressed itself
  WheelPatch p;
  p.depth_m = 0.07;
  p.y = -3.0;
  std::uint64_t seen = source.edit_stamp();
  std::size_t copies = 0, steps = 0;
  for (int step = 0; step < 200; ++step) {  // 2 s driving east at 3 m/s
    for (int k = 0; k < 10; ++k) {
      p.x = -2.0 + 0.003 * (step * 10 + k);
      source.press(p, 0.001);
    }
    const auto edited = source.tiles_edited_after(seen);
    seen = source.edit_stamp();
    copies += edited.size();
    ++steps;
    mirror.apply(edited);
  }
  EXPECT_LT(copies, 3 * steps) << "a step copies the few tiles under the wheel, not the whole layer";
  EXPECT_TRUE(source.tiles_edited_after(seen).empty()) << "nothing pressed since";
  source.pack_far_from(1000.0, 1000.0, 1.0);  // packing changes no value and stamps nothing
  EXPECT_TRUE(source.tiles_edited_after(seen).empty());
  EXPECT_EQ(mirror.tiles(), source.tiles());
  for (double x = -3.0; x < 5.0; x += 0.017)
    for (double dy = -0.4; dy <= 0.4; dy += 0.05)
      ASSERT_EQ(mirror.delta(x, p.y + dy), source.delta(x, p.y + dy)) << x << ", " << p.y + dy;
  EXPECT_LT(mirror.delta(1.0, p.y), -0.05) << "the rut is there";
  EXPECT_THROW(mirror.apply({{0, 0, std::vector<std::int16_t>(7)}}), std::invalid_argument);
}
