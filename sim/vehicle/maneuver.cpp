#include "sim/vehicle/maneuver.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "sim/core/constants.hpp"
#include "sim/core/error.hpp"
#include "sim/core/game_manager.hpp"
#include "sim/core/paths.hpp"
#include "sim/terrain/terrain.hpp"
#include "sim/vehicle/physics_world.hpp"
#include "sim/vehicle/vehicle.hpp"
#include "sim/vehicle/vehicle_analysis.hpp"
#include "sim/vehicle/virtual_driver.hpp"

namespace cabsim::vehicle {

namespace fs = std::filesystem;

namespace {
constexpr double kKmh = 1.0 / 3.6;

// The test ground: a 5 km square plane, z = grade * x. A plane is exact on any grid (both of a
// cell's triangles lie in it), so coarse 25 m cells lose nothing and keep Bullet's field small.
constexpr int kGroundSamples = 201;
constexpr double kGroundCell = 25.0;
constexpr double kGroundHalf = 0.5 * (kGroundSamples - 1) * kGroundCell;

std::unique_ptr<terrain::Terrain> make_ground(terrain::SurfaceTable surfaces, int surface, double grade) {
  terrain::HeightmapDef grid;
  grid.cell_m = kGroundCell;
  grid.origin_x_m = -kGroundHalf;
  grid.origin_y_m = -kGroundHalf;
  std::vector<float> heights(static_cast<std::size_t>(kGroundSamples) * kGroundSamples);
  for (int row = 0; row < kGroundSamples; ++row)
    for (int col = 0; col < kGroundSamples; ++col)
      heights[static_cast<std::size_t>(row) * kGroundSamples + col] =
          static_cast<float>(grade * (grid.origin_x_m + col * grid.cell_m));
  terrain::Heightmap map(kGroundSamples, kGroundSamples, std::move(heights), grid);
  return std::make_unique<terrain::Terrain>(std::move(map), std::move(surfaces), surface);
}

// The vehicle on its test ground, stepped one external step at a time; records every signal.
class Rig {
public:
  Rig(const VehicleDef& def, terrain::SurfaceTable surfaces, int surface, double grade, const StartPose& start)
      : terrain_(make_ground(std::move(surfaces), surface, grade)), manager_(std::make_unique<GameManager>(ClockDef{})) {
    terrain::declare_surface_signals(manager_->signals(), terrain_->surfaces());
    physics_ = &manager_->add_game_actor<PhysicsWorld>(*terrain_);
    vehicle_ = &manager_->add_game_actor<Vehicle>(def, *physics_, manager_->signals(), start);
    SignalTable& s = manager_->signals();
    x_ = s.resolve("vehicle/x");
    y_ = s.resolve("vehicle/y");
    z_ = s.resolve("vehicle/z");
    yaw_ = s.resolve("vehicle/yaw");
    r_ = s.resolve("vehicle/r");
    vx_ = s.resolve("vehicle/vx");
    vy_ = s.resolve("vehicle/vy");
    rpm_ = s.resolve("engine/rpm");
    torque_ = s.resolve("engine/torque_nm");
    if (def.transmission.manual())
      shifter_.emplace(def, driven_wheel_radius_m(def, vehicle_->tyres()), vehicle_->powertrain().state().gear);
    trace_.names.push_back("t");
    for (const std::string& n : s.names()) trace_.names.push_back(n);
  }

  // A manual vehicle's clutch and gear come from the shifter: the maneuvers ask for "drive".
  void step(const DriverInput& in) {
    vehicle_->set_input(shifter_ ? shifter_->apply(in, speed(), value(rpm_), dt()) : in);
    const StepContext ctx = manager_->step_external();
    std::vector<double> row;
    row.reserve(trace_.names.size());
    row.push_back(ctx.time_s);
    const SignalTable& s = manager_->signals();
    for (SignalId id = 0; id < s.size(); ++id) row.push_back(s.value(id));
    trace_.rows.push_back(std::move(row));
    time_ = ctx.time_s;
  }

