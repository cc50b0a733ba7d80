// A scenario can lay an imported road on the terrain ([[road_surface]]): the real Adams road
// profile of ../shared/data (10 m wide, along x), raised over the training ground, carries the
// vehicle, and a malformed entry is refused with the scenario's file and line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "sim/core/paths.hpp"
#include "sim/session/session.hpp"
#include "sim/terrain/static_surface.hpp"
#include "tests/support/test_support.hpp"

using namespace cabsim;
namespace fs = std::filesystem;

namespace {
fs::path write_scenario(const std::string& name, const std::string& road_table) {
  const fs::path dir = fs::temp_directory_path() / ("cabsim_road_surface_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path content = source_dir() / "content";
  std::ofstream out(dir / name);
  out << "title = \"Road surface\"\n"
      << "terrain = \"" << (content / "terrains/training_ground.toml").string() << "\"\n"
      << "surfaces = \"" << (content / "surfaces.toml").string() << "\"\n"
      << "vehicle = \"" << (content / "vehicles/light_utility_4x4.toml").string() << "\"\n"
      << "duration_s = 3.0\n[start]\nx_m = 0.0\ny_m = -80.0\nyaw_deg = 0.0\n"
      << road_table;
  return dir / name;
}
}  // namespace

TEST(RoadSurface, AnImportedRoadCarriesTheVehicle) {
  const fs::path crg = fs::path(CABSIM_SHARED_DATA) / "roads/Plateau_Road.rdf";
  const auto road = terrain::load_static_surface(crg);
  // Lay the road so that its first reference-line point is under the start, 1.5 m above ground.
  terrain::SurfaceHit hit;
  const double rx = 0.5 * (road->min_corner()[0] + road->max_corner()[0]);
  const double ry = 0.5 * (road->min_corner()[1] + road->max_corner()[1]);
  ASSERT_TRUE(road->height_at(rx, ry, hit));
  session::SessionOptions o;
  o.fast = true;
  o.quiet = true;
  o.duration_s = 3.0;
  o.scenario_file = write_scenario("plain.toml", "");
  const double ground = [&] {
    session::Session probe(o);
    return probe.terrain().height(0.0, -80.0);
  }();
  const double dz = ground + 1.5 - hit.z;
  std::ostringstream table;
  table << "[[road_surface]]\nfile = \"" << crg.string() << "\"\noffset_m = [" << -rx << ", " << -80.0 - ry << ", " << dz
        << "]\n";
  o.scenario_file = write_scenario("raised.toml", table.str());
  session::Session s(o);
  EXPECT_NEAR(s.terrain().height(0.0, -80.0), ground + 1.5, 1e-4);
  s.run();
  // At rest on the road: the CG about a ride height above the road surface, not above the ground.
  const double z = s.signals().value(s.signals().resolve("vehicle/z"));
  EXPECT_GT(z, ground + 1.5) << "the vehicle fell through the imported road";
  EXPECT_LT(z, ground + 1.5 + 1.5);
  EXPECT_EQ(s.signals().value(s.signals().resolve("vehicle/physics_ok")), 1.0);
}

TEST(RoadSurface, MalformedEntriesAreRefusedWithTheLine) {
  session::SessionOptions o;
  o.quiet = true;
  o.scenario_file = write_scenario("bad_axis.toml", "[[road_surface]]\nfile = \"x.rdf\"\nvrml_up_axis = \"w\"\n");
  const std::string axis = test::error_of([&] { session::Session s(o); }).what();
  EXPECT_NE(axis.find("bad_axis.toml:12"), std::string::npos) << axis;
  EXPECT_NE(axis.find("vrml_up_axis"), std::string::npos) << axis;
  o.scenario_file = write_scenario("missing.toml", "[[road_surface]]\nfile = \"no_such_road.rdf\"\n");
  const std::string missing = test::error_of([&] { session::Session s(o); }).what();
  EXPECT_NE(missing.find("no_such_road.rdf"), std::string::npos) << missing;
  o.scenario_file = write_scenario("unknown.toml", "[[road_surface]]\nfile = \"x.rdf\"\nofset_m = [0, 0, 0]\n");
  const std::string unknown = test::error_of([&] { session::Session s(o); }).what();
  EXPECT_NE(unknown.find("offset_m"), std::string::npos) << unknown;
}
