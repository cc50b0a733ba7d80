#pragma once
// The raycast vehicle: a Bullet rigid body for the chassis and, for each wheel, a ray to the
// terrain query, a spring-damper, a tyre and a spinning wheel. It is a btActionInterface (Bullet
// calls updateAction inside each step, with the state at the start of the tick) and a game actor
// (advance() runs after the physics actor's step and publishes the new state to the signals).
//
// Hot per-wheel state is in WheelState (touched every tick); the definition (cold, read-only
// while running) is VehicleDef. Wheel N: 0 front left, 1 front right, 2 next axle left ...
#include <memory>
#include <utility>
#include <vector>

#include <BulletDynamics/Dynamics/btActionInterface.h>
#include <LinearMath/btVector3.h>

#include "sim/core/driver_input.hpp"
#include "sim/core/game_manager.hpp"
#include "sim/terrain/soil.hpp"
#include "sim/terrain/terrain.hpp"
#include "sim/terrain/deformation.hpp"
#include "sim/vehicle/flasher.hpp"
#include "sim/vehicle/powertrain.hpp"
#include "sim/vehicle/tyre.hpp"
#include "sim/vehicle/vehicle_def.hpp"
#include "sim/vehicle/axle_tyres.hpp"
#include "sim/vehicle/wheel_layout.hpp"

class btRigidBody;
class btCompoundShape;
class btBoxShape;
class btDefaultMotionState;
class btDynamicsWorld;

namespace cabsim::vehicle {

class PhysicsWorld;

struct StartPose {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;  // about z from east (world x)
  double speed_mps = 0.0;
  // Attitude at the start (R = Rz(yaw) Ry(pitch) Rx(roll)): a vehicle parked on a slope starts
  // lying on it instead of dropping onto it.
  double pitch_rad = 0.0;
  double roll_rad = 0.0;
};

struct WheelState {
  double omega = 0.0;              // rad/s, positive rolling forward
  double deflection_x_m = 0.0;     // longitudinal tyre deflection (relaxation state)
  double deflection_y_m = 0.0;     // lateral
  double compression_m = 0.0;
  double fz_n = 0.0;
  double fx_n = 0.0, fy_n = 0.0, mz_nm = 0.0;
  double slip_ratio = 0.0, slip_angle_rad = 0.0;
  double steer_rad = 0.0;
  double sinkage_m = 0.0;             // bottom of the tyre below the undisturbed soil surface
  double soil_traction_limit_n = 0.0;  // Mohr-Coulomb shear limit of the soil under it (0: none)
  terrain::RutSchedule rut;            // when this wheel next presses the rut layer
  int surface = 0;
  bool contact = false;
  bool abs_releasing = false;
  bool abs_dumping = false;        // released fully: the wheel is deep in slip and must spin up
};

class Vehicle final : public GameActor, public btActionInterface {
public:
  Vehicle(const VehicleDef& def, PhysicsWorld& physics, SignalTable& signals, const StartPose& start);
  ~Vehicle() override;

  // The one way the driver's input reaches the vehicle (the session before each sampled tick,
  // after its safe state; the maneuver rig; the C API); it is published as input/*.
  void set_input(const DriverInput& in) { input_ = sanitized(in); }
  // Swaps in new numbers (a reloaded file) at a tick boundary, keeping the motion state. The
  // wheel count must stay the same: a different topology needs a new session.
  void apply_def(const VehicleDef& def);

  // btActionInterface: tyre, suspension and driveline forces for one tick.
  void updateAction(btCollisionWorld* world, btScalar dt) override;
  void debugDraw(btIDebugDraw*) override {}
  // GameActor: after the physics step.
  void advance(const TickContext& ctx) override;

  bool failed() const { return failed_; }
  const std::string& failure() const { return failure_; }
  const VehicleDef& def() const { return def_; }
  const std::vector<WheelState>& wheels() const { return wheels_; }
  // Wheel i's tyre is tyres().of_wheel(i) (an axle may run on its own tyre).
  const AxleTyres& tyres() const { return *tyres_; }
  // Where the wheels are and how big: what the physics uses, for the drawing and the sound.
  const std::vector<WheelPlace>& layout() const { return layout_; }
  const Powertrain& powertrain() const { return powertrain_; }
  double speed_mps() const;          // forward speed
  btRigidBody& chassis() { return *body_; }

private:
  struct Signals;
  void build_body(const StartPose& start);
  // One wheel's model for one tick, in named steps (wheel_model.cpp).
  struct WheelTick;
  struct ContactGrip;
  void wheel_forces(int i, double dt, double drive_torque, const btVector3& up);
  void steer(WheelTick& t);
  bool suspension(WheelTick& t);
  void contact_frame(WheelTick& t);
  void tyre(WheelTick& t);
  void relax_deflection(WheelTick& t);
  ContactGrip grip(const WheelTick& t) const;
  std::pair<double, double> standstill_stick(const WheelTick& t, const ContactGrip& g);
  void apply_wheel_impulse(const WheelTick& t);
  double rolling_resistance(const WheelTick& t);
  double soil_and_rut(const WheelTick& t);
  void integrate_wheel(int i, double dt, double drive_torque, double brake_torque);
  double brake_torque(int i) const;
  double wheel_inertia(int i) const;
  void publish(const TickContext& ctx);
  void sum_contact_impulse(double dt_s);
  void fail(const std::string& why);
  bool body_state_sane() const;

  VehicleDef def_;
  PhysicsWorld& physics_;
  terrain::Terrain& terrain_;
  std::unique_ptr<AxleTyres> tyres_;
  std::vector<WheelPlace> layout_;
  Powertrain powertrain_;
  Driveline driveline_;                     // the differential tree
  std::vector<DrivenWheel> driven_state_;   // its driven wheels at the start of the tick
  std::vector<double> drive_torque_;        // per driven wheel (driveline order), then per wheel
  std::vector<double> wheel_drive_nm_;
  std::vector<WheelState> wheels_;
  DriverInput input_;

  std::unique_ptr<btCompoundShape> shape_;
  std::unique_ptr<btBoxShape> box_;
  std::unique_ptr<btDefaultMotionState> motion_;
  std::unique_ptr<btRigidBody> body_;

  btVector3 velocity_before_{0, 0, 0};
  btVector3 angular_before_{0, 0, 0};
  btVector3 pending_impulse_{0, 0, 0};         // all wheels' impulses of this tick, about the CG
  btVector3 pending_torque_impulse_{0, 0, 0};
  double accel_world_[3] = {0, 0, 0};
  double angular_accel_body_[3] = {0, 0, 0};
  std::vector<double> static_axle_load_n_;  // for the load-sensing rear brakes
  std::vector<double> impulse_window_;
  std::size_t impulse_slot_ = 0;
  bool failed_ = false;
  std::string failure_;
  std::unique_ptr<Signals> sig_;
  IndicatorFlasher flasher_;
  SignalTable* signals_ = nullptr;
};

}  // namespace cabsim::vehicle
