#include "motion/motion_component.hpp"

#include <cmath>
#include <string>

#include "motion/link.hpp"
#include "motion/moog.hpp"

namespace cabsim::motion {

MotionComponent::MotionComponent(SignalTable& signals, const MotionSettings& settings, const char* link_uri,
                                 double external_step_s)
    : signals_(signals), settings_(settings), dt_(external_step_s),
      cue_(std::make_unique<MotionCueing>(settings, external_step_s)) {
  // The vehicle's motion at the driver's head and the session's safe state (their owners'
  // signals); the cab's e-stop button where there is one.
  static const std::array<const char*, 6> names{"driver/fx", "driver/fy", "driver/fz", "vehicle/p", "vehicle/q", "vehicle/r"};
  for (std::size_t i = 0; i < 6; ++i) in_[i] = signals.resolve(names[i]);
  safe_state_ = signals.resolve("session/safe_state");
  buttons_ = signals.find("input/buttons");
  command_ = signals.add("motion/command", SignalSpec{.unit = "index", .kind = SignalKind::integer,
                                                      .access = SignalAccess::writable, .min = 0, .max = 4,
                                                      .description = "1 engage, 2 park, 3 e-stop, 4 reset"});
  static const std::array<const char*, 6> pose{"x", "y", "z", "roll", "pitch", "yaw"};
  static const std::array<const char*, 6> felt{"fx", "fy", "fz", "p", "q", "r"};
  for (std::size_t i = 0; i < 6; ++i) {
    pose_[i] = signals.add_real(std::string("motion/") + pose[i], i < 3 ? "m" : "rad", "platform pose from neutral");
    const std::string leg = "motion/actuator/" + std::to_string(i);
    length_[i] = signals.add_real(leg + "/length", "m", "actuator length after the safety envelope");
    velocity_[i] = signals.add_real(leg + "/velocity", "m/s", "actuator velocity after the safety envelope");
    felt_[i] = signals.add_real(std::string("motion/felt/") + felt[i], i < 3 ? "m/s^2" : "rad/s",
                                "motion the driver feels on the platform, platform frame");
  }
  state_ = signals.add("motion/state", SignalSpec{.unit = "index", .kind = SignalKind::integer,
                                                  .description = "0 parked, 1 engaging, 2 engaged, 3 parking, 4 e-stop, 5 fault"});
  if (link_uri) link_ = std::make_unique<PlatformLink>(link_uri, external_step_s);
  if (link_ && link_->is_moog()) {
    link_ok_ = signals.add("motion/link_ok", SignalSpec{.unit = "bool", .kind = SignalKind::boolean});
    moog_state_ = signals.add("motion/moog/state", SignalSpec{.unit = "index", .kind = SignalKind::integer, .initial = -1,
                                                               .description = "Moog machine state (low four bits)"});
    moog_faults_ = signals.add("motion/moog/faults", SignalSpec{.unit = "", .kind = SignalKind::integer,
                                                                 .description = "Moog latched fault word"});
  }
}

MotionComponent::~MotionComponent() = default;

void MotionComponent::on_external_step(const StepContext& ctx) {
  if (!started_ && std::abs(ctx.dt_s - dt_) > 1e-12 && ctx.dt_s > 0) {
    dt_ = ctx.dt_s;  // the scenario's step differs from the one assumed: still parked, rebuild
    cue_ = std::make_unique<MotionCueing>(settings_, dt_);
  }
  SafetyEnvelope& env = cue_->envelope();
  const bool safe_state = signals_.value(safe_state_) != 0.0;
  // engage_on_start: at the first step out of the safe state — a session with a cab link
  // starts in it until the cab's first lines arrive. A command before then takes precedence.
  if (!started_) auto_engage_ = settings_.safety.engage_on_start;
  started_ = true;
  const int command = static_cast<int>(command_.get());
  if (command != 0) auto_engage_ = false;
  if (auto_engage_ && !safe_state) {
    env.engage();
    auto_engage_ = false;
  }
  switch (command) {
    case 1: if (!safe_state) env.engage(); break;
    case 2: env.park(); break;
    case 3: env.estop(); break;
    case 4: env.reset(); break;
    default: break;
  }
  command_.set(0.0);
  constexpr double kEmergencyStopBit = 1 << 9;  // CONTRACT's cab buttons
  if (buttons_ && std::fmod(std::floor(signals_.value(*buttons_) / kEmergencyStopBit), 2.0) == 1.0) {
    env.estop();
    auto_engage_ = false;
  }
  if (safe_state) env.park();
  if (link_ && link_->is_moog()) {
    const PlatformLink::MoogStatus m = link_->moog_status();
    link_ok_.set(m.answered ? 1.0 : 0.0);
    moog_state_.set(m.machine_state);
    moog_faults_.set(static_cast<double>(m.faults));
    if (moog_answered_ && !m.answered) env.estop();  // the base went silent: lost link
    moog_answered_ = m.answered;
    const bool fault = m.answered && moog_state_is_fault(m.machine_state);
    if (fault && !moog_fault_) {
      const std::string faults = moog_fault_names(m.faults);
      const std::string why = std::string("the Moog base reports ") + moog_machine_state_name(m.machine_state) +
                              (faults.empty() ? "" : " (" + faults + ")");
      if (on_base_fault_) on_base_fault_(why);
      else env.estop();
    }
    moog_fault_ = fault;
  }

  WashoutInput in;
  in.specific_force = Vec3(signals_.value(in_[0]), signals_.value(in_[1]), signals_.value(in_[2]));
  in.angular_velocity = Vec3(signals_.value(in_[3]), signals_.value(in_[4]), signals_.value(in_[5]));
  publish(cue_->step(ctx.time_s, in));
}

bool MotionComponent::on_safe_stop(const StepContext& ctx) {
  SafetyEnvelope& env = cue_->envelope();
  env.estop();
  publish(cue_->step(ctx.time_s, WashoutInput{}));  // no cue: the e-stop ramp alone
  return env.resting_at_park();
}

void MotionComponent::publish(const MotionFrame& f) {
  const auto p = f.pose.vector();
  for (std::size_t i = 0; i < 6; ++i) {
    pose_[i].set(p[static_cast<Eigen::Index>(i)]);
    length_[i].set(f.lengths[i]);
    velocity_[i].set(f.velocities[i]);
  }
  for (int i = 0; i < 3; ++i) {
    felt_[static_cast<std::size_t>(i)].set(f.felt_specific_force[i]);
    felt_[static_cast<std::size_t>(3 + i)].set(f.felt_angular_velocity[i]);
  }
  state_.set(static_cast<double>(f.state));
  if (link_) link_->publish(f);
}

}  // namespace cabsim::motion
