// The C API of c_api.h: one vehicle on one ground, on the same GameManager / PhysicsWorld /
// Vehicle set-up as the maneuver rig (maneuver.cpp), stepped by the caller one sample time (a
// whole number of 1 ms ticks) at a time. Every entry point catches everything: a C caller cannot
// catch a C++ exception, and one escaping through the boundary would abort the host program.
#include "sim/vehicle/c_api.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <new>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <LinearMath/btMotionState.h>

#include "sim/core/config.hpp"
#include "sim/core/error.hpp"
#include "sim/core/game_manager.hpp"
#include "sim/core/paths.hpp"
#include "sim/terrain/terrain.hpp"
#include "sim/vehicle/physics_world.hpp"
#include "sim/vehicle/vehicle.hpp"
#include "sim/vehicle/vehicle_def.hpp"

namespace {

using namespace cabsim;
namespace fs = std::filesystem;

thread_local std::string last_error;

// A refusal with its status code; anything else thrown inside is mapped by guarded().
class Refused : public std::runtime_error {
public:
  Refused(int code, const std::string& what) : std::runtime_error(what), code_(code) {}
  int code() const { return code_; }

private:
  int code_;
};

template <class F>
int guarded(F&& body) noexcept {
  try {
    return body();
  } catch (const Refused& e) {
    last_error = e.what();
    return e.code();
  } catch (const InputError& e) {
    last_error = e.what();
    return CABSIM_ERR_INPUT_FILE;
  } catch (const std::bad_alloc&) {
    last_error = "out of memory";
    return CABSIM_ERR_INTERNAL;
  } catch (const std::exception& e) {
    last_error = std::string("internal error: ") + e.what();
    return CABSIM_ERR_INTERNAL;
  } catch (...) {
    last_error = "internal error: unknown exception";
    return CABSIM_ERR_INTERNAL;
  }
}

void require_pointer(const void* p, const char* what) {
  if (!p) throw Refused(CABSIM_ERR_NULL_POINTER, std::string(what) + " is NULL");
}

std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string hex(unsigned v) {
  std::ostringstream s;
  s << std::hex << v;
  return s.str();
}

// NaN fails every comparison, so `!(lo <= v && v <= hi)` refuses it with the same message.
void require_range(const char* what, double v, double lo, double hi, const char* unit) {
  if (!(lo <= v && v <= hi))
    throw Refused(CABSIM_ERR_INVALID_ARGUMENT, std::string(what) + " = " + number(v) + " is out of range; allowed " +
                                                   number(lo) + " to " + number(hi) + (*unit ? " " : "") + unit);
}

void require_finite(const char* what, double v, const char* unit) {
  if (!std::isfinite(v))
    throw Refused(CABSIM_ERR_INVALID_ARGUMENT, std::string(what) + " = " + number(v) + " " + unit + " is not finite");
}

// The flat test ground of `cabsim maneuver` (maneuver.cpp's make_ground with grade 0): a 5 km
// square plane in 25 m cells. A plane is exact on any grid, so the coarse cells lose nothing.
constexpr int kGroundSamples = 201;
constexpr double kGroundCell = 25.0;
constexpr double kGroundHalf = 0.5 * (kGroundSamples - 1) * kGroundCell;

std::unique_ptr<terrain::Terrain> flat_ground(terrain::SurfaceTable surfaces, int surface) {
  terrain::HeightmapDef grid;
  grid.cell_m = kGroundCell;
  grid.origin_x_m = -kGroundHalf;
  grid.origin_y_m = -kGroundHalf;
  std::vector<float> heights(static_cast<std::size_t>(kGroundSamples) * kGroundSamples, 0.0f);
  terrain::Heightmap map(kGroundSamples, kGroundSamples, std::move(heights), grid);
  return std::make_unique<terrain::Terrain>(std::move(map), std::move(surfaces), surface);
}

vehicle::VehicleDef load_vehicle(const char* file) {
  return vehicle::load_vehicle_def(read_toml_file(resolve_content_path(file)));
}

terrain::SurfaceTable load_surfaces(const char* file) {
  return terrain::SurfaceTable::load_file(resolve_content_path(file ? file : "content/surfaces.toml"));
}

// The signals the state struct is filled from, resolved once at init.
struct StateSignals {
  SignalId x, y, z, roll, pitch, yaw, vx, vy, vz, p, q, r, fx, fy, fz, speed, rpm, gear, running, physics_ok;

