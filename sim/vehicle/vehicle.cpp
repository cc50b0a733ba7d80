#include "sim/vehicle/vehicle.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <btBulletDynamicsCommon.h>

#include "sim/core/constants.hpp"
#include "sim/core/error.hpp"
#include "sim/vehicle/physics_world.hpp"
#include "sim/terrain/soil.hpp"
#include "sim/vehicle/vehicle_analysis.hpp"
#include "sim/vehicle/vehicle_signals.hpp"

namespace cabsim::vehicle {

namespace {

btVector3 to_bt(double x, double y, double z) {
  return btVector3(static_cast<btScalar>(x), static_cast<btScalar>(y), static_cast<btScalar>(z));
}
}  // namespace

Vehicle::Vehicle(const VehicleDef& def, PhysicsWorld& physics, SignalTable& signals, const StartPose& start)
    : GameActor("vehicle"),
      def_(def),
      physics_(physics),
      terrain_(physics.terrain()),
      tyres_(std::make_unique<AxleTyres>(def)),
      layout_(wheel_layout(def, *tyres_)),
      powertrain_(def.engine, def.transmission),
      driveline_(def),
      wheels_(static_cast<std::size_t>(def.wheel_count())),
      sig_(std::make_unique<Signals>()) {
  Signals& s = *sig_;
  s.x = signals.add_real("vehicle/x", "m", "CG east");
  s.y = signals.add_real("vehicle/y", "m", "CG north");
  s.z = signals.add_real("vehicle/z", "m", "CG up");
  s.roll = signals.add_real("vehicle/roll", "rad");
  s.pitch = signals.add_real("vehicle/pitch", "rad");
  s.yaw = signals.add_real("vehicle/yaw", "rad");
  s.speed = signals.add_real("vehicle/speed", "m/s", "forward speed");
  s.vx_world = signals.add_real("vehicle/vx", "m/s", "world velocity east");
  s.vy_world = signals.add_real("vehicle/vy", "m/s", "world velocity north");
  s.vz_world = signals.add_real("vehicle/vz", "m/s", "world velocity up");
  s.fx = signals.add_real("vehicle/fx", "m/s^2", "specific force at the CG, vehicle frame");
  s.fy = signals.add_real("vehicle/fy", "m/s^2");
  s.fz = signals.add_real("vehicle/fz", "m/s^2");
  s.p = signals.add_real("vehicle/p", "rad/s", "roll rate, vehicle frame");
  s.q = signals.add_real("vehicle/q", "rad/s");
  s.r = signals.add_real("vehicle/r", "rad/s");
  s.head_fx = signals.add_real("driver/fx", "m/s^2", "specific force at the driver's head, vehicle frame");
  s.head_fy = signals.add_real("driver/fy", "m/s^2");
  s.head_fz = signals.add_real("driver/fz", "m/s^2");
  s.rpm = signals.add_real("engine/rpm", "rpm");
  s.engine_torque = signals.add_real("engine/torque_nm", "N m");
  s.engine_running = signals.add("engine/running", {.unit = "bool", .kind = SignalKind::boolean});
  s.gear = signals.add("driveline/gear", {.unit = "index", .kind = SignalKind::integer});
  s.wheel_torque = signals.add_real("driveline/wheel_torque_nm", "N m", "sum over driven wheels");
  s.steer_torque = signals.add_real("steering/wheel_torque_nm", "N m", "feel torque at the steering wheel, + left");
  s.abs_active = signals.add("brakes/abs_active", {.unit = "bool", .kind = SignalKind::boolean});
  s.physics_ok = signals.add("vehicle/physics_ok", {.unit = "bool", .kind = SignalKind::boolean, .initial = 1});
  s.impact = signals.add_real("vehicle/impact_impulse_ns", "N s",
                              "contact impulse on the body (objects, bottoming out) over the last 10 ms");
  s.engine_stalled = signals.add("engine/stalled", {.unit = "bool", .kind = SignalKind::boolean,
                                                     .description = "stopped by load below the stall speed"});
  s.oil_pressure = signals.add_real("engine/oil_pressure_pa", "Pa", "oil gallery pressure, from engine speed");
  s.oil_pressure_low = signals.add("engine/oil_pressure_low", {.unit = "bool", .kind = SignalKind::boolean,
                                                               .description = "oil warning lamp: key on, pressure below the switch's"});
  s.engine_fault = signals.add("engine/fault", {.unit = "bool", .kind = SignalKind::boolean,
                                                .description = "engine fault lamp: fault/engine_failure set or the engine stalled"});
  s.clutch_torque = signals.add_real("driveline/clutch_torque_nm", "N m",
                                     "manual: clutch torque; automatic: converter turbine torque");
  s.clutch_locked = signals.add("driveline/clutch_locked", {.unit = "bool", .kind = SignalKind::boolean});
  s.low_range = signals.add("driveline/low_range", {.unit = "bool", .kind = SignalKind::boolean});
  s.diff_lock = signals.add("driveline/differential_lock", {.unit = "bool", .kind = SignalKind::boolean,
                                                            .description = "the lockable differentials are locked"});
  s.fault_engine_failure = signals.add(
      "fault/engine_failure", {.unit = "bool", .kind = SignalKind::boolean, .access = SignalAccess::writable, .min = 0.0,
                               .max = 1.0, .description = "1: the engine dies and cannot be restarted while set"});
  s.fault_throttle_stuck = signals.add(
      "fault/throttle_stuck", {.access = SignalAccess::writable, .min = 0.0, .max = 1.0,
                               .description = "the throttle is held open at least this far (0: no fault)"});
  s.fault_brake_fade = signals.add("fault/brake_fade", {.access = SignalAccess::writable, .min = 0.0, .max = 1.0,
                                                        .description = "fraction of the service brake torque lost"});
  s.fault_puncture_wheel = signals.add(
      "fault/puncture_wheel", {.unit = "index", .kind = SignalKind::integer, .access = SignalAccess::writable,
                               .min = -1.0, .max = static_cast<double>(def.wheel_count() - 1), .initial = -1.0,
                               .description = "wheel whose tyre is punctured (flat), -1 none"});
  for (int i = 0; i < def.wheel_count(); ++i)
    s.wheel_drive.push_back(signals.add_real("wheel/" + std::to_string(i) + "/drive_torque_nm", "N m",
                                             "from the driveline, + forward"));
  s.in_steer = signals.add_real("input/steer", "", "-1..1, + left");
  s.in_throttle = signals.add_real("input/throttle", "");
  s.in_brake = signals.add_real("input/brake", "");
  s.in_clutch = signals.add_real("input/clutch", "");
  s.in_gear = signals.add("input/gear", {.unit = "index", .kind = SignalKind::integer});
  s.in_buttons = signals.add("input/buttons", {.unit = "bits", .kind = SignalKind::integer});
  s.lamp_left = signals.add("lamp/indicator_left", {.unit = "bool", .kind = SignalKind::boolean,
                                                     .description = "lit, as the flasher relay drives it (1.5 Hz)"});
  s.lamp_right = signals.add("lamp/indicator_right", {.unit = "bool", .kind = SignalKind::boolean,
                                                       .description = "lit, as the flasher relay drives it (1.5 Hz)"});
  for (int i = 0; i < def.wheel_count(); ++i) {
    const std::string w = "wheel/" + std::to_string(i) + "/";
    s.wheel.push_back({signals.add_real(w + "omega", "rad/s"), signals.add_real(w + "slip", ""),
                       signals.add_real(w + "slip_angle", "rad"), signals.add_real(w + "fz", "N"),
                       signals.add_real(w + "fx", "N"), signals.add_real(w + "fy", "N"),
                       signals.add_real(w + "sinkage", "m"),
                       signals.add(w + "surface", {.unit = "index", .kind = SignalKind::integer}),
                       signals.add_real(w + "steer", "rad"), signals.add_real(w + "compression", "m")});
  }
  // The surfaces' settings belong to the terrain (terrain::declare_surface_signals); the wheels read them.
  for (const auto& surface : terrain_.surfaces().all()) {
    s.mu_scale.push_back(signals.resolve("surface/" + surface.name + "/mu_scale"));
    s.rolling_scale.push_back(signals.resolve("surface/" + surface.name + "/rolling_resistance"));
  }
  signals_ = &signals;
  static_axle_load_n_ = static_axle_loads(def_, *tyres_);
  build_body(start);
  physics_.world().addAction(this);
}

Vehicle::~Vehicle() {
  physics_.world().removeAction(this);
  physics_.world().removeRigidBody(body_.get());
}

void Vehicle::build_body(const StartPose& start) {
  const ChassisDef& c = def_.chassis;
  box_ = std::make_unique<btBoxShape>(to_bt(0.5 * c.body_size_m[0], 0.5 * c.body_size_m[1], 0.5 * c.body_size_m[2]));
  shape_ = std::make_unique<btCompoundShape>();
  btTransform local;
  local.setIdentity();
  local.setOrigin(to_bt(c.body_offset_m[0], c.body_offset_m[1], c.body_offset_m[2]));
  shape_->addChildShape(local, box_.get());

  // Start at the ride height: the CG above the ground by cg_height_m, level with the ground.
  // On a slope the ride height is measured along the body's z axis, so the CG sits higher by
  // 1 / cos of the tilt.
  const double ground = terrain_.height(start.x_m, start.y_m);
  const double tilt_cos = std::max(0.2, std::cos(start.pitch_rad) * std::cos(start.roll_rad));
  btTransform t;
  t.setIdentity();
  t.setOrigin(to_bt(start.x_m, start.y_m, ground + c.cg_height_m / tilt_cos));
  if (start.pitch_rad == 0.0 && start.roll_rad == 0.0) {
    t.setRotation(btQuaternion(btVector3(0, 0, 1), static_cast<btScalar>(start.yaw_rad)));
  } else {
    btMatrix3x3 attitude;  // Bullet's setEulerZYX takes (x, y, z) angles and builds Rz Ry Rx
    attitude.setEulerZYX(static_cast<btScalar>(start.roll_rad), static_cast<btScalar>(start.pitch_rad),
                         static_cast<btScalar>(start.yaw_rad));
    t.setBasis(attitude);
  }
  motion_ = std::make_unique<btDefaultMotionState>(t);
  const btVector3 inertia = to_bt(c.inertia_kgm2[0], c.inertia_kgm2[1], c.inertia_kgm2[2]);
  btRigidBody::btRigidBodyConstructionInfo info(static_cast<btScalar>(c.mass_kg), motion_.get(), shape_.get(), inertia);
  info.m_friction = 0.5f;
  info.m_linearDamping = 0.0f;
  info.m_angularDamping = 0.0f;
  body_ = std::make_unique<btRigidBody>(info);
  body_->setActivationState(DISABLE_DEACTIVATION);
  const btVector3 forward = t.getBasis().getColumn(0);
  body_->setLinearVelocity(forward * static_cast<btScalar>(start.speed_mps));
  physics_.world().addRigidBody(body_.get());
  for (std::size_t i = 0; i < wheels_.size(); ++i)
    wheels_[i].omega = start.speed_mps / tyres_->of_wheel(static_cast<int>(i)).unloaded_radius_m();
  // A vehicle that starts moving starts in the gear its shift map would hold at that speed (the
  // gearbox sees the first driven wheel's spin).
  powertrain_.preselect_gear(wheels_[static_cast<std::size_t>(driveline_.driven_wheels().front())].omega);
  // Start near the static load so the first ticks do not drop the chassis.
  for (std::size_t i = 0; i < wheels_.size(); ++i) wheels_[i].compression_m = layout_[i].ride_compression_m;
}

void Vehicle::apply_def(const VehicleDef& def) {
  if (def.wheel_count() != def_.wheel_count())
    throw InputError("a reloaded vehicle must keep its wheel count (" + std::to_string(def_.wheel_count()) + ")");
  def_ = def;
  tyres_ = std::make_unique<AxleTyres>(def);
  layout_ = wheel_layout(def_, *tyres_);
  static_axle_load_n_ = static_axle_loads(def_, *tyres_);
  // The engine keeps running (or not) across a reload; its speed restarts at idle.
  const bool running = powertrain_.state().running;
  powertrain_ = Powertrain(def.engine, def.transmission);
  powertrain_.reset(running);
  driveline_ = Driveline(def);
}

double Vehicle::speed_mps() const {
  const btVector3 forward = body_->getWorldTransform().getBasis().getColumn(0);
  return static_cast<double>(body_->getLinearVelocity().dot(forward));
}

double Vehicle::wheel_inertia(int i) const {
  double inertia = def_.axle_tyre(static_cast<std::size_t>(i / 2)).wheel_inertia_kgm2;
  if (def_.axles[static_cast<std::size_t>(i / 2)].driven) inertia += def_.transmission.driveline_inertia_kgm2;
  return inertia;
}

double Vehicle::brake_torque(int i) const {
  const AxleDef& axle = def_.axles[static_cast<std::size_t>(i / 2)];
  // Fade (hot linings) takes its fraction off the service brake; the handbrake is not faded.
  double torque = input_.brake * axle.brake_torque_nm * (1.0 - sig_->fault_brake_fade.get());
  const std::size_t a = static_cast<std::size_t>(i / 2);
  if (def_.brakes.load_sensing && axle.x_m < 0.0 && static_axle_load_n_[a] > 0.0) {
    const double load = wheels_[2 * a].fz_n + wheels_[2 * a + 1].fz_n;
    torque *= std::clamp(load / static_axle_load_n_[a], def_.brakes.load_sensing_min_fraction, 1.0);
  }
  const WheelState& w = wheels_[static_cast<std::size_t>(i)];
  if (w.abs_dumping) torque = 0.0;
  else if (w.abs_releasing) torque *= def_.brakes.abs_min_fraction;
  if (axle.handbrake && input_.pressed(CabButton::handbrake)) torque += def_.brakes.handbrake_torque_nm;
  return torque;
}

void Vehicle::updateAction(btCollisionWorld*, btScalar dt_scalar) {
  // Bullet calls the action after integrating the pose: a diverged body never casts its wheels'
  // rays (a NaN ray indexed the height map out of bounds); advance() then ends the physics.
  if (failed_ || !body_state_sane()) return;
  const double dt = static_cast<double>(dt_scalar);
  velocity_before_ = body_->getLinearVelocity();
  angular_before_ = body_->getAngularVelocity();

  // Driveline: the gearbox drives the differential tree, which gives each driven wheel its torque
  // for this tick from the wheels' speeds and last tick's tyre torques.
  const std::vector<int>& driven = driveline_.driven_wheels();
  driven_state_.resize(driven.size());
  for (std::size_t k = 0; k < driven.size(); ++k) {
    const WheelState& w = wheels_[static_cast<std::size_t>(driven[k])];
    const double radius = tyres_->of_wheel(driven[k]).unloaded_radius_m();
    driven_state_[k] = {w.omega, wheel_inertia(driven[k]), -w.fx_n * radius};
  }
  Signals& sg = *sig_;
  PowertrainInput pin;
  pin.throttle = std::max(input_.throttle, sg.fault_throttle_stuck.get());
  // A manual's lever is the gear; an automatic's selector is reverse, neutral or drive.
  pin.gear_request = def_.transmission.manual() || input_.gear <= 0 ? input_.gear : 1;
  pin.clutch_pedal = input_.clutch;
  pin.ignition = input_.pressed(CabButton::ignition);
  pin.starter = input_.pressed(CabButton::starter);
  pin.low_range = input_.pressed(CabButton::low_range);
  pin.engine_failure = sg.fault_engine_failure.get() >= 0.5;
  pin.load = driveline_.load(driven_state_);
  const double drive_total = powertrain_.advance(pin, dt);
  const bool locks = input_.pressed(CabButton::differential_lock);
  driveline_.distribute(drive_total, locks, dt, drive_torque_);
  wheel_drive_nm_.assign(wheels_.size(), 0.0);
  for (std::size_t k = 0; k < driven.size(); ++k) wheel_drive_nm_[static_cast<std::size_t>(driven[k])] = drive_torque_[k];
  for (std::size_t i = 0; i < wheels_.size(); ++i) sg.wheel_drive[i].set(wheel_drive_nm_[i]);
  const PowertrainState& ps = powertrain_.state();
  sg.engine_stalled.set(ps.stalled ? 1.0 : 0.0);
  sg.clutch_torque.set(ps.turbine_torque_nm);
  sg.clutch_locked.set(ps.clutch_locked ? 1.0 : 0.0);
  sg.low_range.set(pin.low_range ? 1.0 : 0.0);
  sg.diff_lock.set(locks ? 1.0 : 0.0);

  const btVector3 up = body_->getWorldTransform().getBasis().getColumn(2);
  pending_impulse_.setZero();
  pending_torque_impulse_.setZero();
  for (int i = 0; i < def_.wheel_count(); ++i) wheel_forces(i, dt, wheel_drive_nm_[static_cast<std::size_t>(i)], up);
  body_->applyCentralImpulse(pending_impulse_);
  body_->applyTorqueImpulse(pending_torque_impulse_);

  // Aerodynamic drag at the CG.
  const btVector3 v = body_->getLinearVelocity();
  const double speed = static_cast<double>(v.length());
  if (speed > 1e-3)
    body_->applyCentralImpulse(v * static_cast<btScalar>(-0.5 * air_density_kg_per_m3 * def_.chassis.drag_area_m2 * speed * dt));
}

void Vehicle::fail(const std::string& why) {
  failed_ = true;
  failure_ = why;
  body_->setLinearVelocity(btVector3(0, 0, 0));
  body_->setAngularVelocity(btVector3(0, 0, 0));
  body_->setMassProps(0.0f, btVector3(0, 0, 0));  // frozen: the session reports and goes safe
  sig_->physics_ok.set(0.0);
}

// Finite, and no faster than any vehicle goes (150 m/s, 60 rad/s): otherwise the solver diverged.
bool Vehicle::body_state_sane() const {
  const btVector3 p = body_->getWorldTransform().getOrigin();
  const btVector3 v = body_->getLinearVelocity();
  const btVector3 w = body_->getAngularVelocity();
  const double speed = v.length(), spin = w.length();
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()) && std::isfinite(speed) &&
         std::isfinite(spin) && speed <= 150.0 && spin <= 60.0;
}

