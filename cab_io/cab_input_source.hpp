#pragma once
// The cab as the session's InputSource: the latest $CABIN frame, calibrated, through CONTRACT's
// safe state.
#include <optional>

#include "cab_io/cab_link.hpp"
#include "cab_io/input_calibration.hpp"
#include "sim/core/input_source.hpp"

namespace cabsim::cab {

// The safe state on its own, so its rules are checked without a link:
// - entered while the link is not ok (also at start, before the first valid line);
// - throttle 0 and the brake ramped from where the driver had it to full over brake_ramp_s
//   (simulation time, so the same inputs give the same ramp); the driver may brake harder;
// - left only once the link is ok AND the driver's throttle is at or below throttle_release,
//   so the vehicle never lurches off when the link comes back with the pedal down.
class SafeStateFilter {
public:
  explicit SafeStateFilter(SafeStateDef def = {}) : def_(def) {}
  // `driver` is the latest calibrated input (stale while the link is down).
  DriverInput apply(const DriverInput& driver, bool link_ok, double time_s);
  bool active() const { return active_; }

private:
  SafeStateDef def_;
  bool active_ = true;
  double ramp_brake_ = 0.0;
  std::optional<double> last_time_s_;
};

class CabInputSource : public InputSource {
public:
  CabInputSource(CabLink& link, CabInputCalibration calibration);

  DriverInput sample(double time_s) override;
  // False while in the safe state: the link is down, or back but the throttle not yet released.
  bool link_ok() const override { return !filter_.active(); }
  bool sampled_every_tick() const override { return true; }

  const CabLinkSnapshot& last_snapshot() const { return *snapshot_; }
  const DriverInput& last_calibrated() const { return calibrated_; }

private:
  CabLink& link_;
  CabInputCalibration calibration_;
  SafeStateFilter filter_;
  const CabLinkSnapshot* snapshot_;
  DriverInput calibrated_;
};

}  // namespace cabsim::cab