  explicit StateSignals(const SignalTable& s)
      : x(s.resolve("vehicle/x")), y(s.resolve("vehicle/y")), z(s.resolve("vehicle/z")),
        roll(s.resolve("vehicle/roll")), pitch(s.resolve("vehicle/pitch")), yaw(s.resolve("vehicle/yaw")),
        vx(s.resolve("vehicle/vx")), vy(s.resolve("vehicle/vy")), vz(s.resolve("vehicle/vz")),
        p(s.resolve("vehicle/p")), q(s.resolve("vehicle/q")), r(s.resolve("vehicle/r")),
        fx(s.resolve("vehicle/fx")), fy(s.resolve("vehicle/fy")), fz(s.resolve("vehicle/fz")),
        speed(s.resolve("vehicle/speed")), rpm(s.resolve("engine/rpm")), gear(s.resolve("driveline/gear")),
        running(s.resolve("engine/running")), physics_ok(s.resolve("vehicle/physics_ok")) {}
};

// World velocity into the vehicle frame: v_body = R^T v, R = Rz(yaw) Ry(pitch) Rx(roll).
void to_vehicle_frame(double roll, double pitch, double yaw, const double v[3], double out[3]) {
  const double cf = std::cos(roll), sf = std::sin(roll), ct = std::cos(pitch), st = std::sin(pitch);
  const double cp = std::cos(yaw), sp = std::sin(yaw);
  const double R[3][3] = {{cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf},
                          {sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf},
                          {-st, ct * sf, ct * cf}};
  for (int i = 0; i < 3; ++i) out[i] = R[0][i] * v[0] + R[1][i] * v[1] + R[2][i] * v[2];
}

}  // namespace

struct cabsim_vehicle {
  vehicle::VehicleDef def;
  // The ground as loaded, so that init can build it afresh (ruts of a deformable surface are
  // part of the state a restart must undo).
  terrain::SurfaceTable surfaces;
  std::optional<terrain::TerrainDef> terrain_def;  // empty: the flat ground of flat_surface
  int flat_surface = 0;

  double x_m = 0.0, y_m = 0.0;
  std::optional<double> z_m;  // empty: on the ground at ride height
  double roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0, speed_mps = 0.0;
  std::int64_t ticks_per_step = 10;
  DriverInput input;

  // Declared in this order so that the manager (whose actors point into the terrain) goes first.
  std::unique_ptr<terrain::Terrain> terrain;
  std::unique_ptr<GameManager> manager;
  vehicle::Vehicle* vehicle = nullptr;
  std::optional<StateSignals> signals;
  bool stepped = false;

  std::unique_ptr<terrain::Terrain> build_ground() const {
    if (terrain_def) return std::make_unique<terrain::Terrain>(*terrain_def, surfaces);
    return flat_ground(surfaces, flat_surface);
  }
};

