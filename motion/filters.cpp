#include "motion/filters.hpp"

namespace cabsim::motion {

void Biquad::design(double b2, double b1, double b0, double a2, double a1, double a0, double dt) {
  const double k = 2.0 / dt;  // s = K (1 − z⁻¹) / (1 + z⁻¹)
  if (a2 == 0.0 && b2 == 0.0) {
    // First order: multiply through by (1 + z⁻¹) only, so no pole sits on z = −1.
    const double m0 = a1 * k + a0;
    n0_ = (b1 * k + b0) / m0;
    n1_ = (b0 - b1 * k) / m0;
    d1_ = (a0 - a1 * k) / m0;
    n2_ = d2_ = 0.0;
    return;
  }
  const double k2 = k * k;
  const double m0 = a2 * k2 + a1 * k + a0;
  n0_ = (b2 * k2 + b1 * k + b0) / m0;
  n1_ = (2.0 * b0 - 2.0 * b2 * k2) / m0;
  n2_ = (b2 * k2 - b1 * k + b0) / m0;
  d1_ = (2.0 * a0 - 2.0 * a2 * k2) / m0;
  d2_ = (a2 * k2 - a1 * k + a0) / m0;
}

}  // namespace cabsim::motion