  double time() const { return time_; }
  double dt() const { return manager_->clock().external_step_s(); }
  double x() const { return value(x_); }
  double y() const { return value(y_); }
  double z() const { return value(z_); }
  double yaw() const { return value(yaw_); }
  double yaw_rate() const { return value(r_); }
  double speed() const { return vehicle_->speed_mps(); }
  // Sideslip of the CG: the lateral over the forward velocity in the ground plane.
  double sideslip() const {
    const double vx = value(vx_), vy = value(vy_), c = std::cos(yaw()), s = std::sin(yaw());
    return std::atan2(-s * vx + c * vy, c * vx + s * vy);
  }
  double engine_power_w() const { return value(torque_) * value(rpm_) * 2.0 * M_PI / 60.0; }
  const SignalTable& signals() const { return manager_->signals(); }
  Vehicle& vehicle() { return *vehicle_; }
  ManeuverTrace take_trace() { return std::move(trace_); }

private:
  double value(SignalId id) const { return manager_->signals().value(id); }

  std::unique_ptr<terrain::Terrain> terrain_;  // outlives the manager and its actors
  std::unique_ptr<GameManager> manager_;
  PhysicsWorld* physics_ = nullptr;
  Vehicle* vehicle_ = nullptr;
  SignalId x_ = 0, y_ = 0, z_ = 0, yaw_ = 0, r_ = 0, vx_ = 0, vy_ = 0, rpm_ = 0, torque_ = 0;
  ManeuverTrace trace_;
  double time_ = 0.0;
  std::optional<ManualShifter> shifter_;
};

VirtualDriverDef straight_driver(const VehicleDef& def, const StartPose& start, double speed) {
  VirtualDriverDef d;
  d.path = {{start.x_m, start.y_m},
            {start.x_m + 4000.0 * std::cos(start.yaw_rad), start.y_m + 4000.0 * std::sin(start.yaw_rad)}};
  d.closed = false;
  d.target_speed_mps = speed;
  d.wheelbase_m = def.axles.front().x_m - def.axles.back().x_m;
  d.max_road_wheel_angle_rad = std::max(0.05, def.axles.front().max_steer_deg * M_PI / 180.0);
  d.max_lateral_accel_mps2 = 100.0;
  return d;
}

DriverInput base_input() {
  DriverInput in;
  in.gear = 1;
  in.buttons = static_cast<std::uint16_t>(CabButton::ignition);
  return in;
}

// Drive inputs of the virtual driver with the maneuver's own gear and buttons.
DriverInput driven(VirtualDriver& driver, double t) {
  DriverInput in = driver.sample(t);
  in.buttons = static_cast<std::uint16_t>(CabButton::ignition);
  return in;
}

double front_max_steer_rad(const VehicleDef& def) { return def.axles.front().max_steer_deg * M_PI / 180.0; }

nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

struct Context {
  const ManeuverOptions& o;
  VehicleDef def;
  terrain::SurfaceTable surfaces;
  int surface = 0;
  double mu_scale = 1.0;
};

nlohmann::json brake(Context& c, ManeuverResult& result) {
  const double v_set = c.o.speed_kmh.value_or(100.0) * kKmh;
  if (v_set <= 0.5) throw InputError("brake: --speed must be above 2 km/h");
  StartPose start{.x_m = -kGroundHalf + 300.0, .y_m = 0.0, .yaw_rad = 0.0, .speed_mps = v_set};
  Rig rig(c.def, c.surfaces, c.surface, 0.0, start);
  VirtualDriver driver(straight_driver(c.def, start, v_set), rig.signals());
  // One second to settle on the springs at speed, then the full brake step.
  while (rig.time() < 1.0 - 1e-9) rig.step(driven(driver, rig.time()));
  const double v0 = rig.speed(), t0 = rig.time(), yaw0 = rig.yaw();
  double px = rig.x(), py = rig.y(), distance = 0.0;
  const AxleTyres& tyres = rig.vehicle().tyres();
  std::vector<int> locked_steps(static_cast<std::size_t>(c.def.wheel_count()), 0);
  bool locked = false, stopped = false, abs_acted = false;
  while (rig.time() - t0 < 60.0 && !rig.vehicle().failed()) {
    DriverInput in = driven(driver, rig.time());
    in.throttle = 0.0;
    in.brake = 1.0;
    if (c.o.brake_steer && rig.time() - t0 >= c.o.brake_steer_after_s - 1e-9) in.steer = *c.o.brake_steer;
    rig.step(in);
    distance += std::hypot(rig.x() - px, rig.y() - py);
    px = rig.x();
    py = rig.y();
    const double v = rig.speed();
    for (std::size_t i = 0; i < locked_steps.size(); ++i) {
      const WheelState& w = rig.vehicle().wheels()[i];
      abs_acted = abs_acted || w.abs_releasing;
      const double radius = tyres.of_wheel(static_cast<int>(i)).unloaded_radius_m();
      const bool still = std::fabs(v) > 2.0 && std::fabs(w.omega * radius) < 0.02 * std::fabs(v);
      locked_steps[i] = still ? locked_steps[i] + 1 : 0;
      if (locked_steps[i] >= 10) locked = true;  // 0.1 s at rest while the vehicle slides
    }
    if (std::fabs(v) < 0.05) {
      stopped = true;
      break;
    }
  }
  const double time = rig.time() - t0;
  const double peak_mu = peak_mu_x_at_static_load(c.def, rig.vehicle().tyres(), c.mu_scale);
  nlohmann::json j = {{"initial_speed_mps", v0},
                      {"stopping_distance_m", stopped ? nlohmann::json(distance) : nlohmann::json(nullptr)},
                      {"stopping_time_s", stopped ? nlohmann::json(time) : nlohmann::json(nullptr)},
                      {"mean_decel_mps2", stopped ? nlohmann::json(v0 / time) : nlohmann::json(nullptr)},
                      {"peak_mu", peak_mu},
                      {"abs", c.def.brakes.abs},
                      {"wheels_locked", locked},
                      {"abs_acted", abs_acted},
                      {"friction_limit_distance_m", v0 * v0 / (2.0 * peak_mu * gravity_mps2)},
                      {"heading_change_rad", std::remainder(rig.yaw() - yaw0, 2.0 * M_PI)},
                      {"stopped", stopped}};
  result.trace = rig.take_trace();
  return j;
}

nlohmann::json accelerate(Context& c, ManeuverResult& result) {
  const double duration = c.o.duration_s.value_or(60.0);
  StartPose start{.x_m = -kGroundHalf + 100.0, .y_m = 0.0, .yaw_rad = 0.0, .speed_mps = 0.0};
  Rig rig(c.def, c.surfaces, c.surface, 0.0, start);
  VirtualDriver driver(straight_driver(c.def, start, 1000.0), rig.signals());
  DriverInput hold = base_input();
  hold.brake = 1.0;
  while (rig.time() < 1.0 - 1e-9) rig.step(hold);  // settle at rest, engine idling, in drive
  const double t0 = rig.time();
  double t50 = NAN, t100 = NAN, top = 0.0, max_power = 0.0;
  while (rig.time() - t0 < duration - 1e-9 && !rig.vehicle().failed()) {
    DriverInput in = driven(driver, rig.time());
    in.throttle = 1.0;
    in.brake = 0.0;
    in.gear = 1;
    rig.step(in);
    const double v = rig.speed(), t = rig.time() - t0;
    if (std::isnan(t50) && v >= 50.0 * kKmh) t50 = t;
    if (std::isnan(t100) && v >= 100.0 * kKmh) t100 = t;
    top = std::max(top, v);
    max_power = std::max(max_power, rig.engine_power_w());
  }
  result.trace = rig.take_trace();
  return {{"t_0_50_kmh_s", finite_or_null(t50)},
          {"t_0_100_kmh_s", finite_or_null(t100)},
          {"top_speed_mps", top},
          {"max_power_kw", max_power / 1000.0},
          {"duration_s", duration}};
}

// Least squares of y = sum_k p_k x^powers[k] (normal equations, Gaussian elimination; a few
// coefficients over well-spread x, so conditioning is no concern).
std::vector<double> polyfit(const std::vector<double>& x, const std::vector<double>& y, const std::vector<int>& powers) {
  const std::size_t n = powers.size();
  std::vector<std::vector<double>> a(n, std::vector<double>(n + 1, 0.0));
  for (std::size_t s = 0; s < x.size(); ++s)
    for (std::size_t i = 0; i < n; ++i) {
      const double xi = std::pow(x[s], powers[i]);
      for (std::size_t j = 0; j < n; ++j) a[i][j] += xi * std::pow(x[s], powers[j]);
      a[i][n] += xi * y[s];
    }
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t pivot = i;
    for (std::size_t r = i + 1; r < n; ++r)
      if (std::fabs(a[r][i]) > std::fabs(a[pivot][i])) pivot = r;
    std::swap(a[i], a[pivot]);
    if (std::fabs(a[i][i]) < 1e-300) return std::vector<double>(n, NAN);
    for (std::size_t r = 0; r < n; ++r) {
      if (r == i) continue;
      const double f = a[r][i] / a[i][i];
      for (std::size_t k = i; k <= n; ++k) a[r][k] -= f * a[i][k];
    }
  }
  std::vector<double> p(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = a[i][n] / a[i][i];
  return p;
}

nlohmann::json circle(Context& c, ManeuverResult& result) {
  const double radius = c.o.radius_m;
  if (!(radius >= 5.0 && radius <= 1000.0)) throw InputError("circle: --radius must be 5 to 1000 m");
  // ISO 4138 constant radius, quasi-steady, in three phases:
  //  1. settle on the circle at the top of the linear range (ay = 0.3 mu g);
  //  2. coast down through the linear range in neutral, measuring the understeer gradient;
  //  3. drive ay up at ay_rate to the friction limit for the peak lateral acceleration.
  // The gradient is measured coasting because the linear single-track model has no driveline:
  // at a constant radius v^2 = ay R, so the drive force (drag, cornering drag, a speed ramp)
  // grows with ay, and whatever it does to the yaw balance (a limited-slip differential's torque
  // bias to the inner wheel, the gear shifts of a manual box, combined slip) shows as a gradient.
  // Driven at 0.1 m/s^2 up the radius, the Torsen 4x4 measured 1.23 deg/g against 0.68 with open
  // differentials. Coasting, no differential passes torque, and the deceleration is small
  // (0.1-0.3 m/s^2; its load transfer is part of the operating point of the model).
  //
  // The gradient is the slope at ay -> 0 of delta - A rho = b + K ay + c ay^3, fitted to 0.5 s
  // means: at 0.2 g the slip angles are 0.03-0.05 rad, where the tyres have lost a few per cent
  // of their cornering stiffness, the front and rear differently, and the lateral load transfer
  // of the load-sensitive truck tyres takes some more: both odd in ay, so a cubic term. A
  // straight line through the range read that curvature as gradient (0.68 against 0.44 at the
  // origin on the 4x4). The 0.5 s means remove the path follower's steering ripple, which in
  // the regressor would flatten the slope.
  const double ay_start = 0.3, ay_rate = 0.15;  // m/s^2, m/s^2 per s
  const AxleTyres tyres(c.def);
  const double mu_y = peak_mu_y_at_static_load(c.def, tyres, c.mu_scale);
  const double linear_max = std::max(1.0, 0.3 * mu_y * gravity_mps2);  // load transfer stays small
  // The coast starts a little above the linear range: its first seconds are a transient (the
  // drive torque and what it did to the yaw balance fade) and are not measured.
  const double coast_settle_s = 3.0;
  StartPose start{.x_m = radius, .y_m = 0.0, .yaw_rad = 0.5 * M_PI, .speed_mps = std::sqrt(1.2 * linear_max * radius)};
  Rig rig(c.def, c.surfaces, c.surface, 0.0, start);
  VirtualDriverDef d = straight_driver(c.def, start, start.speed_mps);
  d.path.clear();
  for (int k = 0; k < 720; ++k) {
    const double a = 2.0 * M_PI * k / 720.0;
    d.path.push_back({radius * std::cos(a), radius * std::sin(a)});
  }
  d.closed = true;
  VirtualDriver driver(d, rig.signals());
  const double front_max = front_max_steer_rad(c.def);
  const double mass = c.def.chassis.mass_kg, drag_area = c.def.chassis.drag_area_m2;

  struct Window {
    double n = 0, delta = 0, rho = 0, ay = 0, ground_force = 0;
  };
  std::vector<Window> windows;
  Window open;
  std::vector<double> running;
  double max_ay = 0.0, mean_ay = linear_max, previous_speed = rig.speed();
  const double settle = 5.0;
  int phase = 1;
  double t_drive = 0.0, ay_drive = ay_start, t_coast = 0.0, lagging_s = 0.0, target = start.speed_mps;
  std::string ended = "time limit";
  while (rig.time() < settle + 300.0 && !rig.vehicle().failed()) {
    const double t = rig.time();
    if (phase == 1 && t >= settle) {
      phase = 2;
      t_coast = t;
    }
    if (phase == 2 && (mean_ay < ay_start || t > settle + 150.0)) {
      phase = 3;
      t_drive = t;
      ay_drive = std::max(ay_start, mean_ay);
    }
    if (phase == 3) {
      target = std::sqrt((ay_drive + ay_rate * (t - t_drive)) * radius);
      driver.set_target_speed(target);
    }
    DriverInput in = driven(driver, t);
    if (phase == 2) {
      in.throttle = 0.0;
      in.brake = 0.0;
      in.gear = 0;
    }
    rig.step(in);
    const double v = rig.speed(), r = rig.yaw_rate();
    const double ay = v * r;
    running.push_back(ay);
    if (running.size() > 100) running.erase(running.begin());  // 1 s running mean
    mean_ay = 0.0;
    for (double a : running) mean_ay += a;
    mean_ay /= static_cast<double>(running.size());
    if (t > settle) max_ay = std::max(max_ay, mean_ay);
    if (phase == 2 && t - t_coast >= coast_settle_s && v > 1.0) {
      // The ground's longitudinal force on the vehicle: mass times its deceleration plus drag.
      const double ax = (v - previous_speed) / rig.dt();
      open.n += 1;
      open.delta += in.steer * front_max;
      open.rho += r / v;
      open.ay += ay;
      open.ground_force += mass * ax + 0.5 * air_density_kg_per_m3 * drag_area * v * v;
      if (open.n * rig.dt() >= 0.5 - 1e-9) {
        windows.push_back(open);
        open = Window{};
      }
    }
    previous_speed = v;
    const double off = std::hypot(rig.x(), rig.y()) / radius;
    if (t > settle && (off > 1.2 || off < 0.8)) {
      ended = "left the circle";
      break;
    }
    if (t > settle && std::fabs(rig.sideslip()) > 0.25) {
      ended = "spun (sideslip above 0.25 rad)";
      break;
    }
    if (t > settle && std::fabs(in.steer) >= 0.999) {
      ended = "steering at its lock";
      break;
    }
    // A heavy vehicle on a large radius runs out of engine power before grip.
    lagging_s = phase == 3 && v < 0.9 * target ? lagging_s + rig.dt() : 0.0;
    if (lagging_s > 10.0) {
      ended = "engine power (speed 10 % below the target for 10 s)";
      break;
    }
  }
  // The model at the measured operating point: the mean ground force of the coast.
  std::vector<double> ay, delta, rho;
  double ground_force = 0.0;
  for (const Window& w : windows) {
    const double a = w.ay / w.n;
    if (a < ay_start || a > linear_max) continue;
    ay.push_back(a);
    delta.push_back(w.delta / w.n);
    rho.push_back(w.rho / w.n);
    ground_force += w.ground_force / w.n;
  }
  if (!ay.empty()) ground_force /= static_cast<double>(ay.size());
  const double rolling = c.surfaces.at(c.surface).rolling_resistance;
  const SingleTrackModel model = single_track_model(c.def, tyres, ground_force, rolling);
  std::vector<double> y;
  for (std::size_t k = 0; k < ay.size(); ++k) y.push_back(delta[k] - model.curvature_gain_rad_m * rho[k]);
  const double k = ay.size() > 10 ? polyfit(ay, y, {0, 1, 3})[1] : NAN;
  const double k_straight = ay.size() > 10 ? polyfit(ay, y, {0, 1})[1] : NAN;
  result.trace = rig.take_trace();
  return {{"radius_m", radius},
          {"max_lateral_accel_mps2", max_ay},
          {"understeer_gradient_deg_per_g", finite_or_null(k * gravity_mps2 * 180.0 / M_PI)},
          {"understeer_gradient_straight_fit_deg_per_g", finite_or_null(k_straight * gravity_mps2 * 180.0 / M_PI)},
          {"linear_model_understeer_gradient_deg_per_g", model.understeer_deg_per_g()},
          {"peak_mu_lateral", mu_y},
          {"linear_range_mps2", {ay_start, linear_max}},
          {"samples_in_linear_range", ay.size()},
          {"ended", ended}};
}

nlohmann::json step_steer(Context& c, ManeuverResult& result) {
  const double u = c.o.speed_kmh.value_or(80.0) * kKmh;
  if (u < 2.0) throw InputError("step-steer: --speed must be above 7 km/h");
  StartPose start{.x_m = -kGroundHalf + 300.0, .y_m = 0.0, .yaw_rad = 0.0, .speed_mps = u};
  Rig rig(c.def, c.surfaces, c.surface, 0.0, start);
  VirtualDriver driver(straight_driver(c.def, start, u), rig.signals());
  double throttle = 0.0;
  while (rig.time() < 3.0 - 1e-9) {
    const DriverInput in = driven(driver, rig.time());
    throttle = in.throttle;
    rig.step(in);
  }
  // ISO 7401: the steering-wheel angle that gives 4 m/s^2 in the steady state (from the linear
  // model, capped at the lock); throttle held where it was.
  // The linear model at this operating point: throttle held against the drag at u.
  const SingleTrackModel model =
      single_track_model(c.def, rig.vehicle().tyres(), 0.5 * air_density_kg_per_m3 * c.def.chassis.drag_area_m2 * u * u);
  const double ay_goal = std::min(4.0, 0.5 * peak_mu_y_at_static_load(c.def, rig.vehicle().tyres(), c.mu_scale) * gravity_mps2);
  const double steer = std::clamp(model.steer_for(u, ay_goal) / front_max_steer_rad(c.def), -1.0, 1.0);
  const double t_step = rig.time(), ramp = 0.1;
  std::vector<double> times, rates;
  while (rig.time() - t_step < 4.0 && !rig.vehicle().failed()) {
    DriverInput in = base_input();
    in.throttle = throttle;
    in.steer = steer * std::clamp((rig.time() - t_step) / ramp, 0.0, 1.0);
    rig.step(in);
    times.push_back(rig.time() - t_step);
    rates.push_back(rig.yaw_rate());
  }
  double r_ss = 0.0, count = 0.0, r_max = 0.0, ay_ss = 0.0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    r_max = std::max(r_max, rates[i]);
    if (times[i] >= times.back() - 1.0) {
      r_ss += rates[i];
      count += 1;
    }
  }
  r_ss /= std::max(count, 1.0);
  ay_ss = r_ss * rig.speed();
  double t90 = NAN;
  for (std::size_t i = 0; i < times.size(); ++i)
    if (rates[i] >= 0.9 * r_ss) {
      t90 = times[i];
      break;
    }
  const double wheel_angle = steer * c.def.steering.steering_wheel_max_deg * M_PI / 180.0;
  result.trace = rig.take_trace();
  return {{"yaw_rate_gain", r_ss / wheel_angle},
          {"yaw_rate_response_time_s", finite_or_null(t90 - 0.5 * ramp)},
          {"overshoot", r_ss > 0.0 ? (r_max - r_ss) / r_ss : 0.0},
          {"speed_mps", u},
          {"steering_wheel_angle_deg", wheel_angle * 180.0 / M_PI},
          {"steady_yaw_rate_rad_s", r_ss},
          {"steady_lateral_accel_mps2", ay_ss}};
}

nlohmann::json slope_hold(Context& c, ManeuverResult& result) {
  const double grade = c.o.grade_percent / 100.0;
  if (!(std::fabs(grade) <= 0.6)) throw InputError("slope-hold: --grade must be -60 to 60 percent");
  const double duration = c.o.duration_s.value_or(30.0);
  // Facing uphill (+x); ISO pitch is positive nose down, so uphill is negative.
  StartPose start{.x_m = 0.0, .y_m = 0.0, .yaw_rad = 0.0, .speed_mps = 0.0, .pitch_rad = -std::atan(grade)};
  Rig rig(c.def, c.surfaces, c.surface, grade, start);
  DriverInput in = base_input();
  in.gear = 0;
  in.buttons = static_cast<std::uint16_t>(CabButton::handbrake);
  if (c.o.engine_on) in.set(CabButton::ignition, true);
  in.brake = 1.0;
  while (rig.time() < 2.0 - 1e-9) rig.step(in);  // settle on the service brake
  in.brake = 0.0;
  const double x0 = rig.x(), y0 = rig.y(), z0 = rig.z(), t0 = rig.time();
  double max_speed = 0.0;
  while (rig.time() - t0 < duration - 1e-9 && !rig.vehicle().failed()) {
    rig.step(in);
    max_speed = std::max(max_speed, std::fabs(rig.speed()));
  }
  const double creep = std::sqrt((rig.x() - x0) * (rig.x() - x0) + (rig.y() - y0) * (rig.y() - y0) +
                                 (rig.z() - z0) * (rig.z() - z0));
  result.trace = rig.take_trace();
  return {{"creep_m", creep}, {"grade_percent", c.o.grade_percent}, {"hold_s", duration},
          {"max_speed_mps", max_speed}, {"engine_on", c.o.engine_on}, {"release_time_s", t0}};
}

nlohmann::json coastdown(Context& c, ManeuverResult& result) {
  const double v_set = c.o.speed_kmh.value_or(100.0) * kKmh;
  if (v_set <= 5.0 * kKmh) throw InputError("coastdown: --speed must be above 5 km/h");
  StartPose start{.x_m = -kGroundHalf + 100.0, .y_m = 0.0, .yaw_rad = 0.0, .speed_mps = v_set};
  Rig rig(c.def, c.surfaces, c.surface, 0.0, start);
  VirtualDriver driver(straight_driver(c.def, start, v_set), rig.signals());
  while (rig.time() < 1.0 - 1e-9) rig.step(driven(driver, rig.time()));
  const double t0 = rig.time(), v0 = rig.speed();
  double px = rig.x(), py = rig.y(), distance = 0.0;
  bool reached = false;
  while (rig.time() - t0 < 900.0 && !rig.vehicle().failed() && rig.x() < kGroundHalf - 50.0) {
    DriverInput in = driven(driver, rig.time());
    in.throttle = 0.0;
    in.brake = 0.0;
    in.gear = 0;
    rig.step(in);
    distance += std::hypot(rig.x() - px, rig.y() - py);
    px = rig.x();
    py = rig.y();
    if (rig.speed() < 5.0 * kKmh) {
      reached = true;
      break;
    }
  }
  result.trace = rig.take_trace();
  return {{"coastdown_time_s", reached ? nlohmann::json(rig.time() - t0) : nlohmann::json(nullptr)},
          {"distance_m", distance},
          {"initial_speed_mps", v0}};
}

fs::path resolve_vehicle(const fs::path& file) {
  const fs::path p = resolve_content_path(file);
  if (fs::exists(p)) return p;
  if (!file.has_extension() && !file.has_parent_path()) {
    const fs::path named = resolve_content_path(fs::path("content/vehicles") / (file.string() + ".toml"));
    if (fs::exists(named)) return named;
  }
  return p;  // read_toml_file reports it missing
}
}  // namespace

