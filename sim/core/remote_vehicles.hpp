#pragma once
// The vehicles in a session's world that the session does not simulate itself (the classroom's
// other cabs; traffic later): each one's signal prefix and vehicle kind, in the order they
// appeared. Their owner (the classroom's peer table) declares the signals under the prefix:
//   PREFIX/x, y, z (m, world), PREFIX/roll, pitch, yaw (rad, R = Rz Ry Rx), PREFIX/stale (bool),
//   PREFIX/in_world (bool: in this session's world now), PREFIX/length_m,
//   PREFIX/wheel/N/steer (rad), spin (rad/s), travel (m) for N below `wheels`,
//   PREFIX/engine_rpm, PREFIX/throttle (0..1), PREFIX/lamp/brake, indicator_left, indicator_right.
// Readers (the render, the sound) look here for what to draw or hear; entries are only appended,
// on the simulation thread, so a reader there that remembers how many it has seen picks up the
// new ones. A vehicle that leaves the world keeps its entry; PREFIX/in_world says it is gone
// (PREFIX/stale: no news for a second, held where it was).
#include <cstddef>
#include <string>
#include <vector>

namespace cabsim {

struct RemoteVehicle {
  std::string signal_prefix;  // "peer/cab2"
  std::string vehicle_kind;   // a vehicle file's name without .toml ("truck_6x6"), or "" if unknown here
  std::size_t wheels = 0;
  bool known_kind = false;    // content/vehicles/<kind>.toml exists in this installation
};

class RemoteVehicles {
public:
  void add(RemoteVehicle v) { vehicles_.push_back(std::move(v)); }
  std::size_t size() const { return vehicles_.size(); }
  const RemoteVehicle& operator[](std::size_t i) const { return vehicles_[i]; }
  const std::vector<RemoteVehicle>& all() const { return vehicles_; }

private:
  std::vector<RemoteVehicle> vehicles_;
};

}  // namespace cabsim
