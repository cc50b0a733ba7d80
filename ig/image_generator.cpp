#include "ig/image_generator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <thread>

#include "calibration/cab.hpp"
#include "classroom/dds_link.hpp"
#include "classroom/dead_reckoning.hpp"
#include "render/channel_renderer.hpp"
#include "render/live_display.hpp"
#include "render/scene_state.hpp"
#include "render/session_scene.hpp"
#include "render/window_targets.hpp"
#include "sim/core/error.hpp"
#include "sim/core/paths.hpp"
#include "sim/core/remote_vehicles.hpp"
#include "sim/core/signals.hpp"
#include "sim/session/session.hpp"

namespace cabsim::ig {

namespace {
using Clock = std::chrono::steady_clock;
using classroom::EntityState;

// As a cab's peer table: no sample for this long, the other cab is stale (held, grey); for this
// long, out of the world. The own cab silent this long after it was seen: its session is over.
constexpr double kStaleAfterS = 1.0;
constexpr double kGoneAfterS = 5.0;
// Entity states kept per cab until taken: a frame on a slow GPU takes several samples' time.
constexpr std::int32_t kStateHistory = 256;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The cab file with only the named screens, in the file's order; an unknown name is an error
// naming the allowed ones.
calibration::CabDef chosen_screens(const calibration::CabDef& cab, const std::vector<std::string>& names) {
  std::string allowed;
  for (const auto& s : cab.screens) allowed += (allowed.empty() ? "" : ", ") + s.name;
  for (const std::string& n : names)
    if (std::none_of(cab.screens.begin(), cab.screens.end(), [&](const auto& s) { return s.name == n; }))
      throw InputError("--screen '" + n + "' is not a screen of " + cab.file + "; allowed " + allowed);
  calibration::CabDef out = cab;
  out.screens.clear();
  for (const auto& s : cab.screens)
    if (std::find(names.begin(), names.end(), s.name) != names.end()) out.screens.push_back(s);
  return out;
}

// The scenario file the cab names: as named (relative to this installation's content), else the
// shipped one of the same name (the cab ran it from another folder).
std::filesystem::path scenario_file(const classroom::SessionRecord& r) {
  const std::filesystem::path named = resolve_content_path(r.scenario);
  if (!r.scenario.empty() && std::filesystem::is_regular_file(named)) return named;
  const std::filesystem::path shipped =
      resolve_content_path("content/scenarios/" + std::filesystem::path(r.scenario).stem().string() + ".toml");
  if (!r.scenario.empty() && std::filesystem::is_regular_file(shipped)) return shipped;
  throw InputError("cab '" + r.cab_id + "' runs scenario '" + r.scenario +
                   "', which this installation does not have (the IG draws the cab's terrain from it)");
}

// The signals the scene reader reads, owned here and written from the samples: the IG's mirror of
// the cab's signal table.
struct OwnSignals {
  std::array<Signal, 6> pose;  // x, y, z, roll, pitch, yaw
  Signal speed, rpm, indicator_left, indicator_right, visibility, time_of_day;
  struct Wheel {
    Signal steer, omega, compression;
  };
  std::vector<Wheel> wheels;
  std::vector<std::array<Signal, 7>> objects;  // x, y, z, roll, pitch, yaw, enabled

