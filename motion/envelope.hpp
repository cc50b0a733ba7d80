#pragma once
// The safety envelope: between the washout and every output, whatever the washout produces.
//
// Each actuator follows its length target through a tracker that never exceeds the speed and
// acceleration limits and always keeps enough room to stop before the end margin (the stop
// distance of the discrete motion is kept below the distance left, an invariant that
// braking at a·dt per step preserves exactly). Length targets are bent smoothly into the
// usable stroke before that. The platform state machine decides the targets:
//   parked   — resting at the park length (settled on the stops);
//   engaging — a slow synchronous ramp from park to neutral, then the washout is faded in;
//   engaged  — following the washout;
//   parking  — washout faded out, then the slow ramp down to park;
//   e-stop   — the fastest safe ramp to park, latched until reset;
//   fault    — a non-finite or impossible command: as e-stop, latched until reset.
#include <array>
#include <cstdint>

#include "motion/settings.hpp"
#include "motion/stewart.hpp"

namespace cabsim::motion {

enum class PlatformState : std::uint16_t { parked = 0, engaging = 1, engaged = 2, parking = 3, estop = 4, fault = 5 };
const char* state_name(PlatformState s);

struct EnvelopeOutput {
  PlatformState state = PlatformState::parked;
  Lengths lengths{};
  Lengths velocities{};
  Pose pose{};             // the pose those lengths give (forward kinematics)
};

// The largest speed from which braking at `a` per step of `dt` stops within distance `d`.
double largest_stoppable_speed(double d, double a, double dt);

class SafetyEnvelope {
public:
  SafetyEnvelope(const PlatformGeometry& geometry, const SafetyDef& safety, double dt);

  void engage();   // from parked only
  void park();     // from engaging or engaged
  void estop();    // from anywhere
  void reset();    // clears a latched e-stop or fault once the platform has settled at park

  // `command` is the washout's pose, or null when there is none this step. A non-finite command
  // latches a fault.
  const EnvelopeOutput& step(const Pose* command);

  PlatformState state() const { return out_.state; }
  bool resting_at_park() const { return settled_at(park_); }
  const EnvelopeOutput& output() const { return out_; }
  const PlatformGeometry& geometry() const { return geometry_; }
  // The usable stroke the tracker keeps to: [min_length + end_margin, max_length − end_margin].
  double lower() const { return lower_; }
  double upper() const { return upper_; }
  double speed_limit() const { return geometry_.max_speed; }
  double accel_limit() const { return geometry_.max_accel; }
  double blend() const { return blend_; }

private:
  double soft_clamp(double length) const;
  Lengths ramp_target() const;
  bool settled_at(const Lengths& target) const;
  void track(const Lengths& target, double speed_scale);

  PlatformGeometry geometry_;
  SafetyDef safety_;
  double dt_;
  double lower_, upper_;
  Lengths park_{}, neutral_{};
  Lengths goal_previous_{};  // the tracker's target one step ago
  double ramp_ = 0.0;        // 0 at park, 1 at neutral
  double ramp_rate_ = 0.0;   // per second
  double blend_ = 0.0;       // share of the washout cue, 0..1
  Pose last_command_{};
  EnvelopeOutput out_{};
};

}  // namespace cabsim::motion
