#include "render/scene_state.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace cabsim::render {

namespace {
// $CABOUT's lamp bits (CONTRACT) and the cab buttons they come from (sim/core/driver_input.hpp).
constexpr unsigned kButtonHandbrake = 1u << 0;

Eigen::Quaterniond attitude(const Pose& p) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(p.pitch, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(p.roll, Eigen::Vector3d::UnitX()));
}

double lerp(double a, double b, double f) { return a + (b - a) * f; }

// The short way round a circle of `period` (angles: 2 pi; hours: 24).
double lerp_wrapped(double a, double b, double f, double period) {
  return std::remainder(a + std::remainder(b - a, period) * f, period);
}

double lerp_hours(double a, double b, double f) {
  const double h = a + std::remainder(b - a, 24.0) * f;
  return std::fmod(std::fmod(h, 24.0) + 24.0, 24.0);
}
}  // namespace

const RemoteVehicles& no_remote_vehicles() {
  static const RemoteVehicles none;
  return none;
}

SceneStateReader::SceneStateReader(const SignalTable& signals, std::size_t object_count,
                                   const std::vector<WheelDef>& wheels, bool free_view, const RemoteVehicles& remote,
                                   VehicleModelSource models)
    : signals_(signals),
      free_view_(free_view),
      remote_list_(remote),
      model_source_(std::move(models)),
      models_(std::make_shared<const std::vector<VehicleModel>>(1, unknown_vehicle_model())),
      model_kinds_(1) {
  const char* pose[6] = {"vehicle/x", "vehicle/y", "vehicle/z", "vehicle/roll", "vehicle/pitch", "vehicle/yaw"};
  for (int k = 0; k < 6; ++k) pose_[k] = signals.resolve(pose[k]);
  if (free_view)
    for (int k = 0; k < 5; ++k) free_[k] = signals.resolve(kFreeViewSignals[k]);
  speed_ = signals.resolve("vehicle/speed");
  rpm_ = signals.resolve("engine/rpm");
  gear_ = signals.resolve("driveline/gear");
  buttons_ = signals.resolve("input/buttons");
  abs_ = signals.resolve("brakes/abs_active");
  indicator_left_ = signals.resolve("lamp/indicator_left");
  indicator_right_ = signals.resolve("lamp/indicator_right");
  oil_ = signals.resolve("engine/oil_pressure_low");
  fault_ = signals.resolve("engine/fault");
  // The vehicle's and the session's signals are always there; the platform's state only with the
  // motion room in the build and a platform in the session (without: the HUD shows no platform).
  motion_state_ = signals.find("motion/state");
  visibility_ = signals.resolve("weather/visibility_m");
  time_of_day_ = signals.resolve("weather/time_of_day_h");
  for (std::size_t i = 0; i < object_count; ++i) {
    const std::string p = "object/" + std::to_string(i) + "/";
    auto id = [&](const char* name) { return signals.resolve(p + name); };
    objects_.push_back({id("x"), id("y"), id("z"), id("yaw"), id("pitch"), id("roll"), id("enabled")});
  }
  for (std::size_t i = 0; i < wheels.size(); ++i) {
    const std::string p = "wheel/" + std::to_string(i) + "/";
    wheels_.push_back({signals.resolve(p + "steer"), signals.resolve(p + "omega"), signals.resolve(p + "compression")});
    spin_rad_.push_back(ride_pose(wheels[i]).spin_rad);
  }
}

unsigned SceneStateReader::buttons() const {
  const double b = read(buttons_);
  return std::isfinite(b) && b >= 0 ? static_cast<unsigned>(b) : 0u;
}

// The index of a remote vehicle's model, loading its kind's the first time one appears: the
// models are replaced by a longer copy, so snapshots already taken keep theirs unchanged.
std::size_t SceneStateReader::model_index(const RemoteVehicle& v) {
  if (!v.known_kind || v.vehicle_kind.empty() || !model_source_) return 0;
  for (std::size_t k = 1; k < model_kinds_.size(); ++k)
    if (model_kinds_[k] == v.vehicle_kind) return k;
  std::optional<VehicleModel> model = model_source_(v.vehicle_kind);
  if (!model) model = unknown_vehicle_model();
  auto grown = std::make_shared<std::vector<VehicleModel>>(*models_);
  grown->push_back(std::move(*model));
  models_ = std::move(grown);
  model_kinds_.push_back(v.vehicle_kind);
  return model_kinds_.size() - 1;
}

