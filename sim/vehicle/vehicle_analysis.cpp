#include "sim/vehicle/vehicle_analysis.hpp"

#include <algorithm>
#include <cmath>

#include "sim/core/constants.hpp"

namespace cabsim::vehicle {

std::vector<double> static_axle_loads(const VehicleDef& def, const AxleTyres& tyres, double gravity,
                                      double drive_force_n) {
  // Rigid tyres, linear springs. At the design attitude (level, CG at cg_height_m) axle i is
  // compressed by c_i = rest_length - (cg_height + hardpoint_z - R); the body then sinks by d and
  // pitches nose-down by theta until F_i = 2 k_i (c_i + d + x_i theta) carry the weight with no
  // pitch moment: sum F_i = m g, sum x_i F_i = 0. A drive force F at the ground (holding speed
  // against drag, or accelerating) pitches the body nose-up by F h: sum x_i F_i = -F h.
  // R is each axle's own tyre radius.
  const auto compression = [&](std::size_t i) {
    const AxleDef& a = def.axles[i];
    return a.suspension.rest_length_m - (def.chassis.cg_height_m + a.hardpoint_z_m - tyres.of_axle(i).unloaded_radius_m());
  };
  double s_k = 0.0, s_kx = 0.0, s_kxx = 0.0, s_kc = 0.0, s_kxc = 0.0;
  for (std::size_t i = 0; i < def.axles.size(); ++i) {
    const AxleDef& a = def.axles[i];
    const double k = 2.0 * a.suspension.spring_n_per_m;
    const double c = compression(i);
    s_k += k;
    s_kx += k * a.x_m;
    s_kxx += k * a.x_m * a.x_m;
    s_kc += k * c;
    s_kxc += k * a.x_m * c;
  }
  const double weight = def.chassis.mass_kg * gravity;
  const double moment = -drive_force_n * def.chassis.cg_height_m - s_kxc;
  const double det = s_k * s_kxx - s_kx * s_kx;
  const double d = ((weight - s_kc) * s_kxx - s_kx * moment) / det;
  const double theta = (s_k * moment - s_kx * (weight - s_kc)) / det;
  std::vector<double> loads;
  for (std::size_t i = 0; i < def.axles.size(); ++i) {
    const AxleDef& a = def.axles[i];
    loads.push_back(2.0 * a.suspension.spring_n_per_m * (compression(i) + d + a.x_m * theta));
  }
  return loads;
}

double driven_wheel_radius_m(const VehicleDef& def, const AxleTyres& tyres) {
  for (std::size_t a = 0; a < def.axles.size(); ++a)
    if (def.axles[a].driven) return tyres.of_axle(a).unloaded_radius_m();
  return tyres.of_axle(0).unloaded_radius_m();  // a vehicle file always has a driven axle
}

namespace {
// The mean over the axles of a tyre's peak friction at the mean static wheel load. With one tyre
// on every axle that is the tyre's own number (no averaging, so its rounding stays as it was).
template <class PeakMu>
double mean_peak_mu(const VehicleDef& def, const AxleTyres& tyres, PeakMu peak_mu) {
  const double mean_load = def.chassis.mass_kg * gravity_mps2 / def.wheel_count();
  if (tyres.uniform()) return peak_mu(tyres.of_axle(0), mean_load);
  double sum = 0.0;
  for (std::size_t a = 0; a < tyres.axle_count(); ++a) sum += peak_mu(tyres.of_axle(a), mean_load);
  return sum / static_cast<double>(tyres.axle_count());
}
}  // namespace

double peak_mu_x_at_static_load(const VehicleDef& def, const AxleTyres& tyres, double mu_scale) {
  return mu_scale * mean_peak_mu(def, tyres, [](const TyreModel& t, double fz) { return t.peak_mu_x(fz); });
}

double peak_mu_y_at_static_load(const VehicleDef& def, const AxleTyres& tyres, double mu_scale) {
  return mu_scale * mean_peak_mu(def, tyres, [](const TyreModel& t, double fz) { return t.peak_mu_y(fz); });
}

double SingleTrackModel::understeer_deg_per_g(double gravity) const {
  return understeer_rad_per_mps2 * gravity * 180.0 / M_PI;
}

double SingleTrackModel::steer_for(double speed_mps, double ay_mps2) const {
  const double curvature = ay_mps2 / std::max(speed_mps * speed_mps, 1e-6);
  return curvature_gain_rad_m * curvature + understeer_rad_per_mps2 * ay_mps2;
}

std::vector<double> lateral_load_transfer_per_ay(const VehicleDef& def) {
  // Roll by phi: a spring side compresses by +-t phi / 2 (force k t phi / 2 each way), the bar
  // adds k_bar (c_self - c_partner) = +-k_bar t phi. Axle roll stiffness K_i = (k / 2 + k_bar) t^2;
  // the roll moment m ay h plus m g h phi of the displaced CG (the lateral forces act at the
  // ground) gives phi = m h ay / (sum K - m g h).
  const double m = def.chassis.mass_kg, h = def.chassis.cg_height_m;
  double k_sum = 0.0;
  for (const AxleDef& a : def.axles)
    k_sum += (0.5 * a.suspension.spring_n_per_m + a.suspension.anti_roll_n_per_m) * a.track_m * a.track_m;
  const double phi_per_ay = m * h / std::max(k_sum - m * gravity_mps2 * h, 1e-9 * k_sum);
  std::vector<double> out;
  for (const AxleDef& a : def.axles)
    out.push_back((0.5 * a.suspension.spring_n_per_m + a.suspension.anti_roll_n_per_m) * a.track_m * phi_per_ay);
  return out;
}

SingleTrackModel single_track_model(const VehicleDef& def, const AxleTyres& tyres, double drive_force_n,
                                    double rolling_resistance) {
  // Axle i: slip angle alpha_i = k_i delta - beta - x_i rho (rho = r / u = curvature), force
  // C_i alpha_i. Equilibrium: sum C_i alpha_i = m ay, sum e_i C_i alpha_i = 0, with the force's
  // lever e_i = x_i - t_i (it acts a pneumatic trail t_i behind the axle). The slip angles are
  // kinematics of the axle itself (x_i); only the yaw balance sees the trail. Solved for delta
  // and beta by Cramer's rule; delta is linear in rho and ay.
  //
  // The axle loads are those of the operating point: the static loads shifted by the drive force
  // that holds the maneuver's speed (drag, and the maneuver's own acceleration). The understeer
  // gradient is a small difference of two large slip angles, and with load-sensitive tyres
  // (C roughly proportional to Fz well below the nominal load) a 3 % shift of load between the
  // axles moves it by 0.6 deg/g on the 4x4.
  const std::vector<double> loads = static_axle_loads(def, tyres, gravity_mps2, drive_force_n);
  const double front_max = def.axles.front().max_steer_deg;
  double s_c = 0.0, s_x = 0.0, s_k = 0.0, p_c = 0.0, p_x = 0.0, p_k = 0.0;
  for (std::size_t i = 0; i < def.axles.size(); ++i) {
    const AxleDef& a = def.axles[i];
    const TyreModel& tyre = tyres.of_axle(i);
    const double c = 2.0 * tyre.cornering_stiffness(0.5 * loads[i]);
    // The tyre's side force acts a pneumatic trail t behind the wheel centre (the aligning
    // moment Mz = t Fy): for the yaw balance the axle sits at x_i - t_i.
    TyreInput probe;
    probe.fz_n = 0.5 * loads[i];
    probe.vx_mps = 20.0;
    probe.slip_angle_rad = 0.01;
    const TyreOutput plus = tyre.forces(probe);
    probe.slip_angle_rad = -0.01;
    const TyreOutput minus = tyre.forces(probe);
    const double dfy = plus.fy_n - minus.fy_n;
    const double trail = std::fabs(dfy) > 1e-9 ? -(plus.mz_nm - minus.mz_nm) / dfy : 0.0;
    const double x = a.x_m, e = a.x_m - trail;
    const double k = front_max != 0.0 ? a.max_steer_deg / front_max : 0.0;
    s_c += c;
    s_x += c * x;
    s_k += c * k;
    p_c += c * e;
    p_x += c * x * e;
    p_k += c * k * e;
  }
  // The rolling resistance moment: the outer wheel of axle i (at t_i / 2) carries dFz_i more
  // than the mean, the inner one dFz_i less, so f_r dFz_i at each gives -f_r dFz_i t_i per unit
  // ay about the CG (negative: against a left turn). The yaw balance is sum e_i C_i alpha_i +
  // n_ay ay = 0.
  const std::vector<double> transfer = lateral_load_transfer_per_ay(def);
  double n_ay = 0.0;
  for (std::size_t i = 0; i < def.axles.size(); ++i) n_ay -= rolling_resistance * transfer[i] * def.axles[i].track_m;
  // [s_k  -s_c] [delta]   [m ay + rho s_x      ]
  // [p_k  -p_c] [beta ] = [rho p_x - n_ay ay  ]
  const double det = -s_k * p_c + s_c * p_k;
  SingleTrackModel m;
  m.understeer_rad_per_mps2 = (-def.chassis.mass_kg * p_c - s_c * n_ay) / det;
  m.curvature_gain_rad_m = (-s_x * p_c + s_c * p_x) / det;
  return m;
}

}  // namespace cabsim::vehicle
