#include "dis/geodesy.hpp"

#include <algorithm>
#include <cmath>

namespace cabsim::dis {

namespace {
constexpr double kPi = 3.14159265358979323846;
double rad(double deg) { return deg * kPi / 180.0; }
double deg(double r) { return r * 180.0 / kPi; }
constexpr double kE2 = kWgs84F * (2.0 - kWgs84F);  // first eccentricity squared
constexpr double kB = kWgs84A * (1.0 - kWgs84F);   // semi-minor axis

Eigen::Matrix3d rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }
Eigen::Matrix3d ry(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); }
Eigen::Matrix3d rx(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(); }
}  // namespace

Eigen::Vector3d geodetic_to_ecef(const Geodetic& g) {
  const double lat = rad(g.lat_deg), lon = rad(g.lon_deg);
  const double n = kWgs84A / std::sqrt(1.0 - kE2 * std::sin(lat) * std::sin(lat));  // prime vertical radius
  return {(n + g.alt_m) * std::cos(lat) * std::cos(lon), (n + g.alt_m) * std::cos(lat) * std::sin(lon),
          (n * (1.0 - kE2) + g.alt_m) * std::sin(lat)};
}

Geodetic ecef_to_geodetic(const Eigen::Vector3d& p) {
  const double lon = std::atan2(p.y(), p.x());
  const double r = std::hypot(p.x(), p.y());
  const double ep2 = (kWgs84A * kWgs84A - kB * kB) / (kB * kB);
  // Bowring's first estimate, then Newton-free fixed point on the latitude (converges in a few).
  double beta = std::atan2(kWgs84A * p.z(), kB * r);
  double lat = std::atan2(p.z() + ep2 * kB * std::pow(std::sin(beta), 3), r - kE2 * kWgs84A * std::pow(std::cos(beta), 3));
  for (int k = 0; k < 5; ++k) {
    beta = std::atan2((1.0 - kWgs84F) * std::sin(lat), std::cos(lat));
    lat = std::atan2(p.z() + ep2 * kB * std::pow(std::sin(beta), 3), r - kE2 * kWgs84A * std::pow(std::cos(beta), 3));
  }
  const double n = kWgs84A / std::sqrt(1.0 - kE2 * std::sin(lat) * std::sin(lat));
  // Height: from the horizontal distance away from the poles, from z near them.
  const double alt = std::abs(std::cos(lat)) > 1e-3 ? r / std::cos(lat) - n : p.z() / std::sin(lat) - n * (1.0 - kE2);
  return {deg(lat), deg(lon), alt};
}

Eigen::Matrix3d rotation_of(const DisEuler& e) { return rz(e.psi) * ry(e.theta) * rx(e.phi); }

DisEuler euler_of(const Eigen::Matrix3d& m) {
  DisEuler e;
  e.theta = std::asin(std::clamp(-m(2, 0), -1.0, 1.0));
  e.psi = std::atan2(m(1, 0), m(0, 0));
  e.phi = std::atan2(m(2, 1), m(2, 2));
  return e;
}

LocalFrame::LocalFrame(const Geodetic& origin) : origin_ecef_(geodetic_to_ecef(origin)) {
  const double lat = rad(origin.lat_deg), lon = rad(origin.lon_deg);
  // Columns: east, north, up at the origin, in ECEF.
  enu_to_ecef_.col(0) = Eigen::Vector3d(-std::sin(lon), std::cos(lon), 0.0);
  enu_to_ecef_.col(1) = Eigen::Vector3d(-std::sin(lat) * std::cos(lon), -std::sin(lat) * std::sin(lon), std::cos(lat));
  enu_to_ecef_.col(2) = Eigen::Vector3d(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
}

Eigen::Matrix3d vehicle_to_dis_body() { return Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal(); }

Eigen::Vector3d rates_vehicle_to_dis(const Eigen::Vector3d& pqr) { return vehicle_to_dis_body() * pqr; }

DisEuler LocalFrame::attitude_to_dis(double roll_rad, double pitch_rad, double yaw_rad) const {
  const Eigen::Matrix3d vehicle_to_enu = rz(yaw_rad) * ry(pitch_rad) * rx(roll_rad);
  return euler_of(enu_to_ecef_ * vehicle_to_enu * vehicle_to_dis_body());
}

Eigen::Vector3d LocalFrame::attitude_from_dis(const DisEuler& e) const {
  const Eigen::Matrix3d m = enu_to_ecef_.transpose() * rotation_of(e) * vehicle_to_dis_body();
  return {std::atan2(m(2, 1), m(2, 2)), std::asin(std::clamp(-m(2, 0), -1.0, 1.0)), std::atan2(m(1, 0), m(0, 0))};
}

}  // namespace cabsim::dis
