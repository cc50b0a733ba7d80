#pragma once
// The differentials between the gearbox's output and the driven wheels: a binary tree whose
// leaves are wheels and whose nodes are differentials (axle: left/right; inter-axle: between
// groups of driven axles). Speeds and torques are counted at the wheels (the transfer case,
// final drive and hub reductions are common to all wheels and live in the powertrain), so an
// open 50/50 differential's input speed is the mean of its two sides.
//
// Each wheel keeps its own spin state and is integrated by the vehicle, one wheel at a time.
// A lock or a limited-slip differential is a friction coupling between its two sides: the torque
// that would bring the two sides to one speed within this tick (from their effective inertias
// and the tyre torques they felt last tick), clamped to the coupling's capacity (infinite for a
// locked differential). Rejected: a stiff torsional spring between the sides, which needs a tick
// far below 1 ms to stay stable with a light wheel, and a joint solve of all wheels with their
// tyres, which would take the wheel integration out of the per-wheel tyre code.
#include <vector>

#include "sim/vehicle/vehicle_def.hpp"

namespace cabsim::vehicle {

// One wheel's state as the driveline sees it at the start of a tick.
struct DrivenWheel {
  double omega = 0.0;           // rad/s
  double inertia_kgm2 = 1.0;    // spinning about its axle, with its share of the driveline
  double road_torque_nm = 0.0;  // torque the tyre put on the wheel last tick (-Fx R)
};

// What the tree presents to the gearbox, at the wheels: its input speed, the inertia a torque
// there accelerates, and the acceleration it would have with no input torque.
struct DrivelineLoad {
  double omega = 0.0;
  double inertia_kgm2 = 1.0;
  double free_accel = 0.0;
};

class Driveline {
public:
  explicit Driveline(const VehicleDef& def);
  // Wheel indices of the driven wheels, in the order DrivenWheel vectors use.
  const std::vector<int>& driven_wheels() const { return wheel_of_leaf_; }
  // Bottom-up: the load the gearbox output drives this tick.
  DrivelineLoad load(const std::vector<DrivenWheel>& wheels);
  // Top-down: splits input_torque_nm (the sum at the wheels) over the driven wheels; locks
  // engages every lockable differential. Writes one torque per driven wheel.
  void distribute(double input_torque_nm, bool locks, double dt_s, std::vector<double>& wheel_torque_nm);
  // Whether every differential ran locked (no slip between its sides) in the last tick.
  bool all_locked() const;
  int differential_count() const { return static_cast<int>(nodes_.size()); }

private:
  struct Ref {
    bool leaf = true;
    int index = 0;  // leaf: position in driven_wheels(); node: index in nodes_
  };
  struct Node {
    Ref a, b;               // a: left wheel or front side
    double fraction = 0.5;  // of the input torque that an open differential gives to a
    DifferentialDef def;
    bool locked = false;    // ran without slip last tick (limited-slip) or is locked
    DrivelineLoad load_a, load_b, load;
  };
  Ref build_group(const VehicleDef& def, const std::vector<int>& axles, bool centre);
  Ref build_axle(const VehicleDef& def, int axle);
  DrivelineLoad load_of(const Ref& r, const std::vector<DrivenWheel>& wheels);
  void split(const Ref& r, double torque, bool locks, double dt, std::vector<double>& out);

  std::vector<Node> nodes_;
  std::vector<int> wheel_of_leaf_;
  Ref root_;
  std::vector<DrivelineLoad> leaf_load_;
};

// The locking torque a differential can carry (the difference of its two output torques it can
// sustain) at this input torque; infinite when it is locked.
double locking_torque_capacity_nm(const DifferentialDef& def, bool lock_engaged, double input_torque_nm);

}  // namespace cabsim::vehicle
