// The vehicle by wheel: one wheel's forces for one tick, as the named steps of its model, in the
// order they run (Vehicle::wheel_forces): steering, suspension, contact frame, tyre (with the
// standstill stick), the wheel's impulse on the body, soil and rut, then the wheel's spin.
// Each step reads what the earlier ones left in WheelTick; the floating-point operations are
// those of the single function this was, in the same order (logs stay byte-identical).
#include <algorithm>
#include <cmath>

#include <btBulletDynamicsCommon.h>

#include "sim/core/constants.hpp"
#include "sim/vehicle/vehicle.hpp"
#include "sim/vehicle/vehicle_signals.hpp"

namespace cabsim::vehicle {

namespace {
// A punctured (flat) tyre, fault/puncture_wheel: it rolls on its collapsed carcass, so the hub
// sits lower and the rolling radius is smaller, the flexing sidewalls take far more work to roll
// (rolling resistance of a flat about 0.1-0.2, against 0.01 inflated) and the carcass gives
// little side force per slip angle. Estimates for a tyre without a run-flat insert; the extra
// rolling drag on one side is what pulls the vehicle towards the flat.
constexpr double kFlatRadiusFraction = 0.85;
constexpr double kFlatExtraRollingResistance = 0.12;
constexpr double kFlatCorneringFraction = 0.3;
constexpr double kDegToRad = M_PI / 180.0;

btVector3 to_bt(double x, double y, double z) {
  return btVector3(static_cast<btScalar>(x), static_cast<btScalar>(y), static_cast<btScalar>(z));
}

// Low-speed damping of the tyre's deflection states fades out between these speeds: above them
// the relaxation itself damps; below, the deflection is a spring that would ring without it.
double low_speed_fade(double speed_mps) { return std::clamp(1.0 - (speed_mps - 0.5) / 2.5, 0.0, 1.0); }
// Below a few cm/s the relaxation's decay term |vx| u / sigma is turned off: the deflection is then
// a spring tied to the ground (static friction), which only slides at the friction limit. With the
// decay on, the tiny rocking of a parked vehicle bleeds the deflection away every tick and the
// vehicle creeps down a slope.
double standstill_hold(double speed_mps) { return std::clamp(1.0 - (speed_mps - 0.05) / 0.25, 0.0, 1.0); }
}  // namespace

// The wheels' places at ride height (wheel_layout.hpp): each suspension under its share of the
// weight (mass g / wheel count), as the vehicle starts.
std::vector<WheelPlace> wheel_layout(const VehicleDef& def, const AxleTyres& tyres) {
  std::vector<WheelPlace> wheels;
  const double static_load = def.chassis.mass_kg * gravity_mps2 / def.wheel_count();
  for (int i = 0; i < def.wheel_count(); ++i) {
    const AxleDef& axle = def.axles[static_cast<std::size_t>(i / 2)];
    const double y = (i % 2) == 0 ? 0.5 * axle.track_m : -0.5 * axle.track_m;
    WheelPlace w;
    w.hardpoint_m = {axle.x_m, y, axle.hardpoint_z_m};
    w.ride_compression_m = static_load / axle.suspension.spring_n_per_m;
    w.centre_m = {axle.x_m, y, axle.hardpoint_z_m - axle.suspension.rest_length_m + w.ride_compression_m};
    const TyreModel& tyre = tyres.of_wheel(i);
    w.radius_m = tyre.unloaded_radius_m();
    w.width_m = tyre.width_m();
    w.rim_radius_m = tyre.rim_radius_m();
    wheels.push_back(w);
  }
  return wheels;
}

// What one wheel's steps hand on to the next within a tick.
struct Vehicle::WheelTick {
  int index = 0;
  double dt = 0.0;
  bool left = true;
  bool flat = false;        // fault/puncture_wheel names this wheel
  double radius = 0.0;      // rolling radius this tick (a flat's is smaller)
  btVector3 up, down;       // the body's z axis and its opposite
  // Suspension: the ray from the hard point and what it hit.
  btVector3 hardpoint;
  double ray_length = 0.0;
  terrain::RayHit hit{};
  const terrain::SoilParams* soil = nullptr;  // null: the ground under the wheel is not deformable
  // Contact frame: the ground's normal, the wheel's heading and its side on the ground plane,
  // the contact from the CG, and the wheel centre's velocity along them.
  btVector3 normal, longitudinal, lateral, contact_from_cg;
  double vx = 0.0, vy = 0.0;
  // Tyre: the slip velocity, how much the contact sticks (1 at rest), the relaxation lengths.
  double slip_velocity_x = 0.0;
  double hold = 0.0;
  double sigma_x = 0.0, sigma_y = 0.0;
};

// The grip of the contact at this load: the friction the tyre has and the stiffness of its
// deflection spring (the standstill stick and the low-speed damping use the same numbers).
struct Vehicle::ContactGrip {
  double mu_scale = 1.0;   // the surface's friction scaling times the contact's own factor
  double fz_ref = 1.0;
  TyreLoadResponse at_load;
  double mu_x = 0.0, mu_y = 0.0;
  double k_x = 0.0, k_y = 0.0;
};

void Vehicle::wheel_forces(int i, double dt, double drive_torque, const btVector3& up) {
  WheelTick t;
  t.index = i;
  t.dt = dt;
  t.left = (i % 2) == 0;
  t.flat = std::lround(sig_->fault_puncture_wheel.get()) == i;
  t.radius = (t.flat ? kFlatRadiusFraction : 1.0) * tyres_->of_wheel(i).unloaded_radius_m();
  t.up = up;
  t.down = -up;
  steer(t);
  if (!suspension(t)) {
    integrate_wheel(i, dt, drive_torque, brake_torque(i));
    return;
  }
  contact_frame(t);
  tyre(t);
  apply_wheel_impulse(t);
  const double rolling = rolling_resistance(t);
  integrate_wheel(i, dt, drive_torque, brake_torque(i) + rolling);
}

// Steering: Ackermann about the turn centre on the line x = ackermann_x.
void Vehicle::steer(WheelTick& t) {
  WheelState& w = wheels_[static_cast<std::size_t>(t.index)];
  const AxleDef& axle = def_.axles[static_cast<std::size_t>(t.index / 2)];
  const double nominal = input_.steer * axle.max_steer_deg * kDegToRad;
  w.steer_rad = 0.0;
  if (std::fabs(nominal) > 1e-9) {
    const double lever = axle.x_m - def_.steering.ackermann_x_m;
    const double turn_radius = lever / std::tan(nominal);  // + left
    const double y = t.left ? 0.5 * axle.track_m : -0.5 * axle.track_m;
    w.steer_rad = std::atan2(lever, turn_radius - y);
    if (w.steer_rad > M_PI / 2) w.steer_rad -= M_PI;
    if (w.steer_rad < -M_PI / 2) w.steer_rad += M_PI;
  }
}

// Suspension: a ray from the hard point straight down the body's z axis finds the ground; the
// spring, damper, bump stop and anti-roll bar give the wheel's load. False when the wheel hangs
// free (then it carries nothing and its tyre relaxes).
bool Vehicle::suspension(WheelTick& t) {
  WheelState& w = wheels_[static_cast<std::size_t>(t.index)];
  const AxleDef& axle = def_.axles[static_cast<std::size_t>(t.index / 2)];
  const SuspensionDef& susp = axle.suspension;
  const btTransform& body = body_->getWorldTransform();
  const auto& place = layout_[static_cast<std::size_t>(t.index)].hardpoint_m;
  const btVector3 hardpoint_local = to_bt(place[0], place[1], place[2]);
  t.hardpoint = body * hardpoint_local;
  t.ray_length = susp.rest_length_m + t.radius;
  const double from[3] = {t.hardpoint.x(), t.hardpoint.y(), t.hardpoint.z()};
  const double to[3] = {t.hardpoint.x() + t.down.x() * t.ray_length, t.hardpoint.y() + t.down.y() * t.ray_length,
                        t.hardpoint.z() + t.down.z() * t.ray_length};
  const double previous_compression = w.compression_m;
  w.contact = terrain_.raycast(from, to, t.hit);
  if (!w.contact) {
    w.compression_m = 0.0;
    w.fz_n = w.fx_n = w.fy_n = w.mz_nm = 0.0;
    w.deflection_x_m = w.deflection_y_m = 0.0;
    return false;
  }
  w.surface = t.hit.surface;
  // On soft soil the tyre sits its sinkage below the surface the ray found (last tick's sinkage:
  // it depends on the load this tick computes, and a 1 ms lag keeps the loop explicit).
  t.soil = terrain_.soil(w.surface);
  // w.sinkage_m is the depth below the undisturbed surface, and the ray found the rutted one:
  // the wheel's own rut, pressed as it passes, must not lower the wheel a second time (that was
  // tried and made the wheel hop, its load swinging 0.3 to 13 kN at 5 m/s), so the part of the
  // sinkage that the rut already shows is taken off. An older rut deeper than this wheel's
  // sinkage lets it down into it at the sinkage's own lag.
  double rut_under_m = 0.0;
  if (!t.soil) w.sinkage_m = 0.0;
  else if (const terrain::DeformationLayer* ruts = terrain_.deformation()) rut_under_m = std::max(0.0, -ruts->delta(t.hit.point[0], t.hit.point[1]));
  w.compression_m = std::max(0.0, susp.rest_length_m - (t.hit.fraction * t.ray_length - t.radius) - (w.sinkage_m - rut_under_m));
  const double rate = (w.compression_m - previous_compression) / t.dt;
  double spring = susp.spring_n_per_m * w.compression_m +
                  (rate > 0 ? susp.damper_bump_n_s_per_m : susp.damper_rebound_n_s_per_m) * rate;
  if (w.compression_m > susp.travel_m) spring += susp.bump_stop_n_per_m * (w.compression_m - susp.travel_m);
  // Anti-roll bar: the difference to the other wheel of the axle, measured last tick for the
  // right wheel's partner and this tick for the left's (an error of one tick at 1 kHz).
  const WheelState& partner = wheels_[static_cast<std::size_t>(t.left ? t.index + 1 : t.index - 1)];
  spring += susp.anti_roll_n_per_m * (w.compression_m - partner.compression_m);
  w.fz_n = std::max(0.0, spring);
  return true;
}

// Contact frame: the wheel's heading projected on the ground plane, and the wheel centre's
// velocity in it.
void Vehicle::contact_frame(WheelTick& t) {
  const WheelState& w = wheels_[static_cast<std::size_t>(t.index)];
  const SuspensionDef& susp = def_.axles[static_cast<std::size_t>(t.index / 2)].suspension;
  const btTransform& body = body_->getWorldTransform();
  t.normal = to_bt(t.hit.normal[0], t.hit.normal[1], t.hit.normal[2]);
  const btVector3 heading = body.getBasis() * to_bt(std::cos(w.steer_rad), std::sin(w.steer_rad), 0.0);
  t.longitudinal = heading - t.normal * heading.dot(t.normal);
  t.longitudinal.normalize();
  t.lateral = t.normal.cross(t.longitudinal);
  const btVector3 contact = to_bt(t.hit.point[0], t.hit.point[1], t.hit.point[2]);
  t.contact_from_cg = contact - body.getOrigin();
  // The slip velocities are those of the wheel centre (as TyreInput states), not of the body
  // point at the contact patch: the ray is fixed to the body, so that point sits ~0.9 m below
  // the CG and every roll, pitch and yaw wobble of a parked vehicle swept it over the ground,
  // winding the standstill deflection up to its limit (the handbrake then had no longitudinal
  // grip left). The hub moves with the body but a tyre's radius closer to the roll and pitch
  // axes; that is what a wheel that stays upright on its suspension feels.
  const btVector3 hub = t.hardpoint + t.down * static_cast<btScalar>(susp.rest_length_m - w.compression_m);
  const btVector3 v = body_->getVelocityInLocalPoint(hub - body.getOrigin());
  t.vx = static_cast<double>(v.dot(t.longitudinal));
  t.vy = static_cast<double>(v.dot(t.lateral));
}

// Tyre deflection states (relaxation): d(u)/dt = slip velocity - |vx|/sigma * u, integrated
// implicitly so it is stable at any speed; the slip the tyre feels is u / sigma.
void Vehicle::relax_deflection(WheelTick& t) {
  WheelState& w = wheels_[static_cast<std::size_t>(t.index)];
  const TyreRelaxation relaxation = tyres_->of_wheel(t.index).relaxation_lengths(w.fz_n);
  t.sigma_x = relaxation.longitudinal_m;
  t.sigma_y = relaxation.lateral_m;
  t.slip_velocity_x = w.omega * t.radius - t.vx;
  const double old_u = w.deflection_x_m, old_v = w.deflection_y_m;
  t.hold = standstill_hold(std::fabs(t.vx));
  const double decay_speed = std::fabs(t.vx) * (1.0 - t.hold);
  w.deflection_x_m = (old_u + t.dt * t.slip_velocity_x) / (1.0 + t.dt * decay_speed / t.sigma_x);
  w.deflection_y_m = (old_v + t.dt * t.vy) / (1.0 + t.dt * decay_speed / t.sigma_y);
  w.deflection_x_m = std::clamp(w.deflection_x_m, -t.sigma_x, t.sigma_x);
  w.deflection_y_m = std::clamp(w.deflection_y_m, -1.5 * t.sigma_y, 1.5 * t.sigma_y);
}

// The surface's friction scaling times the contact's own factor: an imported road's MU per
// element (Adams RDF), 1 on the height map. One query for the four load properties (each alone
// is a tyre evaluation of its own).
Vehicle::ContactGrip Vehicle::grip(const WheelTick& t) const {
  const WheelState& w = wheels_[static_cast<std::size_t>(t.index)];
  ContactGrip g;
  g.mu_scale = signals_->value(sig_->mu_scale[static_cast<std::size_t>(w.surface)]) * t.hit.friction_factor;
  g.fz_ref = std::max(w.fz_n, 1.0);
  g.at_load = tyres_->of_wheel(t.index).load_response(g.fz_ref);
  g.mu_x = g.mu_scale * g.at_load.peak_mu_x;
  g.mu_y = g.mu_scale * g.at_load.peak_mu_y;
  g.k_x = g.at_load.longitudinal_slip_stiffness / t.sigma_x;
  g.k_y = (t.flat ? kFlatCorneringFraction : 1.0) * g.at_load.cornering_stiffness / t.sigma_y;
  return g;
}

// Near standstill the contact sticks (a brush model with one bristle): the deflection is a
// spring tied to the ground, of the tyre's own slip stiffnesses over its relaxation lengths,
// k_x = C_kappa / sigma_x and k_y = C_alpha / sigma_y, so its force joins the Magic Formula's
// slope at small slip without a step. The two force components are limited together by the
// friction ellipse (peak mu_x, mu_y times Fz): past it the patch slides and the deflection is
// pulled back onto the ellipse. Rejected: clamping u and v separately at the slip of peak
// force and feeding them to the combined-slip formula: a lateral deflection wound up to its
// clamp then left no longitudinal capacity at all, and a handbraked vehicle crept downhill.
// Returns the stick's force (fx, fy); zero while the contact does not hold.
std::pair<double, double> Vehicle::standstill_stick(const WheelTick& t, const ContactGrip& g) {
  WheelState& w = wheels_[static_cast<std::size_t>(t.index)];
  double stick_fx = 0.0, stick_fy = 0.0;
  if (!(t.hold > 0.0)) return {stick_fx, stick_fy};
  const double ex = g.k_x * w.deflection_x_m / (g.mu_x * w.fz_n + 1e-9);
  const double ey = g.k_y * w.deflection_y_m / (g.mu_y * w.fz_n + 1e-9);
  const double use = std::hypot(ex, ey);
  if (use > 1.0) {
    const double back = t.hold / use + (1.0 - t.hold);
    w.deflection_x_m *= back;
    w.deflection_y_m *= back;
  }
  // Damping near critical for the tyre spring carrying the chassis' share, so a parked
  // vehicle settles in a few oscillations. Both are explicit at the 1 ms tick: c dt / m stays
  // below 1/2 for the chassis share and, longitudinally, for the wheel's own equivalent mass
  // I / R^2 (a free wheel is the lightest thing the tyre spring moves).
  const double mass_share = def_.chassis.mass_kg / def_.wheel_count();
  const double wheel_mass = wheel_inertia(t.index) / (t.radius * t.radius);
  const double c_x = std::min({0.5 * wheel_mass / t.dt, 0.5 * mass_share / t.dt, 2.0 * std::sqrt(g.k_x * mass_share)});
  const double c_y = std::min(0.5 * mass_share / t.dt, 2.0 * std::sqrt(g.k_y * mass_share));
  stick_fx = g.k_x * w.deflection_x_m + c_x * t.slip_velocity_x;
  stick_fy = -(g.k_y * w.deflection_y_m + c_y * t.vy);
  const double total = std::hypot(stick_fx / (g.mu_x * w.fz_n + 1e-9), stick_fy / (g.mu_y * w.fz_n + 1e-9));
  if (total > 1.0) {
    stick_fx /= total;
    stick_fy /= total;
  }
  return {stick_fx, stick_fy};
}

// Tyre: the deflection states, the standstill stick, the tyre model's forces at the slip the
// deflection gives, damped at low speed and blended into the stick as the wheel comes to rest.
void Vehicle::tyre(WheelTick& t) {
  WheelState& w = wheels_[static_cast<std::size_t>(t.index)];
  relax_deflection(t);
  const ContactGrip g = grip(t);
  const auto [stick_fx, stick_fy] = standstill_stick(t, g);
  w.slip_ratio = w.deflection_x_m / t.sigma_x;
  w.slip_angle_rad = std::atan(w.deflection_y_m / t.sigma_y);

  TyreInput tin;
  tin.fz_n = w.fz_n;
  tin.slip_ratio = w.slip_ratio;
  tin.slip_angle_rad = t.flat ? std::atan(kFlatCorneringFraction * w.deflection_y_m / t.sigma_y) : w.slip_angle_rad;
  tin.vx_mps = t.vx;
  tin.mu_scale = g.mu_scale;
  const TyreOutput f = tyres_->of_wheel(t.index).forces(tin);
  // At low speed the deflection spring is damped (Pacejka's low-speed model), so a parked
  // vehicle settles instead of ringing. The damping is a fraction of critical for the chassis
  // share on the tyre's spring; longitudinally it is also capped so that the explicit wheel-spin
  // integration stays stable (c dt / (I / R^2) < 1/2).
  const double fade = low_speed_fade(std::fabs(t.vx));
  if (fade > 0.0) {
    const double mass_share = def_.chassis.mass_kg / def_.wheel_count();
    const double wheel_mass = wheel_inertia(t.index) / (t.radius * t.radius);
    const double c_x = std::min(0.5 * wheel_mass / t.dt, 0.5 * 2.0 * std::sqrt(g.k_x * mass_share));
    const double c_y = 0.5 * 2.0 * std::sqrt(g.k_y * mass_share);
    w.fx_n = f.fx_n + fade * c_x * t.slip_velocity_x;
    w.fy_n = f.fy_n - fade * c_y * t.vy;
    const double peak_mu_x = w.fz_n == g.fz_ref ? g.at_load.peak_mu_x : tyres_->of_wheel(t.index).peak_mu_x(w.fz_n);
    const double limit = 1.2 * tin.mu_scale * peak_mu_x * w.fz_n;
    w.fx_n = std::clamp(w.fx_n, -limit, limit);
    w.fy_n = std::clamp(w.fy_n, -limit, limit);
  } else {
    w.fx_n = f.fx_n;
    w.fy_n = f.fy_n;
  }
  w.fx_n = t.hold * stick_fx + (1.0 - t.hold) * w.fx_n;
  w.fy_n = t.hold * stick_fy + (1.0 - t.hold) * w.fy_n;
  w.mz_nm = f.mz_nm;
  // A locked wheel slides: Coulomb friction acts against the contact patch's sliding velocity,
  // whatever way the wheel points, so steering a locked wheel does not turn the vehicle. The
  // Magic Formula's combined-slip force keeps its magnitude, not its direction.
  const double sliding = std::hypot(t.vx, t.vy);
  if (w.omega == 0.0 && sliding > 0.5) {
    const double magnitude = std::hypot(w.fx_n, w.fy_n);
    w.fx_n = -magnitude * t.vx / sliding;
    w.fy_n = -magnitude * t.vy / sliding;
    w.mz_nm = 0.0;
  }
}

// The wheel's force on the body. On soft soil the thrust cannot exceed what the soil's shear
// strength gives (Mohr-Coulomb, from last tick's contact): a wheel in mud spins instead of
// pulling harder.
void Vehicle::apply_wheel_impulse(const WheelTick& t) {
  WheelState& w = wheels_[static_cast<std::size_t>(t.index)];
  if (t.soil && w.soil_traction_limit_n > 0.0) w.fx_n = std::clamp(w.fx_n, -w.soil_traction_limit_n, w.soil_traction_limit_n);
  const btVector3 force = t.up * static_cast<btScalar>(w.fz_n) + t.longitudinal * static_cast<btScalar>(w.fx_n) +
                          t.lateral * static_cast<btScalar>(w.fy_n);
  // As impulses: Bullet integrates velocities before it calls actions and clears forces after
  // the step, so a force applied here would never act (btRaycastVehicle does the same). They are
  // summed and applied once after all wheels (updateAction): applied wheel by wheel, each
  // wheel's impulse changed the body velocity the next wheel measured (the left wheel's load
  // impulse rolled the body before the right wheel looked), a bias of mm/s between the two
  // sides of an axle every tick that wound the standstill deflections up against each other.
  const btVector3 impulse = force * static_cast<btScalar>(t.dt);
  pending_impulse_ += impulse;
  pending_torque_impulse_ += t.contact_from_cg.cross(impulse) + t.normal * static_cast<btScalar>(w.mz_nm * t.dt);
}

// Rolling resistance acts on the wheel like a brake that cannot reverse it (the torque returned);
// on soft soil the work of pressing the rut (Bekker's compaction resistance) adds to it.
double Vehicle::rolling_resistance(const WheelTick& t) {
  const WheelState& w = wheels_[static_cast<std::size_t>(t.index)];
  double rolling = (signals_->value(sig_->rolling_scale[static_cast<std::size_t>(w.surface)]) +
                    (t.flat ? kFlatExtraRollingResistance : 0.0)) * w.fz_n * t.radius;
  if (t.soil && w.fz_n > 0.0) rolling += soil_and_rut(t) * t.radius;
  else wheels_[static_cast<std::size_t>(t.index)].soil_traction_limit_n = 0.0;
  return rolling;
}

// Soil and rut: the soil's answer to the wheel (Bekker-Wong sinkage, Mohr-Coulomb traction
// limit) and the rut it presses. Returns the compaction resistance, N.
double Vehicle::soil_and_rut(const WheelTick& t) {
  WheelState& w = wheels_[static_cast<std::size_t>(t.index)];
  terrain::WheelOnSoil on;
  on.radius_m = t.radius;
  on.width_m = layout_[static_cast<std::size_t>(t.index)].width_m;  // the tyre's own (a .tir's WIDTH)
  on.load_n = w.fz_n;
  on.slip = std::clamp(std::fabs(w.slip_ratio), 0.0, 1.0);
  // The soil remembers earlier passes: where the rut layer was pressed, the soil there is
  // compacted to the rut's depth, so a second pass sinks less and resists less.
  terrain::DeformationLayer* ruts = terrain_.deformation();
  const terrain::SoilState state = ruts ? ruts->soil_state(t.hit.point[0], t.hit.point[1]) : terrain::SoilState{};
  const terrain::SoilContact contact = terrain::wheel_on_soil(*t.soil, state, on);
  // Sinkage follows the soil's answer with a 50 ms lag, as the tyre ploughs in or climbs out:
  // no launch off a step, and no tick-to-tick ringing between load and sinkage (a rate clamp
  // was tried and rang: the damper saw the sinkage's steps as suspension speed).
  w.sinkage_m += (contact.depth_m - w.sinkage_m) * std::min(1.0, t.dt / 0.05);
  w.soil_traction_limit_n = contact.traction_limit_n;
  // The rut: the patch pressed to the depth the wheel reached below the undisturbed surface.
  // The layer limits each cell's rate, so the ray's ground moves gradually under the wheel and
  // the sinkage above shrinks as the rut takes its place (no double counting).
  double press_dt = t.dt;
  if (ruts && w.rut.due(t.hit.point[0], t.hit.point[1], t.dt, ruts->settings().cell_m, press_dt)) {
    terrain::WheelPatch patch;
    patch.x = t.hit.point[0];
    patch.y = t.hit.point[1];
    patch.heading_rad = std::atan2(static_cast<double>(t.longitudinal.y()), static_cast<double>(t.longitudinal.x()));
    patch.length_m = std::max(0.05, contact.contact_length_m);
    patch.width_m = on.width_m;
    patch.depth_m = contact.depth_m;
    ruts->press(patch, press_dt);
  }
  return contact.compaction_resistance_n;
}

// The wheel's spin: drive, tyre and brake torques over the wheel's inertia, and ABS.
void Vehicle::integrate_wheel(int i, double dt, double drive_torque, double brake_torque) {
  WheelState& w = wheels_[static_cast<std::size_t>(i)];
  const double radius = tyres_->of_wheel(i).unloaded_radius_m();
  const double inertia = wheel_inertia(i);
  // Free spin-up from drive and tyre force, then the brake removes speed up to its capacity but
  // never reverses the wheel: a locked wheel stays exactly at rest.
  double omega = w.omega + dt * (drive_torque - w.fx_n * radius) / inertia;
  const double brake_step = dt * brake_torque / inertia;
  if (std::fabs(omega) <= brake_step) omega = 0.0;
  else omega -= std::copysign(brake_step, omega);
  w.omega = omega;

  // ABS: release a wheel whose braking slip passes the threshold, re-apply once it recovers.
  // Below walking pace ABS is off, as in real systems, so the vehicle can come to rest.
  if (def_.brakes.abs && input_.brake > 0.05) {
    const double vx = speed_mps();
    const double slip = (w.omega * radius - vx) / std::max(std::fabs(vx), 1.0);
    // Past twice the threshold the held-back torque is not enough to spin the wheel up (an
    // unloaded rear wheel on a heavy vehicle): the valve dumps the pressure entirely.
    if (std::fabs(vx) < 2.0) w.abs_releasing = false;
    else if (slip < -def_.brakes.abs_slip_threshold) w.abs_releasing = true;
    else if (slip > -0.5 * def_.brakes.abs_slip_threshold) w.abs_releasing = false;
    w.abs_dumping = w.abs_releasing && slip < -2.0 * def_.brakes.abs_slip_threshold;
  } else {
    w.abs_releasing = false;
    w.abs_dumping = false;
  }
}

}  // namespace cabsim::vehicle