void Vehicle::advance(const TickContext& ctx) {
  if (failed_) return;
  if (!body_state_sane()) {
    fail("vehicle physics diverged at t = " + std::to_string(ctx.time_s) + " s (position or velocity not finite or absurd)");
    return;
  }
  const btTransform& t = body_->getWorldTransform();
  const btVector3 v = body_->getLinearVelocity();
  const btVector3 w = body_->getAngularVelocity();
  for (int k = 0; k < 3; ++k) {
    accel_world_[k] = static_cast<double>(v[k] - velocity_before_[k]) / ctx.dt_s;
  }
  const btVector3 w_body = w * t.getBasis();  // transpose(R) * w
  const btVector3 w_body_before = angular_before_ * t.getBasis();
  for (int k = 0; k < 3; ++k) angular_accel_body_[k] = static_cast<double>(w_body[k] - w_body_before[k]) / ctx.dt_s;
  sum_contact_impulse(ctx.dt_s);
  publish(ctx);
}

void Vehicle::sum_contact_impulse(double dt_s) {
  // The body's contacts from this tick's solver, summed over a 10 ms window: a reader sampling
  // once per external step (sound, scoring) sees a knock that lasted a single tick. The wheels
  // are rays and never appear here, so this is what the body itself hit.
  double impulse = 0.0;
  btDispatcher* dispatcher = physics_.world().getDispatcher();
  for (int m = 0; m < dispatcher->getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
    if (manifold->getBody0() != body_.get() && manifold->getBody1() != body_.get()) continue;
    for (int c = 0; c < manifold->getNumContacts(); ++c) impulse += manifold->getContactPoint(c).getAppliedImpulse();
  }
  const std::size_t window = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(0.01 / dt_s)));
  if (impulse_window_.size() != window) impulse_window_.assign(window, 0.0);
  impulse_window_[impulse_slot_ % window] = impulse;
  ++impulse_slot_;
  double sum = 0.0;
  for (double v : impulse_window_) sum += v;
  sig_->impact.set(sum);
}

