#include "cab_io/input_calibration.hpp"

#include <algorithm>
#include <cmath>

namespace cabsim::cab {

namespace {

// Removes the dead zone from a magnitude in 0..1 and applies the curve.
double shape(const ChannelCalibration& c, double magnitude) {
  if (magnitude <= c.dead_zone) return 0.0;
  const double live = (magnitude - c.dead_zone) / (1.0 - c.dead_zone);
  return std::pow(std::min(live, 1.0), c.curve);
}

ChannelCalibration read_channel(const ConfigTable& t, bool bipolar, const ChannelCalibration& defaults) {
  const Range raw_range = Range::between(-65535.0, 65535.0);
  ChannelCalibration c;
  c.raw_min = t.real("raw_min", raw_range, defaults.raw_min);
  c.raw_max = t.real("raw_max", raw_range, defaults.raw_max);
  if (c.raw_max <= c.raw_min)
    t.fail("raw_max", "must be greater than raw_min (" + std::to_string(c.raw_min) + "); use invert = true for a reversed pot");
  if (bipolar) {
    c.raw_center = t.real("raw_center", Range::between(c.raw_min, c.raw_max), 0.5 * (c.raw_min + c.raw_max));
    if (c.raw_center <= c.raw_min || c.raw_center >= c.raw_max)
      t.fail("raw_center", "must lie strictly between raw_min and raw_max");
  }
  c.dead_zone = t.real("dead_zone", Range::between(0.0, 0.5), defaults.dead_zone);
  c.curve = t.real("curve", Range::between(0.2, 5.0), defaults.curve);
  c.invert = t.boolean("invert", defaults.invert);
  t.finish();
  return c;
}

}  // namespace

double calibrate_bipolar(const ChannelCalibration& c, double raw) {
  if (!std::isfinite(raw)) return 0.0;
  const double x = raw >= c.raw_center ? (raw - c.raw_center) / (c.raw_max - c.raw_center)
                                       : (raw - c.raw_center) / (c.raw_center - c.raw_min);
  const double signed_x = std::clamp(c.invert ? -x : x, -1.0, 1.0);
  return std::copysign(shape(c, std::abs(signed_x)), signed_x);
}

double calibrate_unipolar(const ChannelCalibration& c, double raw) {
  if (!std::isfinite(raw)) return 0.0;
  double x = std::clamp((raw - c.raw_min) / (c.raw_max - c.raw_min), 0.0, 1.0);
  if (c.invert) x = 1.0 - x;
  return shape(c, x);
}

DriverInput calibrate(const CabInputCalibration& cal, const CabInFrame& raw) {
  DriverInput in;
  in.steer = calibrate_bipolar(cal.steer, raw.steer);
  in.throttle = calibrate_unipolar(cal.throttle, raw.throttle);
  in.brake = calibrate_unipolar(cal.brake, raw.brake);
  in.clutch = calibrate_unipolar(cal.clutch, raw.clutch);
  in.gear = raw.gear;
  in.buttons = raw.buttons;
  return sanitized(in);
}

CabInputCalibration read_cab_input_calibration(const TomlDocument& doc) {
  const ConfigTable root = ConfigTable::root(doc);
  const CabInputCalibration defaults;
  CabInputCalibration cal;
  auto channel = [&](const char* key, bool bipolar, const ChannelCalibration& d) {
    if (auto t = root.table_if(key)) return read_channel(*t, bipolar, d);
    return d;
  };
  cal.steer = channel("steer", true, defaults.steer);
  cal.throttle = channel("throttle", false, defaults.throttle);
  cal.brake = channel("brake", false, defaults.brake);
  cal.clutch = channel("clutch", false, defaults.clutch);
  if (auto s = root.table_if("safe_state")) {
    cal.safe_state.link_timeout_s = s->real("link_timeout_s", Range::between(0.01, 10.0), defaults.safe_state.link_timeout_s);
    cal.safe_state.brake_ramp_s = s->real("brake_ramp_s", Range::between(0.0, 10.0), defaults.safe_state.brake_ramp_s);
    cal.safe_state.throttle_release =
        s->real("throttle_release", Range::between(0.0, 0.5), defaults.safe_state.throttle_release);
    s->finish();
  }
  root.finish();
  return cal;
}

CabInputCalibration load_cab_input_calibration(const std::filesystem::path& path) {
  return read_cab_input_calibration(read_toml_file(path));
}

}  // namespace cabsim::cab
