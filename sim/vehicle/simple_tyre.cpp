#include "sim/vehicle/simple_tyre.hpp"

#include <algorithm>
#include <cmath>

namespace cabsim::vehicle {

SimpleTyre::SimpleTyre(const SimpleTyreDef& def) : def_(def) {
  // sin(C atan(B s)) peaks where C atan(B s) = pi/2.
  b_ = std::tan(M_PI / (2.0 * def_.shape)) / def_.slip_at_peak;
}

double SimpleTyre::mu(double fz_n) const {
  const double dfz = (fz_n - def_.nominal_load_n) / def_.nominal_load_n;
  return def_.mu_peak * std::max(0.3, 1.0 - def_.load_sensitivity * dfz);
}

double SimpleTyre::cornering_stiffness(double fz_n) const { return b_ * def_.shape * mu(fz_n) * fz_n; }

TyreOutput SimpleTyre::forces(const TyreInput& in) const {
  TyreOutput out;
  if (in.fz_n <= 0.0) return out;
  // Combined slip as a vector (kappa, tan alpha): the force points against the sliding direction
  // and saturates on its length, so the friction circle holds by construction.
  const double sx = in.slip_ratio;
  const double sy = std::tan(std::clamp(in.slip_angle_rad, -1.45, 1.45));
  const double s = std::hypot(sx, sy);
  if (s < 1e-12) return out;
  const double f = mu(in.fz_n) * in.mu_scale * in.fz_n * std::sin(def_.shape * std::atan(b_ * s));
  out.fx_n = f * sx / s;
  out.fy_n = -f * sy / s;
  // Aligning moment from a pneumatic trail that collapses as the tyre saturates.
  const double trail0 = 0.17 * def_.radius_m;
  const double trail = trail0 * std::max(0.0, 1.0 - s / (2.0 * def_.slip_at_peak));
  out.mz_nm = -out.fy_n * trail;
  return out;
}

}  // namespace cabsim::vehicle
