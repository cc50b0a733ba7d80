#pragma once
// Where the sound sources sit on a vehicle, from its definition (content/vehicles/*.toml).
// Header only: it reads the definition's numbers and needs none of the vehicle's code.
#include <algorithm>
#include <string>

#include "sim/core/constants.hpp"
#include "sound/sound_settings.hpp"
#include "sim/vehicle/vehicle_def.hpp"
#include "sim/vehicle/wheel_layout.hpp"

namespace cabsim::sound {

// Wheels in the signal order (axle by axle, left then right), at the wheel centres where the
// vehicle places them (vehicle::wheel_layout, at ride height) with their tyre's radius; the
// engine over the front axle, the exhaust out at the rear right, the body source at the
// windscreen in front of the driver's head, the gear whine at the rearmost axle's differential.
inline SoundVehicle sound_vehicle_from(const vehicle::VehicleDef& def, const std::vector<vehicle::WheelPlace>& places) {
  SoundVehicle v;
  const auto& c = def.chassis;
  v.head = c.driver_head_m;
  v.wheels.clear();
  v.wheel_radius_m.clear();
  double front_x = 0.0, rear_x = 0.0, rear_track = 1.6, hub_z = -0.4;
  for (const vehicle::WheelPlace& p : places) {
    v.wheels.push_back({p.centre_m[0], p.centre_m[1], p.centre_m[2]});
    v.wheel_radius_m.push_back(p.radius_m);  // an axle may run on a tyre of its own
  }
  for (std::size_t i = 0; i < def.axles.size() && 2 * i < places.size(); ++i) {
    const auto& a = def.axles[i];
    const double z = places[2 * i].centre_m[2];
    if (i == 0 || a.x_m > front_x) front_x = a.x_m;
    if (i == 0 || a.x_m < rear_x) {
      rear_x = a.x_m;
      rear_track = a.track_m;
      hub_z = z;
    }
  }
  if (def.axles.empty()) front_x = c.body_size_m[0] * 0.35;
  v.engine = {front_x - 0.1, 0.0, c.body_offset_m[2] + 0.1};
  v.exhaust = {std::min(rear_x - 0.5, -0.5 * c.body_size_m[0] + 0.3), -0.5 * rear_track + 0.1, hub_z + 0.1};
  v.body = {c.driver_head_m[0] + 0.6, 0.0, c.driver_head_m[2] + 0.1};
  v.driveline = {rear_x, 0.0, hub_z};
  // The pinion turns with the propshaft: wheel speed through the hub reduction and the final
  // drive (the transfer case sits before the propshaft, so its range does not change this).
  v.shaft_per_wheel = def.transmission.final_drive_ratio * def.transmission.hub_ratio;
  v.idle_rpm = def.engine.idle_rpm;
  const auto& torque = def.engine.full_load_torque_nm.y;
  if (!torque.empty()) v.full_load_torque_nm = std::max(1.0, *std::max_element(torque.begin(), torque.end()));
  if (def.wheel_count() > 0) v.static_wheel_load_n = c.mass_kg * gravity_mps2 / def.wheel_count();
  return v;
}

}  // namespace cabsim::sound