  OwnSignals(SignalTable& t, const SignalTable& session, std::size_t objects, std::size_t wheel_count) {
    const char* names[6] = {"vehicle/x", "vehicle/y", "vehicle/z", "vehicle/roll", "vehicle/pitch", "vehicle/yaw"};
    for (int k = 0; k < 6; ++k) pose[k] = t.add(names[k]);
    speed = t.add("vehicle/speed");
    rpm = t.add("engine/rpm");
    indicator_left = t.add("lamp/indicator_left");
    indicator_right = t.add("lamp/indicator_right");
    // Not published (the HUD is off on the IG's channels): read as 0.
    for (const char* n : {"driveline/gear", "input/buttons", "brakes/abs_active", "engine/oil_pressure_low", "engine/fault"}) t.add(n);
    visibility = t.add("weather/visibility_m", {.initial = session.value(session.resolve("weather/visibility_m"))});
    time_of_day = t.add("weather/time_of_day_h", {.initial = session.value(session.resolve("weather/time_of_day_h"))});
    // The scenario's objects, where the cab's session starts them until its samples say where
    // its physics has them.
    for (std::size_t i = 0; i < objects; ++i) {
      std::array<Signal, 7> o;
      const char* fields[7] = {"x", "y", "z", "roll", "pitch", "yaw", "enabled"};
      for (int f = 0; f < 7; ++f) {
        const std::string name = "object/" + std::to_string(i) + "/" + fields[f];
        o[f] = t.add(name, {.initial = session.value(session.resolve(name))});
      }
      this->objects.push_back(o);
    }
    for (std::size_t i = 0; i < wheel_count; ++i) {
      const std::string p = "wheel/" + std::to_string(i) + "/";
      wheels.push_back({t.add(p + "steer"), t.add(p + "omega"), t.add(p + "compression")});
    }
  }

  void set(const EntityState& s) {
    const double v[6] = {s.position_m.x, s.position_m.y, s.position_m.z, s.attitude_rad.x, s.attitude_rad.y, s.attitude_rad.z};
    for (int k = 0; k < 6; ++k) pose[k].set(v[k]);
    speed.set(std::hypot(s.velocity_mps.x, s.velocity_mps.y, s.velocity_mps.z));
    rpm.set(s.engine_rpm);
    indicator_left.set((s.lamps & classroom::kLampIndicatorLeft) ? 1.0 : 0.0);
    indicator_right.set((s.lamps & classroom::kLampIndicatorRight) ? 1.0 : 0.0);
    visibility.set(s.visibility_m);
    time_of_day.set(s.time_of_day_h);
    for (std::size_t i = 0; i < objects.size() && i < s.objects.size(); ++i) {
      const classroom::ObjectPose& o = s.objects[i];
      const double v[7] = {o.position_m.x, o.position_m.y, o.position_m.z, o.attitude_rad.x, o.attitude_rad.y, o.attitude_rad.z,
                           o.enabled ? 1.0 : 0.0};
      for (int f = 0; f < 7; ++f) objects[i][f].set(v[f]);
    }
    for (std::size_t i = 0; i < wheels.size() && i < s.wheels.size(); ++i) {
      wheels[i].steer.set(s.wheels[i].steer_rad);
      wheels[i].omega.set(s.wheels[i].spin_rad_s);
      wheels[i].compression.set(s.wheels[i].travel_m);
    }
  }
};

// The other cabs, each dead-reckoned from its latest sample, as a cab's peer table poses them, on
// the wall clock (s since the IG's first sample arrived): a frame of the own cab's sample poses
// them at the wall time that sample was sent, where the cab's own peer table had them then.
// Entered in the remote vehicles the scene reader draws.
class OtherCabs {
public:
  OtherCabs(SignalTable& t, RemoteVehicles& remote) : table_(t), remote_(remote) {}

  void apply(const classroom::Received<EntityState>& r, double now_s) {
    auto it = cabs_.find(r.sample.cab_id);
    if (it == cabs_.end()) it = cabs_.emplace(r.sample.cab_id, enter(r.sample)).first;
    Cab& c = it->second;
    const double age = std::clamp(static_cast<double>(r.received_unix_ns - r.sample.sent_unix_ns) * 1e-9, 0.0, 1.0);
    c.reckoning.correct(r.sample, age, now_s);
    c.last_s = now_s;
  }

  // Their signals at the IG's time now_s.
  void publish(double now_s) {
    for (auto& [id, c] : cabs_) {
      const classroom::Pose p = c.reckoning.pose_at(now_s);
      const double v[6] = {p.position_m.x, p.position_m.y, p.position_m.z, p.attitude_rad.x, p.attitude_rad.y, p.attitude_rad.z};
      for (int k = 0; k < 6; ++k) c.pose[k].set(v[k]);
      c.stale.set(now_s - c.last_s > kStaleAfterS ? 1.0 : 0.0);
      c.in_world.set(now_s - c.last_s > kGoneAfterS ? 0.0 : 1.0);
      const auto& w = c.reckoning.sample().wheels;
      for (std::size_t i = 0; i < c.wheels.size() && i < w.size(); ++i) {
        c.wheels[i][0].set(w[i].steer_rad);
        c.wheels[i][1].set(w[i].spin_rad_s);
        c.wheels[i][2].set(w[i].travel_m);
      }
    }
  }

private:
  struct Cab {
    classroom::DeadReckoning reckoning;
    std::array<Signal, 6> pose;
    Signal stale, in_world;
    std::vector<std::array<Signal, 3>> wheels;  // steer, spin, travel
    double last_s = 0.0;
  };

