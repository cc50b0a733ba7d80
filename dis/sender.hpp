#pragma once
// What the own cab sends, and when (IEEE 1278.1-2012 4.5.2.1.4 / SISO-REF-010 defaults): an
// Entity State PDU when the dead-reckoned position (by the algorithm of the last PDU sent) is
// more than the position threshold from the true one, or its orientation more than the
// orientation threshold, and at least every heartbeat. Pure: the session part feeds it.
#include <optional>

#include "dis/dead_reckoning.hpp"
#include "dis/geodesy.hpp"
#include "dis/pdu.hpp"

namespace cabsim::dis {

struct SendThresholds {
  double position_m = 1.0;
  double orientation_deg = 3.0;
  double heartbeat_s = 5.0;
};

// The own vehicle in the session's world (x east, y north, z up; the vehicle frame x forward,
// y left, z up), as its signals give it.
struct OwnVehicle {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d rates_rad_s = Eigen::Vector3d::Zero();  // p, q, r in the vehicle frame
  double roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0;
};

// The vehicle's state in DIS's terms (ECEF, DIS body axes), for DRM(R,V,W) = 4.
KinematicState to_dis(const LocalFrame& frame, const OwnVehicle& v);
// Into a PDU's fields (location, velocity, orientation, DR parameters), and out of one.
void fill_kinematics(const KinematicState& s, EntityStatePdu& pdu);
KinematicState kinematics_of(const EntityStatePdu& pdu);

// The angle between two orientations (rad).
double orientation_difference_rad(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

class SendPolicy {
public:
  explicit SendPolicy(const SendThresholds& t = {}) : thresholds_(t) {}
  // Whether `truth` at `t_s` must go out now: nothing sent yet, the heartbeat is due, or the
  // receivers' dead reckoning of the last PDU sent is off by more than a threshold.
  bool due(const KinematicState& truth, double t_s) const;
  void sent(const KinematicState& s, double t_s) {
    last_ = s;
    last_t_s_ = t_s;
  }

private:
  SendThresholds thresholds_;
  std::optional<KinematicState> last_;
  double last_t_s_ = 0.0;
};

}  // namespace cabsim::dis
