#pragma once
// A simple but physical tyre: one saturation curve over the combined slip, shaped like the Magic
// Formula's sine-arctangent, peaking at mu*Fz with load-sensitive mu. Used where no .tir file is
// given; the Magic Formula tyre (magic_formula.hpp) is the full model.
#include "sim/vehicle/tyre.hpp"
#include "sim/vehicle/vehicle_def.hpp"

namespace cabsim::vehicle {

class SimpleTyre final : public TyreModel {
public:
  explicit SimpleTyre(const SimpleTyreDef& def);
  TyreOutput forces(const TyreInput& in) const override;
  double unloaded_radius_m() const override { return def_.radius_m; }
  double width_m() const override { return def_.width_m; }
  double rim_radius_m() const override { return 0.0; }
  double vertical_stiffness_n_per_m() const override { return def_.vertical_stiffness_n_per_m; }
  double longitudinal_relaxation_m(double) const override { return def_.relaxation_m; }
  double lateral_relaxation_m(double) const override { return def_.relaxation_m; }
  double peak_mu_x(double fz_n) const override { return mu(fz_n); }
  double peak_mu_y(double fz_n) const override { return mu(fz_n); }
  double cornering_stiffness(double fz_n) const override;
  // The one saturation curve serves both directions.
  double longitudinal_slip_stiffness(double fz_n) const override { return cornering_stiffness(fz_n); }
  double nominal_load_n() const override { return def_.nominal_load_n; }

private:
  double mu(double fz_n) const;
  SimpleTyreDef def_;
  double b_;  // stiffness factor placing the peak at slip_at_peak
};

}  // namespace cabsim::vehicle