  Cab enter(const EntityState& s) {
    const std::string p = "peer/" + s.cab_id + "/";
    Cab c;
    const char* names[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
    for (int k = 0; k < 6; ++k) c.pose[k] = table_.add(p + names[k]);
    c.stale = table_.add(p + "stale");
    c.in_world = table_.add(p + "in_world");
    for (std::size_t i = 0; i < s.wheels.size(); ++i) {
      const std::string wp = p + "wheel/" + std::to_string(i) + "/";
      c.wheels.push_back({table_.add(wp + "steer"), table_.add(wp + "spin"), table_.add(wp + "travel")});
    }
    const bool known = classroom::check_cab_id(s.vehicle_kind).empty() &&
                       std::filesystem::is_regular_file(resolve_content_path("content/vehicles/" + s.vehicle_kind + ".toml"));
    remote_.add({"peer/" + s.cab_id, s.vehicle_kind, s.wheels.size(), known});
    return c;
  }

  SignalTable& table_;
  RemoteVehicles& remote_;
  std::map<std::string, Cab> cabs_;
};

// Waits for the cab's session record (reliable, transient local: there however late the IG
// joins) and returns it.
classroom::SessionRecord wait_for_cab(classroom::ClassroomLink& link, const IgOptions& o) {
  const auto until = Clock::now() + std::chrono::duration<double>(o.wait_s);
  while (Clock::now() < until) {
    for (const auto& r : link.take_session_records())
      if (r.sample.cab_id == o.cab_id && classroom::check(r.sample).empty() && r.sample.state != "ended") return r.sample;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  throw InputError("no cab '" + o.cab_id + "' in classroom '" + o.classroom + "' (DDS domain " + std::to_string(o.domain) +
                   ") within " + std::to_string(o.wait_s) + " s");
}

class ImageGenerator {
public:
  ImageGenerator(const IgOptions& o, classroom::ClassroomLink& link, const classroom::SessionRecord& record)
      : o_(o), link_(link), session_(std::make_unique<session::Session>(session_options(record))), others_(table_, remote_) {
    session::Session& s = *session_;
    render::vehicle_scene(s, wheels_, body_);
    objects_ = render::render_objects(s);
    own_.emplace(table_, s.signals(), objects_.size(), wheels_.size());
    reader_.emplace(table_, objects_.size(), wheels_, false, remote_, render::vehicle_model_of);
    const calibration::CabDef cab = chosen_screens(calibration::load_cab(resolve_content_path("calibration/cab.toml")), o.screens);
    const auto& head = s.vehicle().def().chassis.driver_head_m;
    drawer_.emplace(render::ViewKind::driver, render::ViewRig{}, body_, Eigen::Vector3d(head[0], head[1], head[2]));
    colours_ = render::material_colours(s);
    make_renderer(cab);
    renderer_->set_terrain(s.terrain().heightmap(), colours_ ? &*colours_ : nullptr);
    // The ruts where the cab's session starts them (none: the cab does not publish the tiles it
    // changes yet).
    renderer_->set_deformation(s.terrain().deformation());
    renderer_->set_objects(objects_);
    renderer_->set_wheels(wheels_);
    renderer_->set_vehicle_body(body_);
    if (!o.frames.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(o.frames, ec);
      if (ec) throw RuntimeFailure("cannot create frame directory " + o.frames.string() + ": " + ec.message());
    }
    if (!o.frame_log.empty()) {
      log_.open(o.frame_log);
      if (!log_) throw RuntimeFailure("cannot write " + o.frame_log.string());
      log_ << "frame_unix_ns,time_s,sample_time_s,sample_sent_unix_ns\n";
    }
  }

  std::int64_t run() {
    const Clock::time_point t0 = Clock::now();
    std::optional<Clock::time_point> first;
    Clock::time_point next_display = t0;
    const auto display_period = std::chrono::duration<double>(1.0 / o_.display_fps);
    while (true) {
      take_samples();
      if (have_latest_ && !first) first = Clock::now();
      if (first && o_.duration_s && seconds_since(*first) >= *o_.duration_s) break;
      if (ended_ || (have_latest_ && seconds_since(latest_arrival_) > kGoneAfterS)) break;
      if (!first && seconds_since(t0) > o_.wait_s)
        throw InputError("cab '" + o_.cab_id + "' sent no entity state within " + std::to_string(o_.wait_s) + " s");
      if (o_.display != "none" && have_latest_ && Clock::now() >= next_display) {
        show(wall_s(classroom::unix_now_ns()));
        next_display += std::chrono::duration_cast<Clock::duration>(display_period);
        if (next_display < Clock::now()) next_display = Clock::now();  // a slow frame: no burst to catch up
        if (windows_ && windows_->closed()) break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return frames_;
  }

private:
  session::SessionOptions session_options(const classroom::SessionRecord& r) {
    session::SessionOptions so;
    so.scenario_file = scenario_file(r);
    // The cab's vehicle, for its body, wheels and eye (the scenario's own when this installation lacks it).
    const std::filesystem::path vehicle = resolve_content_path("content/vehicles/" + r.vehicle_kind + ".toml");
    if (classroom::check_cab_id(r.vehicle_kind).empty() && std::filesystem::is_regular_file(vehicle)) so.vehicle_file = vehicle;
    so.fast = true;
    so.quiet = true;
    if (!o_.quiet)
      std::cerr << "cabsim: ig: cab '" << r.cab_id << "' drives '" << r.vehicle_kind << "' on " << so.scenario_file.string() << "\n";
    return so;
  }

  void make_renderer(const calibration::CabDef& cab) {
    if (o_.display == "window" || o_.display == "windows") {
      const int w = o_.display_size.at(0), h = o_.display_size.at(1);
      windows_ = std::make_unique<render::WindowTargets>(render::open_windows(
          cab, o_.display == "window" ? render::WindowLayout::one_window : render::WindowLayout::window_per_screen, "", w, h,
          true));
      renderer_ = std::make_unique<render::ChannelRenderer>(cab, w, h, render::SceneSettings{}, windows_.get());
    } else {
      renderer_ = std::make_unique<render::ChannelRenderer>(cab, o_.frame_width, o_.frame_height);
    }
  }

  // The samples that arrived: the own cab's in order (each one a snapshot; every Nth a frame),
  // the others' into their dead reckoning.
  // The wall clock as the other cabs' dead reckoning counts it.
  double wall_s(std::int64_t unix_ns) {
    if (!wall_base_ns_) wall_base_ns_ = unix_ns;
    return static_cast<double>(unix_ns - *wall_base_ns_) * 1e-9;
  }

  void take_samples() {
    std::vector<classroom::Received<EntityState>> own;
    for (auto& r : link_.take_entity_states()) {
      if (!classroom::check(r.sample).empty()) {
        ++dropped_;
        continue;
      }
      if (r.sample.cab_id == o_.cab_id)
        own.push_back(std::move(r));
      else
        others_.apply(r, wall_s(r.received_unix_ns));
    }
    for (const auto& r : link_.take_session_records())
      if (r.sample.cab_id == o_.cab_id && r.sample.state == "ended") ended_ = true;
    std::sort(own.begin(), own.end(), [](const auto& a, const auto& b) { return a.sample.sample_number < b.sample.sample_number; });
    for (const auto& r : own) {
      if (have_latest_ && r.sample.sample_number <= latest_sample_.sample_number) continue;  // a late duplicate
      step(r.sample);
    }
  }

  void step(const EntityState& s) {
    own_->set(s);
    others_.publish(wall_s(s.sent_unix_ns));
    // The wheels' spin integrated over the samples' times, as the cab's render integrates it over its steps.
    const double dt = have_latest_ ? s.time_s - latest_sample_.time_s : 0.0;
    reader_->advance({static_cast<std::int64_t>(s.sample_number + 1), s.time_s, std::max(dt, 0.0)});
    previous_ = latest_;
    reader_->read(s.time_s, latest_);
    if (!have_latest_) previous_ = latest_;
    latest_sample_ = s;
    have_latest_ = true;
    latest_arrival_ = Clock::now();
    if (!o_.frames.empty() && (s.sample_number + 1) % static_cast<std::uint64_t>(o_.frame_every) == 0) write_frame(latest_, s);
  }

  // The frame of one sample, at exactly its time: the same instant on every IG.
  void write_frame(const render::SceneState& state, const EntityState& s) {
    drawer_->draw(*renderer_, state);
    char name[64];
    for (const render::ChannelImage& image : renderer_->images()) {
      std::snprintf(name, sizeof name, "frame_t%010.4f_", s.time_s);
      render::write_png(o_.frames / (name + image.name + ".png"), image);
    }
    note_frame(s.time_s, s);
  }

  // The live display: the newest sample's time less one sample period, plus the wall time since
  // it arrived (at most one period), between the two newest samples.
  void show(double now_s) {
    others_.publish(now_s);
    const double period = std::max(latest_.time_s - previous_.time_s, 0.0);
    const double render_time = latest_.time_s - period + std::clamp(seconds_since(latest_arrival_), 0.0, period);
    render::SceneState s = render::interpolate(previous_, latest_, render_time);
    reader_->read(render_time, now_);  // the other cabs as dead reckoning has them now
    s.remotes = now_.remotes;
    s.remote_models = now_.remote_models;
    drawer_->draw(*renderer_, s);
    note_frame(render_time, latest_sample_);
  }

  void note_frame(double time_s, const EntityState& from) {
    ++frames_;
    if (log_.is_open())
      log_ << classroom::unix_now_ns() << ',' << time_s << ',' << from.time_s << ',' << from.sent_unix_ns << '\n';
  }

  IgOptions o_;
  classroom::ClassroomLink& link_;
  std::unique_ptr<session::Session> session_;
  SignalTable table_;
  RemoteVehicles remote_;
  OtherCabs others_;
  std::vector<render::WheelDef> wheels_;
  render::VehicleBody body_;
  std::vector<render::SceneObject> objects_;
  std::optional<terrain::RgbImage> colours_;
  std::optional<OwnSignals> own_;
  std::optional<render::SceneStateReader> reader_;
  std::optional<render::SceneDrawer> drawer_;
  std::unique_ptr<render::WindowTargets> windows_;
  std::unique_ptr<render::ChannelRenderer> renderer_;
  render::SceneState previous_, latest_, now_;
  EntityState latest_sample_;
  bool have_latest_ = false, ended_ = false;
  Clock::time_point latest_arrival_;
  std::int64_t frames_ = 0;
  std::uint64_t dropped_ = 0;
  std::ofstream log_;
  std::optional<std::int64_t> wall_base_ns_;
};
}  // namespace

std::int64_t run_image_generator(const IgOptions& o) {
  if (o.frame_every < 1) throw InputError("--frame-every " + std::to_string(o.frame_every) + " is out of range; allowed >= 1");
  if (!o.frames.empty() && (o.display == "window" || o.display == "windows"))
    throw InputError("--frames is drawn offscreen: use it with --display none or offscreen, not " + o.display);
  if (std::string why = classroom::check_cab_id(o.cab_id); !why.empty()) throw InputError("--cab: " + why);
  chosen_screens(calibration::load_cab(resolve_content_path("calibration/cab.toml")), o.screens);  // before any wait
  std::unique_ptr<classroom::ClassroomLink> link;
  try {
    link = std::make_unique<classroom::ClassroomLink>(classroom::LinkOptions{o.classroom, o.domain, kStateHistory});
  } catch (const classroom::LinkError& e) {
    throw RuntimeFailure(e.what());
  }
  const classroom::SessionRecord record = wait_for_cab(*link, o);
  ImageGenerator ig(o, *link, record);
  return ig.run();
}

}  // namespace cabsim::ig
