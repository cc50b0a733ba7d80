#include "classroom/session_part.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <set>
#include <thread>
#include <tuple>

#include <CLI/CLI.hpp>

#include "classroom/dds_link.hpp"
#include "classroom/peers.hpp"
#include "sim/core/driver_input.hpp"
#include "sim/core/error.hpp"
#include "sim/core/paths.hpp"
#include "sim/session/exercise.hpp"
#include "sim/session/recording.hpp"
#include "sim/session/session.hpp"
#include "sim/vehicle/vehicle_def.hpp"

namespace cabsim::classroom {

namespace {
// A sample whose sender's clock is this far from ours gives no usable age: the machines' clocks
// are not synchronized (NTP), and the age is taken as zero rather than as nonsense.
constexpr double kClockSkewLimitS = 1.0;
// How often the session record goes out when nothing in it changes (reliable: keep it rare).
constexpr double kRecordEveryS = 1.0;
// Alarms: a cab that has not moved for this long while it should is stuck.
constexpr double kStuckAfterS = 20.0;
constexpr double kStuckBelowMps = 0.3;
// An impact this hard on the body (objects, another cab) raises the collision alarm for a while.
constexpr double kCollisionImpulseNs = 500.0;
constexpr double kCollisionAlarmHoldS = 5.0;
// Off route: farther than this from the scenario's course (the road the cab should be on).
constexpr double kOffRouteM = 8.0;
// An exercise's penalty raises its alarm for this long (speeding, off route, stuck, collision).
constexpr double kPenaltyAlarmHoldS = 5.0;

// The distance from (x, y) to a polyline (closed: its last point joins its first).
double distance_to_course(const std::vector<std::array<double, 2>>& c, bool closed, double x, double y) {
  double best = std::numeric_limits<double>::infinity();
  const std::size_t n = c.size();
  for (std::size_t i = 0; i + 1 < n + (closed ? 1 : 0); ++i) {
    const auto& a = c[i];
    const auto& b = c[(i + 1) % n];
    const double dx = b[0] - a[0], dy = b[1] - a[1], len2 = dx * dx + dy * dy;
    const double u = len2 > 0.0 ? std::clamp(((x - a[0]) * dx + (y - a[1]) * dy) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, std::hypot(x - (a[0] + u * dx), y - (a[1] + u * dy)));
  }
  return best;
}
// Between the starts of two cabs' slots: a long truck (10 m) and a gap.
constexpr double kSlotSpacingM = 15.0;

std::string default_cab_id() {
  char name[256] = {};
  if (gethostname(name, sizeof name - 1) != 0) return "cab";
  std::string id;
  for (char c : std::string(name)) {
    if (id.size() == kMaxCabIdLength) break;
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
    id += ok ? c : '-';
  }
  return id.empty() ? "cab" : id;
}

// A remote cab's body from its vehicle file in this installation's content; a kind this
// installation does not have gets the default box (and a note).
nlohmann::json peer_announcement(const std::string& id, const std::string& kind) {
  PeerBody body;
  if (check_cab_id(kind).empty()) {  // a plain name: no path can be smuggled in
    const std::filesystem::path file = resolve_content_path("content/vehicles/" + kind + ".toml");
    try {
      if (std::filesystem::is_regular_file(file)) {
        const vehicle::VehicleDef def = vehicle::load_vehicle_def(read_toml_file(file));
        body.size_m = def.chassis.body_size_m;
        body.offset_m = def.chassis.body_offset_m;
        body.wheels = static_cast<std::size_t>(def.wheel_count());
        body.known_kind = true;
      } else {
        std::cerr << "cabsim: classroom: cab '" << id << "' drives a vehicle this installation does not have ('" << kind
                  << "'); it is shown as the default body\n";
      }
    } catch (const InputError& e) {
      std::cerr << "cabsim: classroom: cab '" << id << "': " << e.what() << "; it is shown as the default body\n";
    }
  }
  return {{"id", id},
          {"vehicle", kind},
          {"size", body.size_m},
          {"offset", body.offset_m},
          {"wheels", body.wheels},
          {"known", body.known_kind}};
}

struct CabOptions {
  std::string classroom;
  std::string cab_id;
  unsigned domain = 0;
  int wait_for_cabs = 1;
  double wait_limit_s = 30.0;
};

// The run's side of the network, on the simulation thread: what arrived before a step, checked,
// as the JSON body the session records and the peer table applies.
class Arrivals {
public:
  Arrivals(ClassroomLink& link, std::string own_id, bool quiet) : link_(link), own_id_(std::move(own_id)), quiet_(quiet) {}

