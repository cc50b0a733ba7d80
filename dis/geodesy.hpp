#pragma once
// Where the session's world is on the Earth, for DIS (IEEE 1278.1): the terrain's geo-reference
// (WGS-84 latitude, longitude and height of the map origin) defines a local tangent plane, x east,
// y north, z up, at that origin; DIS speaks geocentric (ECEF) coordinates, x through 0 deg N 0 deg E,
// z through the north pole. The vehicle's attitude (R = Rz(yaw) Ry(pitch) Rx(roll), body x
// forward, y left, z up) becomes the standard's Euler angles psi, theta, phi of the DIS body frame
// (x forward, y right, z down) relative to ECEF, R = Rz(psi) Ry(theta) Rx(phi).
#include <Eigen/Dense>

namespace cabsim::dis {

// WGS-84 (NIMA TR8350.2): semi-major axis and flattening.
constexpr double kWgs84A = 6378137.0;
constexpr double kWgs84F = 1.0 / 298.257223563;

struct Geodetic {
  double lat_deg = 0.0, lon_deg = 0.0, alt_m = 0.0;  // alt above the ellipsoid
};

Eigen::Vector3d geodetic_to_ecef(const Geodetic& g);
// The inverse (Bowring's method, iterated to millimetres); for tests and plausibility checks.
Geodetic ecef_to_geodetic(const Eigen::Vector3d& ecef);

// Euler angles of the standard: psi (about z), theta (about y), phi (about x), rad.
struct DisEuler {
  double psi = 0.0, theta = 0.0, phi = 0.0;
};
Eigen::Matrix3d rotation_of(const DisEuler& e);    // Rz(psi) Ry(theta) Rx(phi): DIS body to ECEF
DisEuler euler_of(const Eigen::Matrix3d& body_to_ecef);

// The local tangent plane (ENU) at the geo-reference.
class LocalFrame {
public:
  explicit LocalFrame(const Geodetic& origin = {});
  Eigen::Vector3d to_ecef(const Eigen::Vector3d& enu_m) const { return origin_ecef_ + enu_to_ecef_ * enu_m; }
  Eigen::Vector3d to_local(const Eigen::Vector3d& ecef_m) const { return enu_to_ecef_.transpose() * (ecef_m - origin_ecef_); }
  // A vector (velocity, acceleration): rotated only.
  Eigen::Vector3d vector_to_ecef(const Eigen::Vector3d& enu) const { return enu_to_ecef_ * enu; }
  Eigen::Vector3d vector_to_local(const Eigen::Vector3d& ecef) const { return enu_to_ecef_.transpose() * ecef; }
  // The vehicle's attitude (roll, pitch, yaw in the plane) as DIS angles, and back.
  DisEuler attitude_to_dis(double roll_rad, double pitch_rad, double yaw_rad) const;
  Eigen::Vector3d attitude_from_dis(const DisEuler& e) const;  // (roll, pitch, yaw)
  const Eigen::Matrix3d& enu_to_ecef() const { return enu_to_ecef_; }

private:
  Eigen::Vector3d origin_ecef_;
  Eigen::Matrix3d enu_to_ecef_;
};

// The vehicle frame (x forward, y left, z up) and DIS's body frame (x forward, y right, z down)
// differ by a half turn about x: the same matrix both ways.
Eigen::Matrix3d vehicle_to_dis_body();

// Body rates (p, q, r) of the vehicle frame in DIS body axes, and back (the same flip).
Eigen::Vector3d rates_vehicle_to_dis(const Eigen::Vector3d& pqr);

}  // namespace cabsim::dis
