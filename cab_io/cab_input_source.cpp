#include "cab_io/cab_input_source.hpp"

#include <algorithm>

namespace cabsim::cab {

DriverInput SafeStateFilter::apply(const DriverInput& driver, bool link_ok, double time_s) {
  const double dt = last_time_s_ ? std::max(0.0, time_s - *last_time_s_) : 0.0;
  last_time_s_ = time_s;

  if (!active_ && !link_ok) {
    active_ = true;
    ramp_brake_ = driver.brake;  // ramp on from where the foot was, never a sudden release
  }
  if (active_ && link_ok && driver.throttle <= def_.throttle_release) active_ = false;
  if (!active_) return driver;

  ramp_brake_ = std::min(1.0, ramp_brake_ + (def_.brake_ramp_s > 0.0 ? dt / def_.brake_ramp_s : 1.0));
  DriverInput safe = driver;
  safe.throttle = 0.0;
  safe.brake = std::max(ramp_brake_, link_ok ? driver.brake : 0.0);
  return safe;
}

CabInputSource::CabInputSource(CabLink& link, CabInputCalibration calibration)
    : link_(link), calibration_(calibration), filter_(calibration.safe_state), snapshot_(&link.latest()) {
  calibrated_ = calibrate(calibration_, CabInFrame{});
}

DriverInput CabInputSource::sample(double time_s) {
  snapshot_ = &link_.latest();
  if (snapshot_->has_frame) calibrated_ = calibrate(calibration_, snapshot_->frame);
  return filter_.apply(calibrated_, snapshot_->link_ok, time_s);
}

}  // namespace cabsim::cab