std::size_t ManeuverTrace::column(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return i;
  throw std::out_of_range("no signal " + name + " in the maneuver trace");
}

std::vector<double> ManeuverTrace::series(const std::string& name) const {
  const std::size_t c = column(name);
  std::vector<double> out;
  out.reserve(rows.size());
  for (const auto& r : rows) out.push_back(r[c]);
  return out;
}

void ManeuverTrace::write_csv(const fs::path& file) const {
  std::FILE* f = std::fopen(file.c_str(), "wb");
  if (!f) throw InputError(file.string(), 0, 0, "cannot create the log file");
  std::string line;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i) line += ',';
    line += names[i];
  }
  line += '\n';
  std::fwrite(line.data(), 1, line.size(), f);
  char buffer[32];
  for (const auto& row : rows) {
    line.clear();
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i) line += ',';
      const auto r = std::to_chars(buffer, buffer + sizeof buffer, row[i]);
      line.append(buffer, r.ptr);
    }
    line += '\n';
    std::fwrite(line.data(), 1, line.size(), f);
  }
  const bool ok = std::fclose(f) == 0;
  if (!ok) throw RuntimeFailure("writing " + file.string() + " failed");
}

const std::vector<std::string>& maneuver_names() {
  static const std::vector<std::string> names = {"brake", "accelerate", "circle", "step-steer", "slope-hold", "coastdown"};
  return names;
}

