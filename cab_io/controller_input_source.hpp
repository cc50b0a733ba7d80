#pragma once
// The desk's controller and keyboard as the session's InputSource: the latest raw SDL state,
// mapped through calibration/controllers.toml, then through the same safe state as the cab link
// (SafeStateFilter): a controller that is unplugged is a lost link — throttle 0, brake ramped on
// — and driving resumes only once it is back and its throttle released.
#include <optional>
#include <vector>

#include "cab_io/cab_input_source.hpp"
#include "cab_io/controller_link.hpp"
#include "cab_io/controller_mapping.hpp"
#include "sim/core/input_source.hpp"

namespace cabsim::cab {

// Raw state to DriverInput. Stateful: toggles and sequential gear changes happen on a press (an
// edge between two samples), the keyboard's analogue controls ramp over simulation time, so the
// same snapshots at the same times give the same inputs.
class ControllerMapper {
public:
  explicit ControllerMapper(ControllerMapping mapping);
  DriverInput map(const ControllerSnapshot& s, double time_s);
  // Whether the sources the mapping needs are there: the device (when it maps one) and the
  // keyboard (when it maps only that).
  bool sources_ok(const ControllerSnapshot& s) const;
  const ControllerMapping& mapping() const { return mapping_; }

private:
  struct Analogue {
    double steer = 0.0, throttle = 0.0, brake = 0.0, clutch = 0.0;
  };
  bool held(const ButtonBinding& b, const ControllerSnapshot& s) const;
  Analogue device_axes(const ControllerSnapshot& s) const;
  Analogue keyboard_axes(const ControllerSnapshot& s, double dt_s);
  std::uint16_t buttons_and_gear(const ControllerSnapshot& s);

  ControllerMapping mapping_;
  std::vector<bool> was_held_;       // per binding, at the previous sample
  std::uint16_t toggled_ = 0;        // CabButton bits flipped on by toggle bindings
  bool ignition_bound_ = false;
  int gear_;
  Analogue device_;                  // the last value read while the device was there
  Analogue keyboard_;
  std::optional<double> last_time_s_;
};

class ControllerInputSource : public InputSource {
public:
  ControllerInputSource(ControllerLink& link, ControllerMapping mapping);

  DriverInput sample(double time_s) override;
  // False while in the safe state: device (or keyboard window) gone, or back with the throttle down.
  bool link_ok() const override { return !filter_.active(); }
  bool sampled_every_tick() const override { return true; }

  const ControllerSnapshot& last_snapshot() const { return *snapshot_; }
  const DriverInput& last_mapped() const { return mapped_; }

private:
  ControllerLink& link_;
  ControllerMapper mapper_;
  SafeStateFilter filter_;
  const ControllerSnapshot* snapshot_;
  DriverInput mapped_;
};

}  // namespace cabsim::cab