// The remote vehicles entered since the last call (entries are only appended).
void SceneStateReader::pick_up_remotes() {
  while (remotes_.size() < remote_list_.size()) {
    const RemoteVehicle& v = remote_list_[remotes_.size()];
    const std::string p = v.signal_prefix + "/";
    RemoteSignals r;
    r.kind = model_index(v);
    const char* pose[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
    for (int k = 0; k < 6; ++k) r.pose[k] = signals_.resolve(p + pose[k]);
    r.stale = signals_.resolve(p + "stale");
    r.in_world = signals_.find(p + "in_world");
    const std::vector<WheelDef>& defs = (*models_)[r.kind].wheels;
    for (std::size_t i = 0; i < defs.size(); ++i) {
      RemoteWheel w;
      w.spin_rad = ride_pose(defs[i]).spin_rad;
      if (i < v.wheels) {  // a wheel its owner does not pose stays at static ride
        const std::string wp = p + "wheel/" + std::to_string(i) + "/";
        w.steer = signals_.resolve(wp + "steer");
        w.spin = signals_.resolve(wp + "spin");
        w.travel = signals_.resolve(wp + "travel");
      }
      r.wheels.push_back(w);
    }
    remotes_.push_back(std::move(r));
  }
}

void SceneStateReader::advance(const StepContext& ctx) {
  for (std::size_t i = 0; i < wheels_.size(); ++i) {
    const double omega = signals_.value(wheels_[i].omega);
    if (std::isfinite(omega)) spin_rad_[i] = std::fmod(spin_rad_[i] + omega * ctx.dt_s, 2.0 * M_PI);
  }
  pick_up_remotes();
  for (RemoteSignals& r : remotes_)
    for (RemoteWheel& w : r.wheels) {
      const double omega = read(w.spin);
      if (std::isfinite(omega)) w.spin_rad = std::fmod(w.spin_rad + omega * ctx.dt_s, 2.0 * M_PI);
    }
}

Instruments SceneStateReader::read_instruments() const {
  Instruments in;
  in.speed_mps = read(speed_);
  in.rpm = read(rpm_);
  const double gear = read(gear_);
  in.gear = std::isfinite(gear) ? static_cast<int>(std::lround(gear)) : 0;
  const unsigned buttons = this->buttons();
  auto lamp = [&](bool on, int bit) { in.lamps |= on ? (1u << bit) : 0u; };
  lamp(read(indicator_left_) != 0.0, 0);  // as the vehicle's flasher relay lights them
  lamp(read(indicator_right_) != 0.0, 1);
  lamp(buttons & kButtonHandbrake, 2);
  lamp(read(abs_) != 0.0, 3);
  lamp(read(oil_) != 0.0, 4);
  lamp(read(fault_) != 0.0, 5);
  lamp(read(motion_state_) == 2.0, 6);  // CBMP state 2: engaged
  return in;
}

void SceneStateReader::read(double time_s, SceneState& out) {
  auto v = [&](SignalId id) { return signals_.value(id); };
  out.time_s = time_s;
  out.vehicle = {v(pose_[0]), v(pose_[1]), v(pose_[2]), v(pose_[3]), v(pose_[4]), v(pose_[5])};
  out.instruments = read_instruments();
  out.objects.resize(objects_.size());
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    const ObjectSignals& o = objects_[i];
    out.objects[i].pose = {v(o.x), v(o.y), v(o.z), v(o.roll), v(o.pitch), v(o.yaw)};
    out.objects[i].visible = v(o.enabled) != 0.0;
  }
  out.wheels.resize(wheels_.size());
  for (std::size_t i = 0; i < wheels_.size(); ++i)
    out.wheels[i] = {v(wheels_[i].steer), spin_rad_[i], v(wheels_[i].compression)};
  out.visibility_m = visibility_ ? std::optional<double>(v(*visibility_)) : std::nullopt;
  out.time_of_day_h = time_of_day_ ? std::optional<double>(v(*time_of_day_)) : std::nullopt;
  if (free_view_)
    for (int k = 0; k < 5; ++k) out.free_view[k] = v(free_[k]);
  pick_up_remotes();
  out.remotes.resize(remotes_.size());
  out.remote_models = remotes_.empty() ? nullptr : models_;
  for (std::size_t i = 0; i < remotes_.size(); ++i) {
    const RemoteSignals& r = remotes_[i];
    RemotePose& o = out.remotes[i];
    o.kind = r.kind;
    o.pose = {v(r.pose[0]), v(r.pose[1]), v(r.pose[2]), v(r.pose[3]), v(r.pose[4]), v(r.pose[5])};
    o.stale = v(r.stale) != 0.0;
    o.gone = r.in_world ? v(*r.in_world) == 0.0 : o.stale;
    o.wheels.resize(r.wheels.size());
    const std::vector<WheelDef>& defs = (*models_)[r.kind].wheels;
    for (std::size_t k = 0; k < r.wheels.size(); ++k) {
      const RemoteWheel& w = r.wheels[k];
      o.wheels[k] = {read(w.steer), w.spin_rad, w.travel ? v(*w.travel) : defs[k].ride_compression_m};
    }
  }
}

Pose interpolate_pose(const Pose& a, const Pose& b, double f) {
  const Eigen::Matrix3d r = attitude(a).slerp(f, attitude(b)).toRotationMatrix();
  Pose p;
  p.x = lerp(a.x, b.x, f);
  p.y = lerp(a.y, b.y, f);
  p.z = lerp(a.z, b.z, f);
  // R = Rz(yaw) Ry(pitch) Rx(roll): the ZYX angles back from the matrix.
  p.pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  p.yaw = std::atan2(r(1, 0), r(0, 0));
  p.roll = std::atan2(r(2, 1), r(2, 2));
  return p;
}

