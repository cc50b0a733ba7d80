#pragma once
// Linear filters of the washout, designed as continuous transfer functions (the form in which
// Reid & Nahon and every tuning sheet give them) and discretised by the bilinear (Tustin)
// transform, which keeps a stable filter stable and integrates like the trapezoidal rule.
#include <cmath>

namespace cabsim::motion {

// (b2 s² + b1 s + b0) / (a2 s² + a1 s + a0), run in direct form II transposed.
class Biquad {
public:
  void design(double b2, double b1, double b0, double a2, double a1, double a0, double dt);
  void design_high_pass2(double omega, double zeta, double dt) { design(1, 0, 0, 1, 2 * zeta * omega, omega * omega, dt); }
  void design_low_pass2(double omega, double zeta, double dt) { design(0, 0, omega * omega, 1, 2 * zeta * omega, omega * omega, dt); }
  void design_high_pass1(double omega, double dt) { design(0, 1, 0, 0, 1, omega, dt); }
  void design_integrator(double dt) { design(0, 0, 1, 0, 1, 0, dt); }  // 1/s, the trapezoidal rule

  double step(double x) {
    const double y = n0_ * x + s1_;
    s1_ = n1_ * x - d1_ * y + s2_;
    s2_ = n2_ * x - d2_ * y;
    return y;
  }
  void reset() { s1_ = s2_ = 0.0; }

private:
  double n0_ = 1, n1_ = 0, n2_ = 0, d1_ = 0, d2_ = 0;
  double s1_ = 0, s2_ = 0;
};

// L·tanh(x / L): linear for small cues, bends smoothly onto ±L (no corner a driver would feel).
inline double smooth_limit(double x, double limit) { return limit * std::tanh(x / limit); }

}  // namespace cabsim::motion