  nlohmann::json poll() {
    nlohmann::json fresh = nlohmann::json::array(), states = nlohmann::json::array();
    std::uint64_t dropped = 0;
    std::map<std::string, nlohmann::json> newest;  // one per cab a step: the latest that queued
    for (const Received<EntityState>& r : link_.take_entity_states()) {
      const EntityState& s = r.sample;
      std::string why = check(s);
      if (why.empty() && s.cab_id == own_id_) why = "another cab claims this cab's id";
      if (why.empty()) {
        const auto w = writers_.try_emplace(s.cab_id, r.writer).first;
        if (w->second != r.writer) why = "two cabs claim this id (the first one seen is kept)";
      }
      if (!why.empty()) {
        ++dropped;
        note_once(s.cab_id + ": " + why, "cabsim: classroom: dropped a sample of cab " + quoted(s.cab_id) + ": " + why +
                                             " (counted in the summary's classroom.samples_dropped)");
        continue;
      }
      if (announced_.insert(s.cab_id).second) fresh.push_back(peer_announcement(s.cab_id, s.vehicle_kind));
      nlohmann::json j = to_json(s);
      j["age_s"] = age_s(r);
      newest[s.cab_id] = std::move(j);
    }
    for (auto& [id, j] : newest) states.push_back(std::move(j));
    if (fresh.empty() && states.empty() && dropped == 0) return nullptr;
    nlohmann::json body = {{"states", std::move(states)}};
    if (!fresh.empty()) body["new"] = std::move(fresh);
    if (dropped) body["dropped"] = dropped;
    return body;
  }

  // Cabs already in the classroom when this one joins, from their session records (reliable and
  // transient local, so every cab's is there however late it joins): waits until `cabs` (this
  // one included) are known or the limit passes, and returns their announcements.
  nlohmann::json wait_for(int cabs, double limit_s) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit_s);
    bool said = false;
    while (static_cast<int>(announced_.size()) + 1 < cabs && std::chrono::steady_clock::now() < until) {
      if (!said && !quiet_) std::cerr << "cabsim: classroom: waiting for " << cabs << " cabs (up to " << limit_s << " s)\n";
      said = true;
      for (const Received<SessionRecord>& r : link_.take_session_records())
        if (check(r.sample).empty() && r.sample.cab_id != own_id_ && r.sample.state != "ended" &&
            announced_.insert(r.sample.cab_id).second)
          early_.push_back(peer_announcement(r.sample.cab_id, r.sample.vehicle_kind));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (static_cast<int>(announced_.size()) + 1 < cabs)
      std::cerr << "cabsim: classroom: " << announced_.size() + 1 << " of " << cabs << " cabs after " << limit_s
                << " s; starting anyway\n";
    return early_;
  }

private:
  static std::string quoted(const std::string& s) { return "'" + s.substr(0, 40) + "'"; }
  double age_s(const Received<EntityState>& r) {
    const double age = static_cast<double>(r.received_unix_ns - r.sample.sent_unix_ns) * 1e-9;
    if (std::abs(age) <= kClockSkewLimitS) return std::max(0.0, age);
    note_once("clock " + r.sample.cab_id, "cabsim: classroom: the clocks of this machine and cab " + quoted(r.sample.cab_id) +
                                              " differ by " + std::to_string(age) +
                                              " s; its samples are taken as new (synchronize the clocks: NTP)");
    return 0.0;
  }
  void note_once(const std::string& key, const std::string& line) {
    if (noted_.insert(key).second) std::cerr << line << "\n";
  }
  ClassroomLink& link_;
  std::string own_id_;
  bool quiet_;
  std::map<std::string, std::uint64_t> writers_;
  std::set<std::string> announced_;
  std::set<std::string> noted_;
  nlohmann::json early_ = nlohmann::json::array();
};

// The cab's own side, each external step: its entity state out, its session record when it
// changes (and every second), new scoring events, and the station's commands in. A command
// becomes a request on the session (recorded, so a replay pauses or stops where the run did).
class CabPublisher final : public Component {
public:
  CabPublisher(session::Session& s, ClassroomLink& link, std::string cab_id, PeerTable& peers)
      : session_(s), link_(link), id_(std::move(cab_id)), kind_(s.vehicle_kind()), peers_(peers) {
    const SignalTable& t = s.signals();
    for (const char* n : {"vehicle/x", "vehicle/y", "vehicle/z", "vehicle/roll", "vehicle/pitch", "vehicle/yaw", "vehicle/vx",
                          "vehicle/vy", "vehicle/vz", "vehicle/p", "vehicle/q", "vehicle/r", "vehicle/speed", "input/brake",
                          "lamp/indicator_left", "lamp/indicator_right", "session/paused", "session/estop",
                          "session/safe_state", "vehicle/impact_impulse_ns", "classroom/collision", "engine/rpm",
                          "input/throttle", "input/buttons", "weather/visibility_m", "weather/time_of_day_h"})
      ids_.push_back(t.resolve(n));
    for (int w = 0;; ++w) {
      const auto steer = t.find("wheel/" + std::to_string(w) + "/steer");
      if (!steer) break;
      wheels_.push_back({*steer, t.resolve("wheel/" + std::to_string(w) + "/omega"),
                         t.resolve("wheel/" + std::to_string(w) + "/compression")});
    }
    for (std::size_t k = 0; k < kMaxObjects; ++k) {  // the scenario's objects, for the image generators
      const std::string p = "object/" + std::to_string(k) + "/";
      const auto x = t.find(p + "x");
      if (!x) break;
      objects_.push_back({*x, t.resolve(p + "y"), t.resolve(p + "z"), t.resolve(p + "roll"), t.resolve(p + "pitch"),
                          t.resolve(p + "yaw"), t.resolve(p + "enabled")});
    }
  }

