// A scenario can lay an imported road on the terrain ([[road_surface]]): the real Adams road
// profile of tests/data (10 m wide, along x), raised over the training ground, carries the
// vehicle, and a malformed entry is refused with the scenario's file and line.
#include <gtest/gtest.h>

#include <filesystem>
#include <cmath>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>

#include <unistd.h>

#include "sim/core/paths.hpp"
#include "sim/session/session.hpp"
#include "sim/terrain/import_rdf.hpp"
#include "sim/terrain/road_tool.hpp"
#include "sim/terrain/static_surface.hpp"
#include "tests/support/test_support.hpp"

using namespace cabsim;
namespace fs = std::filesystem;

namespace {
fs::path write_scenario(const std::string& name, const std::string& road_table) {
  const fs::path dir = fs::temp_directory_path() / ("cabsim_road_surface_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path content = data_root() / "content";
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
  const fs::path crg = fs::path(CABSIM_SAMPLE_DATA) / "roads/Plateau_Road.rdf";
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

// The friction of each element of an Adams road (MU) reaches the tyres: the same stop from
// 15 m/s on a road written with MU 0.3 is more than twice as long as on one with MU 1.
TEST(RoadSurface, TheRoadsFrictionPerElementReachesTheTyres) {
  const fs::path dir = fs::temp_directory_path() / ("cabsim_road_mu_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  double stop_m[2] = {0.0, 0.0};
  const double mu[2] = {1.0, 0.3};
  for (int k = 0; k < 2; ++k) {
    // A straight road 200 m east from x = -20 along y = -80, 10 m wide, 0.5 m above the ground.
    session::SessionOptions probe_options;
    probe_options.quiet = true;
    probe_options.scenario_file = write_scenario("probe.toml", "");
    const double ground = session::Session(probe_options).terrain().height(0.0, -80.0);
    std::vector<terrain::RoadAxisPoint> axis;
    for (double x = -20.0; x <= 180.0; x += 5.0) axis.push_back({x, -80.0, ground + 0.5, 0.0, 10.0, mu[k], 0});
    const fs::path rdf = dir / ("road_mu" + std::to_string(k) + ".rdf");
    terrain::write_rdf_3d(rdf, terrain::road_mesh(axis), "test road");
    session::SessionOptions o;
    o.fast = true;
    o.quiet = true;
    o.duration_s = 8.0;
    // No course: the virtual driver holds the vehicle still, so it brakes from the start speed.
    o.scenario_file = write_scenario("mu" + std::to_string(k) + ".toml",
                                     "[[road_surface]]\nfile = \"" + rdf.string() + "\"\nsurface = \"asphalt_dry\"\n");
    std::string text;
    {
      std::ifstream in(o.scenario_file);
      text.assign(std::istreambuf_iterator<char>(in), {});
    }
    const auto at = text.find("[start]\n");
    text.insert(at + 8, "speed_mps = 15.0\n");
    std::ofstream(o.scenario_file) << text;
    session::Session s(o);
    s.run();
    stop_m[k] = s.signals().value(s.signals().resolve("vehicle/x"));
    EXPECT_LT(std::fabs(s.signals().value(s.signals().resolve("vehicle/speed"))), 1.0) << "MU " << mu[k];
  }
  EXPECT_GT(stop_m[0], 5.0);
  EXPECT_GT(stop_m[1], 2.0 * stop_m[0]);
  std::cout << "[ road mu ] stops: MU 1 " << stop_m[0] << " m, MU 0.3 " << stop_m[1] << " m\n";
}
