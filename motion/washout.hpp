#pragma once
// Classical washout (Reid & Nahon) with tilt coordination.
//
// Translational: the scaled, smoothly limited specific force is turned into the base frame with
// the simulator's own attitude, gravity removed, high-passed (second order × first order) and
// integrated twice: a sustained acceleration gives a displacement that comes back to neutral.
// Tilt coordination: the low-passed longitudinal and lateral specific force becomes pitch and
// roll (atan(f / g)), so that gravity carries the sustained cue; the tilt is rate limited below
// the vestibular threshold and angle limited. Rotational: scaled, limited rates, high-passed
// (second order) and integrated to angles. Parameters reload by a smooth blend over a second.
#include <array>

#include "motion/filters.hpp"
#include "motion/settings.hpp"
#include "motion/stewart.hpp"
#include "sim/core/constants.hpp"

namespace cabsim::motion {

struct WashoutInput {
  Vec3 specific_force{0.0, 0.0, standard_gravity_mps2};  // at the driver's head, vehicle frame, m/s²
  Vec3 angular_velocity{0.0, 0.0, 0.0};    // p, q, r, rad/s
};

struct WashoutOutput {
  Pose pose;                  // commanded platform pose (displacement from neutral)
  double tilt_roll = 0.0;     // the tilt-coordination part of roll and pitch, rad
  double tilt_pitch = 0.0;
  double tilt_roll_rate = 0.0;
  double tilt_pitch_rate = 0.0;
};

class ClassicalWashout {
public:
  ClassicalWashout(const WashoutParams& params, double dt);

  // Inputs must be finite (the safety envelope refuses the rest before they get here).
  WashoutOutput step(const WashoutInput& in);
  void reset();
  // New tuning: blended linearly from the running one over `blend_s`, so no output jumps.
  void reload(const WashoutParams& params, double blend_s = 1.0);
  const WashoutParams& params() const { return current_; }
  double dt() const { return dt_; }

private:
  void design();

  WashoutParams current_, from_, to_;
  double blend_left_s_ = 0.0, blend_total_s_ = 0.0;
  double dt_;
  std::array<Biquad, 3> hp2_{}, hp1_{}, vel_{}, pos_{};   // translational chain per axis
  std::array<Biquad, 3> rot_hp_{}, rot_int_{};            // rotational chain per axis
  std::array<Biquad, 2> tilt_lp_{};                       // x → pitch, y → roll
  double tilt_roll_ = 0.0, tilt_pitch_ = 0.0;
  Pose last_{};
};

}  // namespace cabsim::motion