  void on_external_step(const StepContext& ctx) override {
    take_commands();
    publish_state(ctx);
    update_alarms(ctx);
    publish_record(ctx, false);
    publish_scoring();
  }
  void on_paused(const StepContext& ctx) override {
    take_commands();
    if (++paused_calls_ % 10 == 0) publish_state(ctx);  // not stale on the others' screens while paused
    publish_record(ctx, false);
  }
  void finish(const StepContext& ctx) {
    ended_ = true;
    publish_record(ctx, true);
  }
  // The session record now (its state, alarms or score changed, a second passed, or `force`).
  void publish_record(const StepContext& ctx, bool force);

private:
  enum { X, Y, Z, ROLL, PITCH, YAW, VX, VY, VZ, P, Q, R, SPEED, BRAKE, IND_L, IND_R, PAUSED, ESTOP, SAFE, IMPACT, COLLISION, RPM, THROTTLE, BUTTONS, VISIBILITY, TIME_OF_DAY };
  double v(int k) const { return session_.signals().value(ids_[static_cast<std::size_t>(k)]); }
  // The cab's headlight switch (CONTRACT's button bit 6) is what lights them: the lamps have no
  // model of their own yet.
  bool headlights_switched_on() const {
    DriverInput in;
    in.buttons = static_cast<std::uint16_t>(std::clamp(v(BUTTONS), 0.0, 65535.0));
    return in.pressed(CabButton::headlights);
  }

  void take_commands() {
    for (const Received<Command>& r : link_.take_commands()) {
      const Command& c = r.sample;
      if (!check(c).empty() || (c.target != "*" && c.target != id_)) continue;
      if (!done_.insert({r.writer, c.command_number}).second) continue;  // a station's command once
      if (c.action == "pause") session_.request_set("session/paused", 1.0);
      if (c.action == "resume") session_.request_set("session/paused", 0.0);
      if (c.action == "estop") session_.request_set("session/estop", 1.0);
      std::cerr << "cabsim: classroom: the instructor station: " << c.action << "\n";
    }
  }

