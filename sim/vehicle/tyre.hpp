#pragma once
// The tyre's side of the wheel: from slip to force. The wheel (vehicle.cpp) measures the contact
// kinematics and the load; a TyreModel turns them into forces in the contact frame (ISO 8855:
// x along the wheel heading, y to its left, z up along the contact normal).
//
// Slip definitions (ISO 8855), computed by the wheel with relaxation already applied:
//   slip_ratio     kappa = (omega*R_e - vx) / |vx|   (positive when driving)
//   slip_angle_rad alpha = atan(vy / |vx|) of the contact point velocity; a positive alpha gives
//                  a negative (rightward) lateral force, as in the Magic Formula's sign convention.
#include <memory>

namespace cabsim::vehicle {

struct TyreInput {
  double fz_n = 0.0;            // vertical load, >= 0
  double slip_ratio = 0.0;      // kappa
  double slip_angle_rad = 0.0;  // alpha
  double camber_rad = 0.0;      // gamma, positive top leaning out to the left side of the wheel
  double vx_mps = 0.0;          // longitudinal speed of the wheel centre in the wheel frame
  double mu_scale = 1.0;        // surface friction scaling (surface table), 1 = the tyre file's road
  double pressure_pa = 0.0;     // inflation pressure; 0: the tyre file's own (INFLPRES)
};

// The load-dependent properties the wheel asks for every tick, all at one load.
struct TyreLoadResponse {
  double peak_mu_x = 0.0;
  double peak_mu_y = 0.0;
  double cornering_stiffness = 0.0;
  double longitudinal_slip_stiffness = 0.0;
};

// Both relaxation lengths at one load.
struct TyreRelaxation {
  double longitudinal_m = 0.0;
  double lateral_m = 0.0;
};

struct TyreOutput {
  double fx_n = 0.0;   // longitudinal force
  double fy_n = 0.0;   // lateral force
  double mz_nm = 0.0;  // self-aligning moment about the contact normal
  double mx_nm = 0.0;  // overturning moment about the contact frame's x (the Magic Formula's; 0 elsewhere)
  double my_nm = 0.0;  // rolling-resistance moment about its y (negative against forward rolling)
};

class TyreModel {
public:
  virtual ~TyreModel() = default;
  virtual TyreOutput forces(const TyreInput& in) const = 0;
  virtual double unloaded_radius_m() const = 0;
  // The section width and the rim's radius (m; a rim of 0: not given), for drawing the wheel.
  virtual double width_m() const = 0;
  virtual double rim_radius_m() const = 0;
  virtual double vertical_stiffness_n_per_m() const = 0;
  // Relaxation lengths at a load (m): how far the tyre rolls before a slip change builds up its
  // force; they keep the tyre stable at walking pace and at standstill.
  virtual double longitudinal_relaxation_m(double fz_n) const = 0;
  virtual double lateral_relaxation_m(double fz_n) const = 0;
  // The two at one load; a model overrides it where both come from one evaluation (the values
  // must equal the single queries').
  virtual TyreRelaxation relaxation_lengths(double fz_n) const {
    return {longitudinal_relaxation_m(fz_n), lateral_relaxation_m(fz_n)};
  }
  // Peak longitudinal friction coefficient at a load on the reference surface (mu_scale = 1).
  virtual double peak_mu_x(double fz_n) const = 0;
  virtual double peak_mu_y(double fz_n) const = 0;
  // Cornering stiffness dFy/dalpha at zero slip (N/rad), for the linear single-track model.
  virtual double cornering_stiffness(double fz_n) const = 0;
  // Longitudinal slip stiffness dFx/dkappa at zero slip (N per unit slip): with the cornering
  // stiffness it sets the stiffness of the standstill (stick) contact.
  virtual double longitudinal_slip_stiffness(double fz_n) const = 0;
  // The four above at one load; a model overrides it where one evaluation gives all four (the
  // values must equal the single queries').
  virtual TyreLoadResponse load_response(double fz_n) const {
    return {peak_mu_x(fz_n), peak_mu_y(fz_n), cornering_stiffness(fz_n), longitudinal_slip_stiffness(fz_n)};
  }
  virtual double nominal_load_n() const = 0;
};

}  // namespace cabsim::vehicle