namespace {

cabsim_vehicle& initialised(cabsim_vehicle* v) {
  require_pointer(v, "vehicle");
  if (!v->manager) throw Refused(CABSIM_ERR_STATE, "the vehicle is not initialised: call cabsim_vehicle_init first");
  return *v;
}

const cabsim_vehicle& initialised(const cabsim_vehicle* v) { return initialised(const_cast<cabsim_vehicle*>(v)); }

void check_start_point(const cabsim_vehicle& v, const terrain::Terrain& ground) {
  const terrain::Heightmap& map = ground.heightmap();
  if (!map.contains(v.x_m, v.y_m)) {
    const double x0 = map.def().origin_x_m, y0 = map.def().origin_y_m;
    throw Refused(CABSIM_ERR_INVALID_ARGUMENT, "initial point (" + number(v.x_m) + ", " + number(v.y_m) +
                                                   ") m is off the ground; allowed x " + number(x0) + " to " +
                                                   number(x0 + map.size_x_m()) + " m, y " + number(y0) + " to " +
                                                   number(y0 + map.size_y_m()) + " m");
  }
  if (v.z_m && !(*v.z_m > ground.height(v.x_m, v.y_m)))
    throw Refused(CABSIM_ERR_INVALID_ARGUMENT, "initial z = " + number(*v.z_m) + " m is not above the ground (" +
                                                   number(ground.height(v.x_m, v.y_m)) + " m) at that point");
}

// An explicit start height: the vehicle is built at ride height, then lifted (or lowered) to z
// before the first tick, so it falls onto its wheels from there.
void move_to_height(vehicle::Vehicle& vehicle, double z_m) {
  btRigidBody& body = vehicle.chassis();
  btTransform t = body.getWorldTransform();
  t.setOrigin(btVector3(t.getOrigin().x(), t.getOrigin().y(), static_cast<btScalar>(z_m)));
  body.setCenterOfMassTransform(t);
  if (body.getMotionState()) body.getMotionState()->setWorldTransform(t);
}

// Builds the world on a handle that holds none (created, or torn down by cabsim_vehicle_init).
int init(cabsim_vehicle& v) {
  v.stepped = false;
  if (!v.terrain) v.terrain = v.build_ground();
  check_start_point(v, *v.terrain);
  auto manager = std::make_unique<GameManager>(ClockDef{});
  terrain::declare_surface_signals(manager->signals(), v.terrain->surfaces());
  auto& physics = manager->add_game_actor<vehicle::PhysicsWorld>(*v.terrain);
  const vehicle::StartPose start{.x_m = v.x_m, .y_m = v.y_m, .yaw_rad = v.yaw_rad, .speed_mps = v.speed_mps,
                                 .pitch_rad = v.pitch_rad, .roll_rad = v.roll_rad};
  auto& vehicle = manager->add_game_actor<vehicle::Vehicle>(v.def, physics, manager->signals(), start);
  if (v.z_m) move_to_height(vehicle, *v.z_m);
  vehicle.set_input(v.input);
  v.signals.emplace(manager->signals());
  v.vehicle = &vehicle;
  v.manager = std::move(manager);
  return CABSIM_OK;
}

int create(vehicle::VehicleDef def, terrain::SurfaceTable surfaces, std::optional<terrain::TerrainDef> terrain_def,
           int flat_surface, cabsim_vehicle** out) {
  auto v = std::make_unique<cabsim_vehicle>();
  v->def = std::move(def);
  v->surfaces = std::move(surfaces);
  v->terrain_def = std::move(terrain_def);
  v->flat_surface = flat_surface;
  v->terrain = v->build_ground();  // a bad height map or surface name is reported here, not at init
  *out = v.release();
  return CABSIM_OK;
}

}  // namespace

