#include "sim/app/bench_command.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>

#include <btBulletDynamicsCommon.h>
#include <BulletCollision/CollisionShapes/btHeightfieldTerrainShape.h>
#include <nlohmann/json.hpp>

#include "sim/core/constants.hpp"
#include "sim/core/paths.hpp"
#include "sim/session/session.hpp"
#include "sim/terrain/roam.hpp"
#include "sim/vehicle/vehicle_def.hpp"
#include "sim/app/rooms.hpp"
#include "sim/core/cpu_time.hpp"

namespace cabsim::app {

namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

struct FullModel {
  double tick_us;          // CPU time per tick
  double realtime_factor;  // simulated over CPU seconds
  double wall_realtime_factor;
};

// The whole session per tick: game manager, Bullet step, our tyres, suspension, driveline and
// the virtual driver, on the default scenario's terrain and course, no log or recording.
FullModel full_model(const fs::path& vehicle, double seconds) {
  session::SessionOptions o;
  o.vehicle_file = vehicle;
  o.duration_s = seconds;
  o.fast = true;
  o.quiet = true;
  session::Session s(o);
  const double cpu0 = thread_cpu_s();
  const nlohmann::json summary = s.run();
  const double cpu = thread_cpu_s() - cpu0;
  const double ticks = seconds / s.manager().clock().tick_s();
  return {cpu / ticks * 1e6, seconds / cpu, summary["realtime_factor"].get<double>()};
}

// Bullet's own raycast vehicle with the same wheel count, mass and axle layout on the same
// heightfield, driven straight with a constant engine force: the baseline the issue names.
double bare_bullet_tick_us(const vehicle::VehicleDef& def, const terrain::Terrain& terrain, double seconds) {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher(&config);
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world(&dispatcher, &broadphase, &solver, &config);
  world.setGravity(btVector3(0, 0, static_cast<float>(-gravity_mps2)));
  terrain::Heightmap heights = terrain.heightmap();  // a copy: Bullet keeps a pointer to it
  const double lo = heights.min_height_m() - 5.0, hi = heights.max_height_m() + 5.0;
  btHeightfieldTerrainShape ground_shape(heights.columns(), heights.rows(), heights.heights().data(), 1.0f,
                                         static_cast<btScalar>(lo), static_cast<btScalar>(hi), 2, PHY_FLOAT, true);
  ground_shape.setLocalScaling(btVector3(static_cast<btScalar>(heights.cell_m()), static_cast<btScalar>(heights.cell_m()), 1));
  btTransform gt;
  gt.setIdentity();
  gt.setOrigin(btVector3(static_cast<btScalar>(heights.def().origin_x_m + 0.5 * heights.size_x_m()),
                         static_cast<btScalar>(heights.def().origin_y_m + 0.5 * heights.size_y_m()),
                         static_cast<btScalar>(0.5 * (lo + hi))));
  btRigidBody ground(btRigidBody::btRigidBodyConstructionInfo(0.0f, nullptr, &ground_shape));
  ground.setWorldTransform(gt);
  world.addRigidBody(&ground);

  const auto& c = def.chassis;
  btBoxShape box(btVector3(static_cast<btScalar>(0.5 * c.body_size_m[0]), static_cast<btScalar>(0.5 * c.body_size_m[1]),
                           static_cast<btScalar>(0.5 * c.body_size_m[2])));
  btTransform start;
  start.setIdentity();
  start.setOrigin(btVector3(-100.0f, -80.0f, static_cast<btScalar>(terrain.height(-100.0, -80.0) + c.cg_height_m)));
  btDefaultMotionState motion(start);
  btRigidBody chassis(btRigidBody::btRigidBodyConstructionInfo(
      static_cast<btScalar>(c.mass_kg), &motion, &box,
      btVector3(static_cast<btScalar>(c.inertia_kgm2[0]), static_cast<btScalar>(c.inertia_kgm2[1]),
                static_cast<btScalar>(c.inertia_kgm2[2]))));
  chassis.setActivationState(DISABLE_DEACTIVATION);
  world.addRigidBody(&chassis);
  btRaycastVehicle::btVehicleTuning tuning;
  tuning.m_maxSuspensionForce = static_cast<btScalar>(c.mass_kg * gravity_mps2 * 2.0);  // the default 6 kN is far too low
  btDefaultVehicleRaycaster raycaster(&world);
  btRaycastVehicle car(tuning, &chassis, &raycaster);
  car.setCoordinateSystem(1, 2, 0);  // right = y, up = z, forward = x
  world.addAction(&car);
  // The wheels where cabsim places them, each with its axle's tyre radius.
  const std::vector<vehicle::WheelPlace> places = vehicle::wheel_layout(def, vehicle::AxleTyres(def));
  for (std::size_t a = 0; a < def.axles.size(); ++a)
    for (int side : {1, -1}) {
      const auto& axle = def.axles[a];
      const double radius = places[2 * a].radius_m;
      btWheelInfo& w = car.addWheel(btVector3(static_cast<btScalar>(axle.x_m), static_cast<btScalar>(side * 0.5 * axle.track_m),
                                              static_cast<btScalar>(axle.hardpoint_z_m)),
                                    btVector3(0, 0, -1), btVector3(0, -1, 0), static_cast<btScalar>(axle.suspension.rest_length_m),
                                    static_cast<btScalar>(radius), tuning, axle.max_steer_deg != 0.0);
      w.m_suspensionStiffness = static_cast<btScalar>(axle.suspension.spring_n_per_m / (c.mass_kg / def.wheel_count()));
      w.m_frictionSlip = 1.0f;
    }
  for (int i = 0; i < car.getNumWheels(); ++i) car.applyEngineForce(static_cast<btScalar>(0.1 * c.mass_kg), i);
  const int steps = static_cast<int>(seconds * 1000.0);
  const double cpu0 = thread_cpu_s();
  for (int i = 0; i < steps; ++i) world.stepSimulation(0.001f, 0, 0.001f);
  const double cpu = thread_cpu_s() - cpu0;
  world.removeAction(&car);
  world.removeRigidBody(&chassis);
  world.removeRigidBody(&ground);
  return cpu / steps * 1e6;
}

// The eye driving the default course at 20 m/s, a frame every 1/60 s, 40 000-triangle budget.
nlohmann::json roam_update_ms(const terrain::Terrain& terrain) {
  terrain::Roam roam(terrain.heightmap());
  constexpr int kFrames = 600;
  double total = 0.0;
  for (int f = 0; f < kFrames + 5; ++f) {
    const double s = 20.0 * f / 60.0;  // metres along the south straight and round the east bend
    const double x = -100.0 + std::min(s, 220.0);
    const double a = std::max(0.0, s - 220.0) / 80.0;
    const double px = s <= 220.0 ? x : 120.0 + 80.0 * std::sin(a), py = s <= 220.0 ? -80.0 : -80.0 * std::cos(a);
    const double heading = s <= 220.0 ? 0.0 : a;
    terrain::RoamView view;
    view.eye = {px, py, terrain.height(px, py) + 2.0};
    view.frusta = terrain::cab_window_frusta(view.eye, heading);
    const auto t0 = Clock::now();
    roam.update(view);
    if (f >= 5) total += seconds_since(t0) * 1e3;  // the first frames build the mesh from its roots
  }
  return total / kFrames;
}

}  // namespace

