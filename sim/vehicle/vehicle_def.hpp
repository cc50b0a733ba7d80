#pragma once
// A vehicle as data: the template (topology: axles, wheels, driveline) is the code in
// vehicle.cpp; these structs carry the numbers, read from one TOML file per vehicle
// (content/vehicles/*.toml). Every field has the unit in its name where it could be misread.
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sim/core/config.hpp"

namespace cabsim::vehicle {

struct Table1D {
  std::vector<double> x;
  std::vector<double> y;
  double operator()(double at) const;  // linear interpolation, clamped at the ends
};

struct SuspensionDef {
  double spring_n_per_m = 60000.0;
  double damper_bump_n_s_per_m = 4000.0;
  double damper_rebound_n_s_per_m = 6000.0;
  double rest_length_m = 0.45;       // hard point to wheel centre at zero spring force
  double travel_m = 0.25;            // compression at which the bump stop engages
  double bump_stop_n_per_m = 400000.0;
  double anti_roll_n_per_m = 0.0;    // force per metre of left/right compression difference
};

// A differential (axle: left/right; inter-axle: between groups of driven axles). Open splits the
// torque in a fixed ratio whatever the speeds; locked holds both sides at one speed; limited-slip
// lets the slower side take more torque, up to a locking torque (the difference of the two output
// torques it can sustain) of preload + locking_coefficient x |input torque|. A Torsen-type
// differential is given by its torque bias ratio TBR (slow/fast side torque), which is the locking
// coefficient (TBR - 1) / (TBR + 1) without preload.
struct DifferentialDef {
  enum class Kind { open, locked, limited_slip };
  Kind kind = Kind::open;
  bool lockable = false;              // the cab's differential-lock switch locks it
  double preload_nm = 0.0;            // limited-slip only, at this differential
  double locking_coefficient = 0.0;   // limited-slip only, 0..1
  // Inter-axle only: share of the input torque to the front side. 0 (the default) splits it in
  // proportion to the number of axles on each side, so that every driven axle gets the same.
  double front_torque_fraction = 0.0;
};

struct SimpleTyreDef {
  double radius_m = 0.45;
  double width_m = 0.3;
  double mu_peak = 1.0;              // on the reference road
  double slip_at_peak = 0.12;        // combined slip where force peaks
  double shape = 1.6;                // Magic-Formula-like C of the saturation curve
  double load_sensitivity = 0.1;     // mu falls by this fraction per nominal load of extra load
  double nominal_load_n = 6000.0;
  double vertical_stiffness_n_per_m = 400000.0;
  double relaxation_m = 0.35;
};

struct TyreDef {
  std::filesystem::path tir_file;    // a TeimOrbit file (Magic Formula), or empty for the simple tyre
  SimpleTyreDef simple;
  double wheel_inertia_kgm2 = 2.0;   // wheel, tyre and hub
};

struct AxleDef {
  double x_m = 0.0;                  // longitudinal position of the axle from the CG, forward +
  double track_m = 1.6;
  double hardpoint_z_m = 0.0;        // suspension hard point height relative to the CG
  double max_steer_deg = 0.0;        // road-wheel angle at full steering input (negative: counter-steer)
  bool driven = false;
  DifferentialDef differential;      // between this axle's wheels (driven axles only)
  double brake_torque_nm = 3000.0;   // per wheel at full pedal
  bool handbrake = false;
  SuspensionDef suspension;
  std::optional<TyreDef> tyre;       // [axle.tyre]: this axle's own tyre; absent: the vehicle's [tyre]
};

struct EngineDef {
  double idle_rpm = 750.0;
  double max_rpm = 3600.0;
  double stall_rpm = 350.0;
  double inertia_kgm2 = 0.6;
  Table1D full_load_torque_nm;       // over rpm
  Table1D drag_torque_nm;            // over rpm, negative (engine braking at closed throttle)
  double starter_torque_nm = 120.0;
  double firing_rpm = 420.0;         // the engine catches (runs on its own) above this speed
};

struct TransmissionDef {
  std::string kind = "automatic";    // "automatic" (torque converter) or "manual" (clutch)
  std::vector<double> forward_ratios = {3.06, 1.63, 1.0, 0.7};
  double reverse_ratio = -2.29;
  double final_drive_ratio = 3.08;
  double transfer_high_ratio = 1.0;
  double transfer_low_ratio = 2.72;
  double hub_ratio = 1.92;
  double efficiency = 0.92;
  double driveline_inertia_kgm2 = 0.3;   // at the gearbox output
  double upshift_rpm_light = 1600.0;     // turbine speed for an upshift at light throttle
  double upshift_rpm_full = 3000.0;      // ... at full throttle
  double downshift_rpm_light = 900.0;
  double downshift_rpm_full = 1700.0;
  double shift_time_s = 0.5;
  Table1D converter_capacity;            // K factor, rad/s / sqrt(N m), over speed ratio
  Table1D converter_torque_ratio;        // over speed ratio
  double clutch_max_torque_nm = 1200.0;  // manual only: torque capacity with the pedal up
  bool manual() const { return kind == "manual"; }
};

// How the driven axles are coupled. With two or more driven axles a centre differential splits
// the transfer case's output between the front `centre_front_axles` driven axles and the rest; a
// group of two or more axles on one side is split again by an inter-axle differential (a tandem's
// through-drive), the first axle of the group against the rest.
struct DrivelineDef {
  DifferentialDef centre;
  int centre_front_axles = 1;
  DifferentialDef inter_axle;
};

struct ChassisDef {
  double mass_kg = 2500.0;
  std::array<double, 3> inertia_kgm2 = {1400.0, 4200.0, 4600.0};  // about x, y, z at the CG
  std::array<double, 3> body_size_m = {4.6, 2.1, 1.2};             // collision box
  std::array<double, 3> body_offset_m = {0.0, 0.0, 0.4};           // box centre from the CG
  std::array<double, 3> driver_head_m = {0.3, 0.45, 0.75};         // from the CG, vehicle frame
  double drag_area_m2 = 3.2;                                       // Cd times frontal area
  double cg_height_m = 0.9;                                        // above ground at ride height (start pose)
};

struct SteeringDef {
  double steering_wheel_max_deg = 540.0;  // lock to centre
  double ackermann_x_m = 0.0;             // x of the line the turn centre lies on
  double steering_column_ratio = 20.0;    // steering-wheel angle / road-wheel angle, for the feel torque
};

struct BrakeDef {
  bool abs = true;
  double abs_slip_threshold = 0.15;
  double abs_min_fraction = 0.2;        // of the demanded torque while releasing
  double handbrake_torque_nm = 4000.0;  // per handbrake wheel
  // Load-sensing valve: the brakes of axles behind the CG get pedal torque scaled by the axle's
  // load over its static load (no more than 1, no less than load_sensing_min_fraction), so that
  // the unloaded rear axles do not lock first under hard braking.
  bool load_sensing = false;
  double load_sensing_min_fraction = 0.3;
};

struct VehicleDef {
  std::string name;
  std::string title;
  ChassisDef chassis;
  std::vector<AxleDef> axles;
  TyreDef tyre;
  EngineDef engine;
  TransmissionDef transmission;
  DrivelineDef driveline;
  SteeringDef steering;
  BrakeDef brakes;

  int wheel_count() const { return static_cast<int>(axles.size()) * 2; }
  // The tyre axle `a` runs on: its own [axle.tyre], else the vehicle's [tyre].
  const TyreDef& axle_tyre(std::size_t a) const { return axles[a].tyre ? *axles[a].tyre : tyre; }
};

// Reads and validates a vehicle file; on any error throws InputError and nothing is kept.
VehicleDef load_vehicle_def(const TomlDocument& doc);

}  // namespace cabsim::vehicle
