#pragma once
// What a vehicle's own parameters predict, without running it: the static axle loads on its
// springs, the tyre's peak friction at those loads, and the linear single-track (bicycle) model
// generalised to any number of axles. The maneuvers report these beside what the full model
// does, and the physics tests compare the two.
#include <vector>

#include "sim/core/constants.hpp"
#include "sim/vehicle/axle_tyres.hpp"
#include "sim/vehicle/tyre.hpp"
#include "sim/vehicle/vehicle_def.hpp"

namespace cabsim::vehicle {

// Static load of each axle (both wheels together, N) on its linear springs and rigid tyres of
// their axle's tyre radius, from the file's geometry: the design attitude (level, CG at cg_height_m)
// corrected by the heave and pitch that balance weight and moment. Three and four axles are
// statically indeterminate, so the springs and rest lengths decide the shares.
// drive_force_n: a forward force at the ground (drag or acceleration it balances) and the nose-up
// pitch moment F h it brings, which moves load to the rear axles.
std::vector<double> static_axle_loads(const VehicleDef& def, const AxleTyres& tyres, double gravity = gravity_mps2,
                                      double drive_force_n = 0.0);

// The tyre radius of the first driven axle: the wheel speed a gearbox's shift speeds are read at.
double driven_wheel_radius_m(const VehicleDef& def, const AxleTyres& tyres);

// Peak longitudinal / lateral friction coefficient of the tyres (their mean over the axles where
// axles run on different tyres) at the mean static wheel load, on a
// surface with friction scaling mu_scale. The mean load is the bound: for a tyre whose force
// m(Fz) = mu(Fz) Fz is concave in the load (load sensitivity), sum m(Fz_i) with sum Fz_i fixed is
// largest when all loads are equal, so no load transfer can brake or corner harder than this.
double peak_mu_x_at_static_load(const VehicleDef& def, const AxleTyres& tyres, double mu_scale);
double peak_mu_y_at_static_load(const VehicleDef& def, const AxleTyres& tyres, double mu_scale);

// The steady-state linear single-track model: every axle a cornering stiffness C_i (both wheels,
// at its load at the operating point) at x_i from the CG, steered by k_i = max_steer_i / max_steer_front times the
// front road-wheel angle delta, its side force acting a pneumatic trail behind the axle (the
// tyre's aligning moment at small slip). Steady cornering: delta = A * curvature + K * ay.
struct SingleTrackModel {
  double curvature_gain_rad_m = 0.0;   // A: road-wheel angle per curvature (the wheelbase for 2 axles)
  double understeer_rad_per_mps2 = 0.0;  // K
  double understeer_deg_per_g(double gravity = gravity_mps2) const;
  // Front road-wheel angle for steady cornering at speed u with lateral acceleration ay.
  double steer_for(double speed_mps, double ay_mps2) const;
};
// drive_force_n: the forward ground force at the operating point (drag at the speed plus mass
// times the longitudinal acceleration); its load transfer changes each axle's C_i.
// rolling_resistance: the surface's coefficient. Each wheel's rolling resistance is proportional
// to its load, so the lateral load transfer of a turn makes the outer wheels roll harder than the
// inner ones: a yaw moment against the turn, linear in ay (with open differentials or coasting).
SingleTrackModel single_track_model(const VehicleDef& def, const AxleTyres& tyres, double drive_force_n = 0.0,
                                    double rolling_resistance = 0.0);

// Lateral load transfer of each axle per unit lateral acceleration (N per m/s^2: outer wheel
// minus mean), from the roll stiffness of its springs and anti-roll bar, the body rolling as one
// about the ground with the CG at cg_height_m (its sideways shift as it rolls included).
std::vector<double> lateral_load_transfer_per_ay(const VehicleDef& def);

}  // namespace cabsim::vehicle