void register_bench_command(CLI::App& app) {
  auto seconds = std::make_shared<double>(10.0);
  CLI::App* bench = app.add_subcommand("bench", "Print the cost of a physics tick per shipped vehicle beside a bare "
                                                "btRaycastVehicle (CPU time), and the washout, ROAM and render figures (JSON)");
  bench->add_option("--seconds", *seconds, "Simulated seconds per vehicle")->check(CLI::Range(1.0, 600.0))->capture_default_str();
  bench->callback([seconds] {
    session::SessionOptions o;
    o.quiet = true;
    session::Session reference(o);  // the default terrain, for the baseline, ROAM and render
    nlohmann::json vehicles = nlohmann::json::array();
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(resolve_content_path("content/vehicles")))
      if (e.path().extension() == ".toml") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) {
      const vehicle::VehicleDef def = vehicle::load_vehicle_def(read_toml_file(f));
      const FullModel full = full_model(f, *seconds);
      const double bare = bare_bullet_tick_us(def, reference.terrain(), *seconds);
      vehicles.push_back({{"name", def.name}, {"wheels", def.wheel_count()}, {"physics_tick_us", full.tick_us},
                          {"bullet_baseline_tick_us", bare}, {"ratio", full.tick_us / bare},
                          {"realtime_factor", full.realtime_factor}, {"wall_realtime_factor", full.wall_realtime_factor}});
    }
    // CONTRACT's keys are always there: a figure of a room this build leaves out is null.
    nlohmann::json out = {{"vehicles", vehicles},
                          {"washout_step_us", nullptr},
                          {"roam_update_ms", roam_update_ms(reference.terrain())},
                          {"render_frame_ms", nullptr}};
    for (const BenchFigure& figure : room_bench_figures()) out[figure.name] = figure.measure(reference.terrain());
    std::cout << out.dump(2) << "\n";
  });
}

}  // namespace cabsim::app
