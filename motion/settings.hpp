#pragma once
// Definitions read from calibration/platform.toml (geometry, limits, safety ramps) and
// calibration/washout.toml (classical washout tuning). Plain structs with defaults; the loaders
// build a fresh struct and throw InputError on any bad key, so a bad file changes nothing.
#include <array>
#include <filesystem>
#include <functional>
#include <vector>

#include "sim/core/config.hpp"

#include <Eigen/Core>

namespace cabsim::motion {

using Vec3 = Eigen::Vector3d;

// Six-actuator hexapod. Actuator i joins base_joints[i] (base frame) to platform_joints[i]
// (platform frame); the platform frame sits at (0, 0, neutral_z) above the base origin at neutral.
struct PlatformGeometry {
  std::array<Vec3, 6> base_joints{};
  std::array<Vec3, 6> platform_joints{};
  double neutral_z = 1.0;
  double min_length = 1.0;   // m, cylinder fully retracted (joint centre to joint centre)
  double max_length = 1.5;   // m, fully extended
  double max_speed = 0.6;    // m/s per actuator
  double max_accel = 10.0;   // m/s^2 per actuator
};

// The usual description of a hexapod: joints in three pairs on two circles. Pair k of the base is
// centred at 120k deg, platform pairs are centred between the base pairs (60 + 120k deg), so each
// actuator runs from a base joint to the nearer joint of the neighbouring platform pair.
struct RadialGeometry {
  double base_radius = 1.2;
  double platform_radius = 0.8;
  double base_separation_deg = 20.0;      // angle between the two joints of a base pair
  double platform_separation_deg = 30.0;  // same on the platform
  double base_joint_z = 0.0;
  double platform_joint_z = 0.0;
};
void fill_radial_joints(const RadialGeometry& radial, PlatformGeometry& geometry);

// How the safety envelope ramps and limits (platform.toml [safety]).
struct SafetyDef {
  double end_margin = 0.01;       // m kept clear of each mechanical end stop
  double soft_zone = 0.03;        // m over which a length command is bent smoothly onto the margin
  double park_length = 0.0;       // m; 0 means min_length + end_margin (settled on the stops)
  double ramp_speed = 0.02;       // m/s of the fastest-moving actuator while engaging or parking
  double blend_s = 2.0;           // s to fade the washout cue in after engaging and out before parking
  double estop_speed_scale = 1.0; // e-stop ramps at this fraction of max_speed/max_accel
  bool engage_on_start = true;    // a session engages the platform by itself once the cab link is up
};

// One translational axis: scale, smooth limit, third-order high-pass (second order cascaded with
// a first-order one), then double integration to displacement.
struct TranslationalChannel {
  double scale = 0.5;
  double limit = 4.0;       // m/s^2 after scaling (smooth saturation)
  double hp_omega = 2.5;    // rad/s, second-order high-pass natural frequency
  double hp_zeta = 1.0;
  double hp_break = 1.0;    // rad/s, first-order high-pass break frequency
};

// One rotational axis: scale, smooth limit, second-order high-pass on the rate, integrated to angle.
struct RotationalChannel {
  double scale = 0.5;
  double limit = 1.0;       // rad/s after scaling
  double hp_omega = 1.0;    // rad/s
  double hp_zeta = 1.0;
};

// Tilt coordination: low-pass specific force (x, y) becomes pitch and roll.
struct TiltDef {
  double lp_omega = 5.0;         // rad/s, second-order low-pass
  double lp_zeta = 1.0;
  double scale = 0.6;            // on the specific force fed to the tilt channel
  double rate_limit = 3.0 * 3.14159265358979323846 / 180.0;   // rad/s (vestibular threshold)
  double angle_limit = 12.0 * 3.14159265358979323846 / 180.0; // rad
};

struct WashoutParams {
  std::array<TranslationalChannel, 3> translation{};  // surge, sway, heave
  std::array<RotationalChannel, 3> rotation{};        // roll, pitch, yaw
  TiltDef tilt{};
  WashoutParams();
};

// Every tuning number of WashoutParams, listed once: where washout.toml has it ([table] key), its
// allowed range in the file's unit, the file's unit in SI (degrees for the tilt's limits) and the
// field. Reading and the reload blend both go through this list, so no field is read but left
// out of the blend (where it would jump on reload).
struct WashoutField {
  const char* table;
  const char* key;
  Range range;
  double si_per_file_unit;
  std::function<double&(WashoutParams&)> of;
};
const std::vector<WashoutField>& washout_fields();

// Model-predictive cueing (washout.toml [cueing.mpc]): over a horizon the platform's accelerations
// are chosen, in blocks of equal steps, to bring the driver's perceived motion on the platform (the
// vestibular model of motion/vestibular.hpp) closest to the perceived motion in the vehicle, within
// linearised leg-length, leg-speed and leg-acceleration limits. See motion/mpc.hpp.
struct MpcDef {
  double horizon_s = 0.8;
  int blocks = 8;                          // move blocking: the horizon in this many equal blocks
  double weight_specific_force = 1.0;      // per (m/s²)² of perceived specific-force error
  double weight_angular_velocity = 10.0;   // per (rad/s)² of perceived angular-velocity error
  double weight_position = 10.0;           // per m² of displacement (and rad² of yaw): pulls to neutral
  double weight_tilt = 0.01;               // per rad² of roll and pitch: small, the tilt carries sustained cues
  double weight_velocity = 1.0;            // per (m/s)² of platform velocity
  double weight_acceleration = 1e-3;       // per (m/s²)² of platform acceleration
  double limit_share = 0.9;                // of each leg's speed and acceleration limit the plan may use
  int max_iterations = 300;                // of the QP solver; an unsolved plan falls back
  double deadline_ms = 0.0;                // a solve taking longer falls back too; 0: no wall-clock check
  double fallback_blend_s = 0.5;           // the cue moves to the classical filter and back over this
  bool operator==(const MpcDef&) const = default;
};

enum class CueingAlgorithm { classical, mpc };

struct CueingDef {
  CueingAlgorithm algorithm = CueingAlgorithm::classical;
  MpcDef mpc{};
  bool operator==(const CueingDef&) const = default;
};
const char* algorithm_name(CueingAlgorithm a);

struct MotionSettings {
  PlatformGeometry geometry{};
  SafetyDef safety{};
  WashoutParams washout{};
  CueingDef cueing{};
  MotionSettings();
};

// The default real-size hexapod (500 mm stroke) as calibration/platform.toml ships it.
PlatformGeometry default_geometry();

PlatformGeometry load_platform_geometry(const std::filesystem::path& path, SafetyDef* safety = nullptr);
WashoutParams load_washout_params(const std::filesystem::path& path);
MotionSettings load_motion_settings(const std::filesystem::path& platform_path,
                                    const std::filesystem::path& washout_path);
// The same from texts already read (a recording holds them, so a replay uses the tuning the
// session used, not the files as they are now).
PlatformGeometry read_platform_geometry(const TomlDocument& doc, SafetyDef* safety = nullptr);
// `cueing`, when given, receives washout.toml's [cueing] table (checked either way).
WashoutParams read_washout_params(const TomlDocument& doc, CueingDef* cueing = nullptr);
MotionSettings read_motion_settings(const TomlDocument& platform, const TomlDocument& washout);

}  // namespace cabsim::motion