std::vector<fs::path> shipped_vehicle_files() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(resolve_content_path("content/vehicles")))
    if (e.path().extension() == ".toml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

ManeuverResult run_maneuver(const ManeuverOptions& options) {
  return run_maneuver(options, load_vehicle_def(read_toml_file(resolve_vehicle(options.vehicle_file))));
}

ManeuverResult run_maneuver(const ManeuverOptions& options, const VehicleDef& def) {
  const auto& names = maneuver_names();
  if (std::find(names.begin(), names.end(), options.name) == names.end()) {
    throw InputError("unknown maneuver '" + options.name + "'" + did_you_mean(options.name, names) +
                     "; one of brake, accelerate, circle, step-steer, slope-hold, coastdown");
  }
  if (options.duration_s && !(*options.duration_s > 0.0 && *options.duration_s <= 3600.0))
    throw InputError("--duration must be above 0 and at most 3600 s");
  Context c{options, def, terrain::SurfaceTable::load_file(resolve_content_path(options.surfaces_file))};
  c.surface = c.surfaces.index_of(options.surface);
  c.mu_scale = c.surfaces.at(c.surface).mu_scale;
  if (options.abs) c.def.brakes.abs = *options.abs;
  ManeuverResult result;
  nlohmann::json specific;
  if (options.name == "brake") specific = brake(c, result);
  else if (options.name == "accelerate") specific = accelerate(c, result);
  else if (options.name == "circle") specific = circle(c, result);
  else if (options.name == "step-steer") specific = step_steer(c, result);
  else if (options.name == "slope-hold") specific = slope_hold(c, result);
  else specific = coastdown(c, result);
  nlohmann::json j = {{"maneuver", options.name}, {"vehicle", c.def.name}, {"surface", options.surface}};
  for (auto it = specific.begin(); it != specific.end(); ++it) j[it.key()] = it.value();
  const std::size_t physics_ok = result.trace.column("vehicle/physics_ok");
  const bool ok = result.trace.rows.empty() || result.trace.rows.back()[physics_ok] != 0.0;
  j["physics_ok"] = ok;
  j["sim_time_s"] = result.trace.rows.empty() ? 0.0 : result.trace.rows.back()[0];
  result.summary = std::move(j);
  result.def = c.def;
  return result;
}

}  // namespace cabsim::vehicle
