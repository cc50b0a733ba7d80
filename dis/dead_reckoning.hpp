#pragma once
// DIS dead reckoning (IEEE 1278.1-2012 Annex E): where an entity is `dt` after the state its PDU
// gave, by the algorithm the PDU names. World algorithms (2..5: FPW RPW RVW FVW) extrapolate the
// ECEF velocity and acceleration; body algorithms (6..9: FPB RPB RVB FVB) hold the velocity and
// acceleration in body axes while the body turns at its angular velocity (the standard's R1, R2
// integrals); the R variants turn the orientation by the angular velocity (body axes), the F
// variants hold it. 1 (static) and 0 (other) hold the state. Pure, so a replay recomputes it.
#include <Eigen/Dense>

namespace cabsim::dis {

struct KinematicState {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();         // ECEF
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();       // ECEF
  Eigen::Vector3d acceleration_mps2 = Eigen::Vector3d::Zero();  // ECEF (world algorithms) or body (body ones)
  Eigen::Vector3d angular_velocity_rad_s = Eigen::Vector3d::Zero();  // body axes
  Eigen::Matrix3d body_to_world = Eigen::Matrix3d::Identity();  // DIS body frame to ECEF
  int algorithm = 4;
};

struct Extrapolated {
  Eigen::Vector3d position_m;
  Eigen::Matrix3d body_to_world;
};

Extrapolated dead_reckon(const KinematicState& s, double dt_s);

}  // namespace cabsim::dis
