#pragma once
// One operating point of a tyre for the tyre tests: load, slips, speed, friction scale, camber.
#include "sim/vehicle/tyre.hpp"

namespace cabsim::test {

inline vehicle::TyreInput at(double fz, double kappa, double alpha, double vx = 16.0, double mu = 1.0, double gamma = 0.0) {
  vehicle::TyreInput in;
  in.fz_n = fz;
  in.slip_ratio = kappa;
  in.slip_angle_rad = alpha;
  in.camber_rad = gamma;
  in.vx_mps = vx;
  in.mu_scale = mu;
  return in;
}

}  // namespace cabsim::test