extern "C" {

int cabsim_last_error(char* buffer, size_t buffer_size) {
  if (!buffer || buffer_size == 0) return CABSIM_ERR_NULL_POINTER;
  const std::size_t n = std::min(last_error.size(), buffer_size - 1);
  std::memcpy(buffer, last_error.data(), n);
  buffer[n] = '\0';
  return CABSIM_OK;
}

int cabsim_driver_input_default(cabsim_driver_input* input) {
  return guarded([&] {
    require_pointer(input, "input");
    const DriverInput d;
    *input = cabsim_driver_input{d.steer, d.throttle, d.brake, d.clutch, d.gear, d.buttons};
    return CABSIM_OK;
  });
}

int cabsim_vehicle_create_flat(const char* vehicle_toml, const char* surfaces_toml, const char* surface_name,
                               cabsim_vehicle** out) {
  return guarded([&] {
    require_pointer(out, "out");
    *out = nullptr;
    require_pointer(vehicle_toml, "vehicle_toml");
    require_pointer(surface_name, "surface_name");
    vehicle::VehicleDef def = load_vehicle(vehicle_toml);
    terrain::SurfaceTable surfaces = load_surfaces(surfaces_toml);
    int surface = 0;
    try {
      surface = surfaces.index_of(surface_name);
    } catch (const InputError& e) {
      throw Refused(CABSIM_ERR_INVALID_ARGUMENT, e.what());
    }
    return create(std::move(def), std::move(surfaces), std::nullopt, surface, out);
  });
}

int cabsim_vehicle_create_terrain(const char* vehicle_toml, const char* terrain_toml, const char* surfaces_toml,
                                  cabsim_vehicle** out) {
  return guarded([&] {
    require_pointer(out, "out");
    *out = nullptr;
    require_pointer(vehicle_toml, "vehicle_toml");
    require_pointer(terrain_toml, "terrain_toml");
    vehicle::VehicleDef def = load_vehicle(vehicle_toml);
    terrain::TerrainDef terrain_def = terrain::load_terrain_def(read_toml_file(resolve_content_path(terrain_toml)));
    return create(std::move(def), load_surfaces(surfaces_toml), std::move(terrain_def), 0, out);
  });
}

int cabsim_vehicle_set_initial_position(cabsim_vehicle* vehicle, double x_m, double y_m, double z_m) {
  return guarded([&] {
    require_pointer(vehicle, "vehicle");
    require_finite("initial x", x_m, "m");
    require_finite("initial y", y_m, "m");
    require_finite("initial z", z_m, "m");
    vehicle->x_m = x_m;
    vehicle->y_m = y_m;
    vehicle->z_m = z_m;
    return CABSIM_OK;
  });
}

int cabsim_vehicle_set_initial_position_on_ground(cabsim_vehicle* vehicle, double x_m, double y_m) {
  return guarded([&] {
    require_pointer(vehicle, "vehicle");
    require_finite("initial x", x_m, "m");
    require_finite("initial y", y_m, "m");
    vehicle->x_m = x_m;
    vehicle->y_m = y_m;
    vehicle->z_m.reset();
    return CABSIM_OK;
  });
}

int cabsim_vehicle_set_initial_angles(cabsim_vehicle* vehicle, double roll_rad, double pitch_rad, double yaw_rad) {
  return guarded([&] {
    require_pointer(vehicle, "vehicle");
    // Beyond about 70 degrees of tilt the ride-height placement (1 / cos of the tilt) is
    // meaningless: a vehicle that steep is on its side, not on its wheels.
    require_range("initial roll", roll_rad, -1.2, 1.2, "rad");
    require_range("initial pitch", pitch_rad, -1.2, 1.2, "rad");
    require_finite("initial yaw", yaw_rad, "rad");
    vehicle->roll_rad = roll_rad;
    vehicle->pitch_rad = pitch_rad;
    vehicle->yaw_rad = yaw_rad;
    return CABSIM_OK;
  });
}

int cabsim_vehicle_set_initial_speed(cabsim_vehicle* vehicle, double speed_mps) {
  return guarded([&] {
    require_pointer(vehicle, "vehicle");
    require_range("initial speed", speed_mps, 0.0, 100.0, "m/s");
    vehicle->speed_mps = speed_mps;
    return CABSIM_OK;
  });
}

int cabsim_vehicle_init(cabsim_vehicle* vehicle) {
  return guarded([&] {
    require_pointer(vehicle, "vehicle");
    // A restart needs fresh ground (ruts); the first init uses the ground built by create. The
    // manager goes before the terrain its actors point into.
    if (vehicle->manager) {
      vehicle->signals.reset();
      vehicle->vehicle = nullptr;
      vehicle->manager.reset();
      vehicle->terrain.reset();
    }
    return init(*vehicle);
  });
}

int cabsim_vehicle_set_sample_time(cabsim_vehicle* vehicle, double sample_time_s) {
  return guarded([&] {
    require_pointer(vehicle, "vehicle");
    const double ticks = sample_time_s / CABSIM_PHYSICS_TICK_S;
    const double whole = std::round(ticks);
    if (!(whole >= 1.0 && whole <= 1000.0 && std::fabs(ticks - whole) <= 1e-9 * whole))
      throw Refused(CABSIM_ERR_INVALID_ARGUMENT,
                    "sample time " + number(sample_time_s) +
                        " s is not allowed: it must be a whole multiple of the 0.001 s physics tick, from 0.001 to 1 s");
    vehicle->ticks_per_step = static_cast<std::int64_t>(whole);
    return CABSIM_OK;
  });
}

int cabsim_vehicle_set_input(cabsim_vehicle* vehicle, const cabsim_driver_input* input) {
  return guarded([&] {
    require_pointer(vehicle, "vehicle");
    require_pointer(input, "input");
    require_range("steer", input->steer, -1.0, 1.0, "");
    require_range("throttle", input->throttle, 0.0, 1.0, "");
    require_range("brake", input->brake, 0.0, 1.0, "");
    require_range("clutch", input->clutch, 0.0, 1.0, "");
    require_range("gear", input->gear, -1, 9, "");
    if (input->buttons & ~CABSIM_BUTTONS_ALL)
      throw Refused(CABSIM_ERR_INVALID_ARGUMENT, "buttons 0x" + hex(input->buttons) +
                                                     " has bits outside 0x3ff (CABSIM_BUTTON_* of CONTRACT's $CABIN)");
    DriverInput in;
    in.steer = input->steer;
    in.throttle = input->throttle;
    in.brake = input->brake;
    in.clutch = input->clutch;
    in.gear = input->gear;
    in.buttons = static_cast<std::uint16_t>(input->buttons);
    vehicle->input = in;
    if (vehicle->vehicle) vehicle->vehicle->set_input(in);
    return CABSIM_OK;
  });
}

int cabsim_vehicle_step(cabsim_vehicle* vehicle) {
  return guarded([&] {
    cabsim_vehicle& v = initialised(vehicle);
    for (std::int64_t k = 0; k < v.ticks_per_step && !v.vehicle->failed(); ++k) v.manager->tick();
    v.stepped = true;
    if (v.vehicle->failed()) throw Refused(CABSIM_ERR_PHYSICS, v.vehicle->failure());
    return CABSIM_OK;
  });
}

int cabsim_vehicle_get_state(const cabsim_vehicle* vehicle, cabsim_vehicle_state* state) {
  return guarded([&] {
    const cabsim_vehicle& v = initialised(vehicle);
    require_pointer(state, "state");
    if (!v.stepped)
      throw Refused(CABSIM_ERR_STATE, "no state yet: the state is published by cabsim_vehicle_step, call it first");
    const SignalTable& s = v.manager->signals();
    const StateSignals& id = *v.signals;
    cabsim_vehicle_state out{};
    out.time_s = v.manager->clock().time_s();
    out.position_m[0] = s.value(id.x);
    out.position_m[1] = s.value(id.y);
    out.position_m[2] = s.value(id.z);
    out.roll_rad = s.value(id.roll);
    out.pitch_rad = s.value(id.pitch);
    out.yaw_rad = s.value(id.yaw);
    const double world[3] = {s.value(id.vx), s.value(id.vy), s.value(id.vz)};
    to_vehicle_frame(out.roll_rad, out.pitch_rad, out.yaw_rad, world, out.velocity_mps);
    out.angular_rate_rad_s[0] = s.value(id.p);
    out.angular_rate_rad_s[1] = s.value(id.q);
    out.angular_rate_rad_s[2] = s.value(id.r);
    out.specific_force_mps2[0] = s.value(id.fx);
    out.specific_force_mps2[1] = s.value(id.fy);
    out.specific_force_mps2[2] = s.value(id.fz);
    out.speed_mps = s.value(id.speed);
    out.engine_rpm = s.value(id.rpm);
    out.gear = static_cast<int>(std::lround(s.value(id.gear)));
    out.engine_running = s.value(id.running) != 0.0;
    out.physics_ok = s.value(id.physics_ok) != 0.0;
    const auto& wheels = v.vehicle->wheels();
    out.wheel_count = static_cast<int>(std::min<std::size_t>(wheels.size(), CABSIM_MAX_WHEELS));
    for (int i = 0; i < out.wheel_count; ++i) {
      const vehicle::WheelState& w = wheels[static_cast<std::size_t>(i)];
      out.wheels[i] = cabsim_wheel_state{w.omega, w.slip_ratio, w.slip_angle_rad, w.fz_n, w.sinkage_m};
    }
    *state = out;
    return CABSIM_OK;
  });
}

int cabsim_vehicle_get_signal(const cabsim_vehicle* vehicle, const char* name, double* value) {
  return guarded([&] {
    const cabsim_vehicle& v = initialised(vehicle);
    require_pointer(name, "name");
    require_pointer(value, "value");
    const SignalTable& s = v.manager->signals();
    if (const auto id = s.find(name)) {
      *value = s.value(*id);
      return CABSIM_OK;
    }
    throw Refused(CABSIM_ERR_UNKNOWN_SIGNAL, "no signal '" + std::string(name) + "'" +
                                                 did_you_mean(std::string(name), s.names()));
  });
}

int cabsim_vehicle_release(cabsim_vehicle* vehicle) {
  return guarded([&] {
    delete vehicle;  // members in reverse order: the manager before the terrain
    return CABSIM_OK;
  });
}

}  // extern "C"