namespace {
WheelPose interpolate_wheel(const WheelPose& wa, const WheelPose& wb, double f) {
  return {lerp(wa.steer_rad, wb.steer_rad, f), lerp_wrapped(wa.spin_rad, wb.spin_rad, f, 2.0 * M_PI),
          lerp(wa.compression_m, wb.compression_m, f)};
}

// b's list (a vehicle that appeared in b is drawn from b), each vehicle also in a interpolated
// unless it came into or left the world between the two (then the nearer one's: no sweep across
// the world from where it was removed to where it came back).
void interpolate_remotes(const SceneState& a, const SceneState& b, double f, SceneState& s) {
  s.remote_models = b.remote_models;  // a longer list holds the shorter one's kinds at the same indices
  s.remotes = b.remotes;
  for (std::size_t i = 0; i < std::min(a.remotes.size(), b.remotes.size()); ++i) {
    const RemotePose &ra = a.remotes[i], &rb = b.remotes[i];
    RemotePose& r = s.remotes[i];
    if (ra.kind != rb.kind || ra.gone != rb.gone || ra.wheels.size() != rb.wheels.size()) {
      r = f < 0.5 ? ra : rb;
      continue;
    }
    r.pose = interpolate_pose(ra.pose, rb.pose, f);
    r.stale = (f < 0.5 ? ra : rb).stale;  // its colour does not half change
    for (std::size_t k = 0; k < r.wheels.size(); ++k) r.wheels[k] = interpolate_wheel(ra.wheels[k], rb.wheels[k], f);
  }
}
}  // namespace

SceneState interpolate(const SceneState& a, const SceneState& b, double time_s) {
  if (!(b.time_s > a.time_s) || a.objects.size() != b.objects.size()) return b;
  const double f = std::clamp((time_s - a.time_s) / (b.time_s - a.time_s), 0.0, 1.0);
  const SceneState& nearer = f < 0.5 ? a : b;
  SceneState s = nearer;
  s.time_s = lerp(a.time_s, b.time_s, f);
  s.vehicle = interpolate_pose(a.vehicle, b.vehicle, f);
  s.instruments.speed_mps = lerp(a.instruments.speed_mps, b.instruments.speed_mps, f);
  s.instruments.rpm = lerp(a.instruments.rpm, b.instruments.rpm, f);
  for (std::size_t i = 0; i < s.objects.size(); ++i)
    s.objects[i].pose = interpolate_pose(a.objects[i].pose, b.objects[i].pose, f);
  if (a.wheels.size() == b.wheels.size())
    for (std::size_t i = 0; i < s.wheels.size(); ++i) s.wheels[i] = interpolate_wheel(a.wheels[i], b.wheels[i], f);
  interpolate_remotes(a, b, f, s);
  if (a.visibility_m && b.visibility_m) s.visibility_m = lerp(*a.visibility_m, *b.visibility_m, f);
  if (a.time_of_day_h && b.time_of_day_h) s.time_of_day_h = lerp_hours(*a.time_of_day_h, *b.time_of_day_h, f);
  for (int k = 0; k < 3; ++k) s.free_view[k] = lerp(a.free_view[k], b.free_view[k], f);
  s.free_view[3] = lerp_wrapped(a.free_view[3], b.free_view[3], f, 2.0 * M_PI);
  s.free_view[4] = lerp(a.free_view[4], b.free_view[4], f);
  return s;
}

void SceneDrawer::draw(ChannelRenderer& renderer, const SceneState& s) {
  renderer.set_instruments(s.instruments);
  if (!s.objects.empty()) renderer.set_object_poses(s.objects);
  if (s.remote_models) renderer.set_remote_vehicles(*s.remote_models, s.remotes);
  if (!s.wheels.empty()) renderer.set_wheel_poses(s.wheels);
  if (s.visibility_m) renderer.set_visibility(*s.visibility_m);
  if (s.time_of_day_h) renderer.set_time_of_day(*s.time_of_day_h);
  const Pose& p = s.vehicle;
  if (view_ == ViewKind::driver) {
    renderer.render_vehicle(p, eye_offset_);
    return;
  }
  const Eigen::Isometry3d body = world_from_vehicle(p);
  const Eigen::Vector3d target = body * body_.center;
  Eigen::Isometry3d camera;
  if (view_ == ViewKind::chase) {
    camera = chase_camera(p, target, rig_);
  } else if (view_ == ViewKind::fixed) {
    if (!fixed_post_) {  // placed once, from the first pose it sees, then it only turns
      Pose level = p;
      level.roll = level.pitch = 0.0;
      fixed_post_ = world_from_vehicle(level) * rig_.fixed_offset_m;
    }
    camera = look_at(*fixed_post_, target);
  } else {
    const auto& v = s.free_view;
    camera = free_camera(v[0], v[1], v[2], v[3], v[4]);
  }
  renderer.render_camera(camera, body);
}

}  // namespace cabsim::render
