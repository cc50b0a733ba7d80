#include "motion/envelope.hpp"

#include <algorithm>
#include <cmath>

namespace cabsim::motion {

namespace {
bool finite(const Pose& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(p.roll) &&
         std::isfinite(p.pitch) && std::isfinite(p.yaw);
}

Pose scaled(const Pose& p, double k) { return {p.x * k, p.y * k, p.z * k, p.roll * k, p.pitch * k, p.yaw * k}; }
}  // namespace

const char* state_name(PlatformState s) {
  switch (s) {
    case PlatformState::parked: return "parked";
    case PlatformState::engaging: return "engaging";
    case PlatformState::engaged: return "engaged";
    case PlatformState::parking: return "parking";
    case PlatformState::estop: return "e-stop";
    case PlatformState::fault: return "fault";
  }
  return "?";
}

SafetyEnvelope::SafetyEnvelope(const PlatformGeometry& geometry, const SafetyDef& safety, double dt)
    : geometry_(geometry), safety_(safety), dt_(dt) {
  lower_ = geometry_.min_length + safety_.end_margin;
  upper_ = geometry_.max_length - safety_.end_margin;
  const double park = safety_.park_length > 0.0 ? safety_.park_length : lower_;
  park_.fill(std::clamp(park, lower_, upper_));
  neutral_ = inverse_kinematics(geometry_, Pose{});
  double travel = 0.0;
  for (std::size_t i = 0; i < 6; ++i) travel = std::max(travel, std::abs(neutral_[i] - park_[i]));
  ramp_rate_ = travel > 0.0 ? safety_.ramp_speed / travel : 1.0 / dt_;
  out_.lengths = park_;
  goal_previous_ = park_;
  out_.pose = forward_kinematics(geometry_, park_, Pose{}).pose;
}

void SafetyEnvelope::engage() {
  if (out_.state == PlatformState::parked) out_.state = PlatformState::engaging;
}

void SafetyEnvelope::park() {
  if (out_.state == PlatformState::engaging || out_.state == PlatformState::engaged) out_.state = PlatformState::parking;
}

void SafetyEnvelope::estop() {
  if (out_.state != PlatformState::fault) out_.state = PlatformState::estop;
}

void SafetyEnvelope::reset() {
  if ((out_.state == PlatformState::estop || out_.state == PlatformState::fault) && settled_at(park_)) {
    out_.state = PlatformState::parked;
    ramp_ = 0.0;
    blend_ = 0.0;
  }
}

double largest_stoppable_speed(double d, double a, double dt) {
  // Moving at v this step and braking by a·dt each step after covers
  // D(v) = dt·Σ_{j=0..n} (v − j·a·dt), n = floor(v / (a·dt)); D(v − a·dt) = D(v) − v·dt exactly,
  // so a speed with D(v) ≤ distance left stays stoppable from then on. D is piecewise linear in v:
  // find the piece n that holds the solution of D(v) = d.
  if (!(d > 0.0)) return 0.0;
  const double adt = a * dt;
  const double guess = -adt / 2.0 + std::sqrt(adt * adt / 4.0 + 2.0 * a * d);  // D(v) ≈ v(v + a·dt)/(2a)
  const double centre = std::floor(guess / adt);
  double best = 0.0;
  for (double n = std::max(0.0, centre - 2.0); n <= centre + 2.0; n += 1.0) {
    const double v = (d / dt + adt * n * (n + 1.0) / 2.0) / (n + 1.0);
    if (v >= n * adt && v <= (n + 1.0) * adt) best = std::max(best, v);
  }
  return best;
}

double SafetyEnvelope::soft_clamp(double l) const {
  // Inside [lower + w, upper − w] untouched; beyond, an exponential knee with slope 1 at the
  // knee that approaches the margin and never reaches past it.
  const double w = std::min(safety_.soft_zone, (upper_ - lower_) / 2.0);
  if (w <= 0.0) return std::clamp(l, lower_, upper_);
  if (l > upper_ - w) return upper_ - w * std::exp(-(l - (upper_ - w)) / w);
  if (l < lower_ + w) return lower_ + w * std::exp(-((lower_ + w) - l) / w);
  return l;
}

Lengths SafetyEnvelope::ramp_target() const {
  Lengths t{};
  for (std::size_t i = 0; i < 6; ++i) t[i] = park_[i] + ramp_ * (neutral_[i] - park_[i]);
  return t;
}

bool SafetyEnvelope::settled_at(const Lengths& target) const {
  for (std::size_t i = 0; i < 6; ++i)
    if (std::abs(out_.lengths[i] - target[i]) > 1e-6 || std::abs(out_.velocities[i]) > 1e-6) return false;
  return true;
}

void SafetyEnvelope::track(const Lengths& target, double speed_scale) {
  const double a = geometry_.max_accel * speed_scale;
  const double vmax = geometry_.max_speed * speed_scale;
  const double adt = a * dt_;
  const auto stop_speed = [&](double d) { return largest_stoppable_speed(d, a, dt_); };
  for (std::size_t i = 0; i < 6; ++i) {
    const double l = out_.lengths[i];
    const double v = out_.velocities[i];
    const double goal = std::clamp(target[i], lower_, upper_);
    // Follow the target's own speed and close the error left from the step before on the
    // braking curve: an exact follower while within limits, no overshoot after a jump.
    const double goal_speed = (goal - goal_previous_[i]) / dt_;
    const double error = goal_previous_[i] - l;
    goal_previous_[i] = goal;
    const double wanted =
        goal_speed + std::copysign(std::min(std::abs(error) / dt_, stop_speed(std::abs(error))), error);
    const double up = std::min({v + adt, vmax, stop_speed(upper_ - l)});
    const double down = std::max({v - adt, -vmax, -stop_speed(l - lower_)});
    const double v_new = std::min(up, std::max(down, wanted));
    out_.velocities[i] = v_new;
    out_.lengths[i] = l + v_new * dt_;
  }
}

const EnvelopeOutput& SafetyEnvelope::step(const Pose* command) {
  if (command && !finite(*command)) out_.state = PlatformState::fault;
  if (command && finite(*command)) last_command_ = *command;

  const Lengths previous = out_.lengths;
  Lengths target = park_;
  double speed_scale = 1.0;
  Pose wanted_pose{};
  bool pose_known = false;
  switch (out_.state) {
    case PlatformState::parked:
      break;
    case PlatformState::engaging:
      ramp_ = std::min(1.0, ramp_ + ramp_rate_ * dt_);
      target = ramp_target();
      if (ramp_ >= 1.0 && settled_at(neutral_)) {
        out_.state = PlatformState::engaged;
        blend_ = 0.0;
      }
      break;
    case PlatformState::engaged:
    case PlatformState::parking: {
      const bool fading_in = out_.state == PlatformState::engaged;
      const double blend_step = safety_.blend_s > 0.0 ? dt_ / safety_.blend_s : 1.0;
      blend_ = std::clamp(blend_ + (fading_in ? blend_step : -blend_step), 0.0, 1.0);
      if (!fading_in && blend_ <= 0.0) {
        // Cue gone: the slow synchronous ramp down, once the platform has reached neutral.
        if (ramp_ < 1.0 || settled_at(neutral_)) ramp_ = std::max(0.0, ramp_ - ramp_rate_ * dt_);
        target = ramp_target();
        if (ramp_ <= 0.0 && settled_at(park_)) out_.state = PlatformState::parked;
      } else {
        wanted_pose = scaled(last_command_, blend_);
        const Lengths ik = inverse_kinematics(geometry_, wanted_pose);
        for (std::size_t i = 0; i < 6; ++i) target[i] = std::isfinite(ik[i]) ? soft_clamp(ik[i]) : neutral_[i];
        pose_known = true;
      }
      break;
    }
    case PlatformState::estop:
    case PlatformState::fault:
      speed_scale = safety_.estop_speed_scale;
      ramp_ = 0.0;
      blend_ = 0.0;
      break;
  }
  // Nothing reaches the tracker's target unbent: clamp the ramp targets too (they lie inside).
  for (double& t : target) t = std::clamp(t, lower_, upper_);
  track(target, speed_scale);

  // Report the pose those lengths really give: the commanded one when nothing was limited.
  bool exact = pose_known;
  if (pose_known) {
    const Lengths ik = inverse_kinematics(geometry_, wanted_pose);
    for (std::size_t i = 0; i < 6 && exact; ++i) exact = std::abs(ik[i] - out_.lengths[i]) < 1e-12;
  }
  if (exact) {
    out_.pose = wanted_pose;
  } else if (out_.lengths != previous || !pose_known) {
    const ForwardResult fk = forward_kinematics(geometry_, out_.lengths, out_.pose, 1e-10, 20);
    if (fk.converged) out_.pose = fk.pose;
  }
  return out_;
}

}  // namespace cabsim::motion