  void publish_state(const StepContext& ctx) {
    EntityState s;
    s.cab_id = id_;
    s.sample_number = sample_number_++;
    s.vehicle_kind = kind_;
    s.time_s = ctx.time_s;
    s.position_m = {v(X), v(Y), v(Z)};
    s.attitude_rad = {v(ROLL), v(PITCH), v(YAW)};
    s.velocity_mps = {v(VX), v(VY), v(VZ)};
    s.angular_velocity_rad_s = {v(P), v(Q), v(R)};
    // The world acceleration from the velocity's change over the step (the vehicle publishes
    // specific force in its own frame; the receiver extrapolates in the world's).
    if (has_last_ && ctx.time_s > last_t_) {
      const double dt = ctx.time_s - last_t_;
      s.acceleration_mps2 = {(v(VX) - last_v_.x) / dt, (v(VY) - last_v_.y) / dt, (v(VZ) - last_v_.z) / dt};
    }
    last_v_ = s.velocity_mps;
    last_t_ = ctx.time_s;
    has_last_ = true;
    const SignalTable& t = session_.signals();
    for (const WheelIds& w : wheels_) s.wheels.push_back({t.value(w.steer), t.value(w.omega), t.value(w.travel)});
    s.lamps = (v(BRAKE) > 0.05 ? kLampBrake : 0u) | (v(IND_L) != 0.0 ? kLampIndicatorLeft : 0u) |
              (v(IND_R) != 0.0 ? kLampIndicatorRight : 0u) | (headlights_switched_on() ? kLampHeadlights : 0u);
    s.engine_rpm = std::clamp(v(RPM), 0.0, 20000.0);
    s.throttle = std::clamp(v(THROTTLE), 0.0, 1.0);
    s.visibility_m = v(VISIBILITY);
    s.time_of_day_h = v(TIME_OF_DAY);
    for (const ObjectIds& o : objects_)
      s.objects.push_back({{t.value(o.x), t.value(o.y), t.value(o.z)}, {t.value(o.roll), t.value(o.pitch), t.value(o.yaw)},
                           t.value(o.enabled) != 0.0});
    std::tie(s.contact_with, s.contact_impulse_ns) = peers_.take_contact();
    s.sent_unix_ns = unix_now_ns();
    if (check(s).empty()) link_.publish(s);  // a diverged vehicle's NaN never leaves the cab
  }

  void update_alarms(const StepContext& ctx) {
    const bool moving = std::abs(v(SPEED)) >= kStuckBelowMps;
    if (moving || v(PAUSED) != 0.0) still_since_ = ctx.time_s;
    if (v(IMPACT) > kCollisionImpulseNs || v(COLLISION) != 0.0) last_collision_ = ctx.time_s;
  }

  // What the instructor must look at now. From the cab's own state (stuck, collision, off the
  // scenario's course, e-stop, link lost) and from the exercise's penalties of the last seconds
  // (its speed limit: speeding; its lane departure: off route; its stuck and collision criteria).
  std::vector<std::string> alarms(double t) const {
    std::vector<std::string> a;
    auto add = [&a](const char* name) {
      if (std::find(a.begin(), a.end(), name) == a.end()) a.push_back(name);
    };
    if (t - still_since_ > kStuckAfterS) add("stuck");
    if (last_collision_ >= 0.0 && t - last_collision_ < kCollisionAlarmHoldS) add("collision");
    const auto& course = session_.scenario().course;
    if (course.size() >= 2 && distance_to_course(course, session_.scenario().course_closed, v(X), v(Y)) > kOffRouteM)
      add("off_route");
    if (const session::ExerciseComponent* e = session_.exercise())
      for (auto it = e->scoring_events().rbegin(); it != e->scoring_events().rend() && t - it->t < kPenaltyAlarmHoldS; ++it) {
        if (it->criterion == "speed_limit") add("speeding");
        if (it->criterion == "lane_departure") add("off_route");
        if (it->criterion == "stuck") add("stuck");
        if (it->criterion == "collision") add("collision");
      }
    if (v(ESTOP) != 0.0) add("estop");
    if (v(SAFE) != 0.0 && v(ESTOP) == 0.0) add("link_lost");
    return a;
  }

  void publish_scoring() {
    const session::ExerciseComponent* e = session_.exercise();
    if (!e) return;
    const auto& events = e->scoring_events();
    for (; scored_ < events.size(); ++scored_) {
      const session::ScoringEvent& in = events[scored_];
      ScoringEvent out;
      out.cab_id = id_;
      out.time_s = in.t;
      out.x_m = in.x;
      out.y_m = in.y;
      out.criterion = in.criterion;
      out.what = in.what;
      out.penalty = in.penalty;
      link_.publish(out);
    }
  }