void Vehicle::publish(const TickContext& ctx) {
  Signals& s = *sig_;
  const btTransform& t = body_->getWorldTransform();
  const btMatrix3x3& R = t.getBasis();
  s.x.set(t.getOrigin().x());
  s.y.set(t.getOrigin().y());
  s.z.set(t.getOrigin().z());
  // R = Rz(yaw) Ry(pitch) Rx(roll)
  s.yaw.set(std::atan2(static_cast<double>(R[1][0]), static_cast<double>(R[0][0])));
  s.pitch.set(std::asin(std::clamp(-static_cast<double>(R[2][0]), -1.0, 1.0)));
  s.roll.set(std::atan2(static_cast<double>(R[2][1]), static_cast<double>(R[2][2])));
  const btVector3 v = body_->getLinearVelocity();
  s.vx_world.set(v.x());
  s.vy_world.set(v.y());
  s.vz_world.set(v.z());
  s.speed.set(speed_mps());
  // Specific force f = a - g, g = (0, 0, -9.81), in the vehicle frame. Bullet has already added
  // gravity's dv to the velocity when updateAction records velocity_before_, so the change over
  // the tick is what the tyres, drag and contacts did: that is f itself (at rest +9.81 up).
  const btVector3 f_world = to_bt(accel_world_[0], accel_world_[1], accel_world_[2]);
  const btVector3 f = f_world * R;
  s.fx.set(f.x());
  s.fy.set(f.y());
  s.fz.set(f.z());
  const btVector3 w = body_->getAngularVelocity() * R;
  s.p.set(w.x());
  s.q.set(w.y());
  s.r.set(w.z());
  // At the head: f + dw/dt x r + w x (w x r).
  const auto& h = def_.chassis.driver_head_m;
  const btVector3 r = to_bt(h[0], h[1], h[2]);
  const btVector3 alpha = to_bt(angular_accel_body_[0], angular_accel_body_[1], angular_accel_body_[2]);
  const btVector3 fh = f + alpha.cross(r) + w.cross(w.cross(r));
  s.head_fx.set(fh.x());
  s.head_fy.set(fh.y());
  s.head_fz.set(fh.z());

  const PowertrainState& ps = powertrain_.state();
  s.rpm.set(powertrain_.rpm());
  s.engine_torque.set(ps.engine_torque_nm);
  s.engine_running.set(ps.running ? 1.0 : 0.0);
  s.gear.set(ps.gear);
  s.wheel_torque.set(ps.wheel_torque_total_nm);
  // The warning lamps are powered with the ignition key.
  const double oil_pa = oil_pressure_pa(powertrain_.rpm());
  s.oil_pressure.set(oil_pa);
  s.oil_pressure_low.set(input_.pressed(CabButton::ignition) && oil_pa < OilPressureDef{}.low_switch_pa ? 1.0 : 0.0);
  s.engine_fault.set(s.fault_engine_failure.get() >= 0.5 || ps.stalled ? 1.0 : 0.0);
  double feel = 0.0;
  bool abs = false;
  for (std::size_t i = 0; i < wheels_.size(); ++i) {
    const WheelState& wh = wheels_[i];
    const auto& ws = s.wheel[i];
    ws.omega.set(wh.omega);
    ws.slip.set(wh.slip_ratio);
    ws.slip_angle.set(wh.slip_angle_rad);
    ws.fz.set(wh.fz_n);
    ws.fx.set(wh.fx_n);
    ws.fy.set(wh.fy_n);
    ws.sinkage.set(wh.sinkage_m);  // below the undisturbed surface
    ws.surface.set(wh.surface);
    ws.steer.set(wh.steer_rad);
    ws.compression.set(wh.compression_m);
    abs = abs || wh.abs_releasing;
    // Feel: aligning moment plus the caster trail's moment of the lateral force, on steered wheels.
    if (def_.axles[i / 2].max_steer_deg != 0.0) feel += wh.mz_nm - 0.03 * wh.fy_n;
  }
  s.steer_torque.set(feel / def_.steering.steering_column_ratio);
  s.abs_active.set(abs ? 1.0 : 0.0);
  s.in_steer.set(input_.steer);
  s.in_throttle.set(input_.throttle);
  s.in_brake.set(input_.brake);
  s.in_clutch.set(input_.clutch);
  s.in_gear.set(input_.gear);
  s.in_buttons.set(input_.buttons);
  const auto lamps = flasher_.update(input_.pressed(CabButton::indicator_left), input_.pressed(CabButton::indicator_right),
                                     ctx.time_s + ctx.dt_s);
  s.lamp_left.set(lamps.left ? 1.0 : 0.0);
  s.lamp_right.set(lamps.right ? 1.0 : 0.0);
}

}  // namespace cabsim::vehicle
