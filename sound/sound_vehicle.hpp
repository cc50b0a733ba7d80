#pragma once
// Where the sound sources sit on a vehicle, from its definition (content/vehicles/*.toml).
// Header only: it reads the definition's numbers and needs none of the vehicle's code.
#include <algorithm>
#include <string>

#include "sound/sound_settings.hpp"
#include "sim/vehicle/vehicle_def.hpp"

namespace cabsim::sound {

// Wheels in the signal order (axle by axle, left then right), at the wheel centres at rest; the
// engine over the front axle, the exhaust out at the rear right, the body source at the
// windscreen in front of the driver's head, the gear whine at the rearmost axle's differential.
// `wheel_radius_m`: the tyre's unloaded radius where the caller knows it (the vehicle's tyre
// model), else the simple tyre's.
inline SoundVehicle sound_vehicle_from(const vehicle::VehicleDef& def, double wheel_radius_m = 0.0) {
  SoundVehicle v;
  const auto& c = def.chassis;
  v.head = c.driver_head_m;
  v.wheels.clear();
  double front_x = 0.0, rear_x = 0.0, rear_track = 1.6, hub_z = -0.4;
  for (std::size_t i = 0; i < def.axles.size(); ++i) {
    const auto& a = def.axles[i];
    const double z = a.hardpoint_z_m - a.suspension.rest_length_m + 0.5 * a.suspension.travel_m;
    v.wheels.push_back({a.x_m, 0.5 * a.track_m, z});
    v.wheels.push_back({a.x_m, -0.5 * a.track_m, z});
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
  v.wheel_radius_m = wheel_radius_m > 0.0 ? wheel_radius_m : def.tyre.simple.radius_m;
  v.idle_rpm = def.engine.idle_rpm;
  const auto& torque = def.engine.full_load_torque_nm.y;
  if (!torque.empty()) v.full_load_torque_nm = std::max(1.0, *std::max_element(torque.begin(), torque.end()));
  if (def.wheel_count() > 0) v.static_wheel_load_n = c.mass_kg * 9.81 / def.wheel_count();
  return v;
}

}  // namespace cabsim::sound