  struct WheelIds {
    SignalId steer, omega, travel;
  };
  struct ObjectIds {
    SignalId x, y, z, roll, pitch, yaw, enabled;
  };
  std::vector<ObjectIds> objects_;
  session::Session& session_;
  ClassroomLink& link_;
  std::string id_, kind_;
  PeerTable& peers_;
  std::vector<SignalId> ids_;
  std::vector<WheelIds> wheels_;
  std::uint64_t sample_number_ = 0, paused_calls_ = 0;
  Vec3 last_v_;
  double last_t_ = 0.0;
  bool has_last_ = false, ended_ = false;
  double still_since_ = 0.0, last_collision_ = -1.0;
  SessionRecord last_;
  std::chrono::steady_clock::time_point last_sent_{};
  std::size_t scored_ = 0;
  std::set<std::pair<std::uint64_t, std::uint64_t>> done_;
};

void CabPublisher::publish_record(const StepContext& ctx, bool force) {
  const auto h_value = [this](const char* key) { return session_.recording_header().value(key, std::string()); };
  SessionRecord r;
  r.cab_id = id_;
  r.trainee = h_value("trainee");
  r.vehicle_kind = kind_;
  const nlohmann::json& h = session_.recording_header();
  const char* what = h.contains("exercise") ? "exercise" : "scenario";  // the exercise's name, else the scenario's
  r.exercise = std::filesystem::path(h.at(what).value("file", std::string())).stem().string();
  r.state = ended_ ? "ended" : v(ESTOP) != 0.0 ? "estop" : v(PAUSED) != 0.0 ? "paused" : v(SAFE) != 0.0 ? "safe_state" : "running";
  r.time_s = ctx.time_s;
  r.x_m = v(X);
  r.y_m = v(Y);
  r.yaw_rad = v(YAW);
  r.speed_mps = v(SPEED);
  r.score = session_.exercise() ? session_.exercise()->score() : 0.0;
  r.alarms = alarms(ctx.time_s);
  r.console_url = h_value("console_url");
  r.scenario = h.at("scenario").value("file", std::string());
  const auto now = std::chrono::steady_clock::now();
  const bool changed = r.state != last_.state || r.alarms != last_.alarms || r.score != last_.score;
  if (!force && !changed && now - last_sent_ < std::chrono::duration<double>(kRecordEveryS)) return;
  if (!check(r).empty()) return;
  link_.publish(r);
  last_ = r;
  last_sent_ = now;
}


double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

class ClassroomPart final : public session::SessionPart {
public:
  void add_options(CLI::App& run, CLI::App&) override {
    run.add_option("--classroom", options_.classroom, "Join the classroom NAME (Cyclone DDS; CYCLONEDDS_URI configures it)");
    run.add_option("--cab-id", options_.cab_id, "This cab's id in the classroom (default: the host name)");
    run.add_option("--dds-domain", options_.domain, "The classroom's DDS domain id")->check(CLI::Range(0u, 232u));
    run.add_option("--classroom-cabs", options_.wait_for_cabs,
                   "Before the first step, wait (up to --classroom-wait seconds) until this many cabs are in the classroom")
        ->check(CLI::Range(1, 64));
    run.add_option("--classroom-slot", slot_,
                   "This cab's place in the column: its start is SLOT x 15 m back along the scenario's course")
        ->check(CLI::Range(0, 63));
    run.add_option("--classroom-wait", options_.wait_limit_s, "The longest wait for --classroom-cabs (s)")
        ->check(CLI::Range(0.0, 600.0));
  }

  // Several cabs on one scenario start one behind the other, not inside each other.
  void prepare(session::SessionOptions& options, const session::SessionRequest& request) override {
    if (!request.replay() && !options_.classroom.empty()) options.start_behind_m = kSlotSpacingM * slot_;
  }

  void attach(session::Session& s, const session::SessionRequest& request, session::SessionOffers&) override {
    peers_ = nullptr;
    publisher_ = nullptr;
    if (request.replay()) {
      const nlohmann::json& h = request.replaying->header;
      if (h.contains("classroom")) attach_replay(s, h["classroom"]);
      return;
    }
    if (options_.classroom.empty()) return;
    if (options_.cab_id.empty()) options_.cab_id = default_cab_id();
    if (std::string why = check_cab_id(options_.cab_id); !why.empty()) throw InputError("--cab-id: " + why);
    if (options_.classroom.size() > 64 || options_.classroom.find_first_of(std::string("*?[]\\\0", 6)) != std::string::npos)
      throw InputError("--classroom: a classroom name is up to 64 characters, without * ? [ ] \\ (DDS partition wildcards)");
    try {
      if (!link_) link_ = std::make_unique<ClassroomLink>(LinkOptions{options_.classroom, options_.domain});
    } catch (const LinkError& e) {
      throw RuntimeFailure(e.what());
    }
    arrivals_ = std::make_unique<Arrivals>(*link_, options_.cab_id, s.options().quiet);
    add_peer_table(s, options_.cab_id, slot_);
    publisher_ = &s.manager().add_component<CabPublisher>(s, *link_, options_.cab_id, *peers_);
    publisher_->publish_record({0, 0.0, 0.0}, true);  // the others (and the station) know this cab is here
    const nlohmann::json early = arrivals_->wait_for(options_.wait_for_cabs, options_.wait_limit_s);
    peers_->apply({{"new", early}}, 0.0);
    s.annotate_recording("classroom", {{"name", options_.classroom},
                                       {"cab_id", options_.cab_id},
                                       {"domain", options_.domain},
                                       {"slot", slot_},
                                       {"peers_at_start", early}});
    s.add_arrivals("classroom", [this] { return arrivals_->poll(); }, apply_fn(s));
    add_summary(s, options_.classroom, options_.cab_id);
    if (!s.options().quiet)
      std::cerr << "cabsim: classroom '" << options_.classroom << "' (DDS domain " << options_.domain << ") as cab '"
                << options_.cab_id << "'\n";
  }

  void finish(session::Session& s, const session::SessionRequest&) override {
    if (publisher_) publisher_->finish({s.manager().external_steps(), s.manager().clock().time_s(), 0.0});
  }

private:
  void attach_replay(session::Session& s, const nlohmann::json& c) {
    try {
      add_peer_table(s, c.at("cab_id").get<std::string>(), c.value("slot", 0));
      peers_->apply({{"new", c.at("peers_at_start")}}, 0.0);
      s.add_arrivals("classroom", {}, apply_fn(s));
      add_summary(s, c.at("name").get<std::string>(), c.at("cab_id").get<std::string>());
    } catch (const nlohmann::json::exception& e) {
      throw InputError(std::string("recording header: classroom is malformed: ") + e.what());
    }
  }

  void add_peer_table(session::Session& s, const std::string& own_id, int slot) {
    PeerTableDef def;
    def.own_id = own_id;
    def.slot = slot;
    peers_ = &s.manager().add_game_actor<PeerTable>(def, s.physics(), s.vehicle().chassis(), s.signals(),
                                                s.manager().remote_vehicles());
  }

  std::function<void(const nlohmann::json&)> apply_fn(session::Session& s) {
    return [this, &s](const nlohmann::json& body) {
      try {
        peers_->apply(body, s.manager().clock().time_s());
      } catch (const nlohmann::json::exception& e) {
        std::cerr << "cabsim: error: classroom: a recorded arrival is malformed (" << e.what() << "); skipped\n";
      }
    };
  }

  void add_summary(session::Session& s, const std::string& name, const std::string& cab_id) {
    s.add_summary("classroom", [this, name, cab_id] {
      const std::vector<double>& ages = peers_->arrival_ages_s();
      return nlohmann::json{{"name", name},
                            {"cab_id", cab_id},
                            {"peers_seen", peers_->ids().size()},
                            {"peers", peers_->ids()},
                            {"samples_received", peers_->samples_applied()},
                            {"samples_dropped", peers_->samples_dropped()},
                            {"collisions", peers_->collisions()},
                            {"state_age_median_ms", percentile(ages, 0.5) * 1e3},
                            {"state_age_p99_ms", percentile(ages, 0.99) * 1e3}};
    });
  }

  CabOptions options_;
  int slot_ = 0;
  std::unique_ptr<ClassroomLink> link_;  // one for the command: a console's reset keeps the cab in the classroom
  std::unique_ptr<Arrivals> arrivals_;
  PeerTable* peers_ = nullptr;
  CabPublisher* publisher_ = nullptr;
};
}  // namespace

std::unique_ptr<session::SessionPart> make_session_part() { return std::make_unique<ClassroomPart>(); }

}  // namespace cabsim::classroom
