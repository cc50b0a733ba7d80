#include "sim/console/console_review.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <vector>

#include <toml++/toml.h>

#include "sim/console/console_map.hpp"
#include "sim/core/config.hpp"
#include "sim/core/driver_input.hpp"
#include "sim/core/error.hpp"
#include "sim/session/exercise.hpp"
#include "sim/session/recording.hpp"
#include "sim/session/session.hpp"

namespace cabsim::console {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr std::size_t kMaxKept = 4;  // reviews kept in memory (each a few MB at most)
const std::vector<std::string> kColumns = {"t", "x", "y", "yaw", "speed", "rpm", "gear", "throttle", "brake", "steer", "clutch"};

json event(const char* kind, double t0, double t1, double x, double y, std::string what) {
  return {{"kind", kind}, {"t_start", t0}, {"t_end", t1}, {"x", x}, {"y", y}, {"what", std::move(what)}};
}

std::string fixed(double v, int digits) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// An interval condition (off the road, e-stop on) turned into events, with a minimum length.
struct IntervalMark {
  const char* kind;
  double min_s;
  bool on = false;
  double t0 = 0.0, x0 = 0.0, y0 = 0.0;
  void update(bool now, double t, double x, double y, const std::string& what, json& events) {
    if (now && !on) {
      on = true;
      t0 = t, x0 = x, y0 = y;
    } else if (!now && on) {
      close(t, what, events);
    }
  }
  void close(double t, const std::string& what, json& events) {
    if (on && t - t0 >= min_s - 1e-9) events.push_back(event(kind, t0, t, x0, y0, what));
    on = false;
  }
};

// Watches every external step of the replay: samples the key signals and marks the events.
class ReviewProbe final : public Component {
public:
  ReviewProbe(const SignalTable& s, const terrain::SurfaceTable& surfaces, const ReviewOptions& o,
              session::Session& session, const std::atomic<bool>* cancel, std::atomic<double>* progress,
              std::int64_t total_steps)
      : s_(s), o_(o), session_(session), cancel_(cancel), progress_(progress), total_steps_(total_steps) {
    for (const char* n : {"vehicle/x", "vehicle/y", "vehicle/yaw", "vehicle/speed", "engine/rpm", "driveline/gear",
                          "input/throttle", "input/brake", "input/steer", "input/clutch"})
      columns_.push_back(s.resolve(n));
    impact_ = s.find("vehicle/impact_impulse_ns");
    running_ = s.find("engine/running");
    buttons_ = s.find("input/buttons");
    estop_ = s.find("session/estop");
    engine_failure_ = s.find("fault/engine_failure");
    throttle_stuck_ = s.find("fault/throttle_stuck");
    brake_fade_ = s.find("fault/brake_fade");
    puncture_ = s.find("fault/puncture_wheel");
    for (int i = 0;; ++i) {
      const auto id = s.find("wheel/" + std::to_string(i) + "/surface");
      if (!id) break;
      wheel_surface_.push_back(*id);
    }
    for (const auto& surface : surfaces.all()) road_.push_back(surface.paved);
  }

  void on_external_step(const StepContext& ctx) override {
    const double t = ctx.time_s, x = s_.value(columns_[0]), y = s_.value(columns_[1]);
    if (t + 1e-9 >= next_sample_t_) {
      json row = json::array({t});
      for (SignalId id : columns_) row.push_back(std::isfinite(s_.value(id)) ? json(s_.value(id)) : json(nullptr));
      samples_.push_back(std::move(row));
      next_sample_t_ += o_.sample_interval_s;
    }
    mark_off_road(t, x, y);
    mark_collision(t, x, y);
    mark_faults(t, x, y);
    mark_stall(t, x, y);
    if (estop_) estop_mark_.update(s_.value(*estop_) != 0.0, t, x, y, "e-stop", events_);
    last_t_ = t;
    if (progress_ && total_steps_ > 0) progress_->store(static_cast<double>(ctx.step + 1) / static_cast<double>(total_steps_));
    if (cancel_ && cancel_->load()) session_.request_stop();
  }

  // Closes the intervals still open at the end.
  void finish() {
    off_road_.close(last_t_, "off the road", events_);
    estop_mark_.close(last_t_, "e-stop", events_);
    for (FaultMark& f : faults_) f.mark.close(last_t_, f.what, events_);
  }
  json& samples() { return samples_; }
  json& events() { return events_; }

private:
  void mark_off_road(double t, double x, double y) {
    if (wheel_surface_.empty() || road_.empty()) return;
    std::size_t off = 0;
    for (SignalId id : wheel_surface_) {
      const auto k = static_cast<std::size_t>(std::max(0.0, s_.value(id)));
      if (k >= road_.size() || !road_[k]) ++off;
    }
    off_road_.update(2 * off >= wheel_surface_.size(), t, x, y, "off the road", events_);
  }
  void mark_collision(double t, double x, double y) {
    if (!impact_) return;
    const double j = s_.value(*impact_);
    if (j > o_.collision_impulse_ns) {
      if (!in_contact_) {
        events_.push_back(event("collision", t, t, x, y, ""));
        in_contact_ = true;
        peak_ = 0.0;
      }
      peak_ = std::max(peak_, j);
      events_.back()["what"] = "impact " + fixed(peak_, 0) + " N s";
    } else {
      in_contact_ = false;
    }
  }
  // Each injected fault (by the instructor or the exercise) as what it is, while it is set.
  struct FaultMark {
    IntervalMark mark{"fault", 0.0};
    std::string what;
  };
  void mark_fault(std::size_t i, bool on, double t, double x, double y, const std::string& what) {
    if (faults_.size() <= i) faults_.resize(i + 1);
    if (on && !faults_[i].mark.on) faults_[i].what = what;  // in the words of when it began
    faults_[i].mark.update(on, t, x, y, faults_[i].what, events_);
  }
  void mark_faults(double t, double x, double y) {
    if (engine_failure_) mark_fault(0, s_.value(*engine_failure_) != 0.0, t, x, y, "engine failure (injected fault)");
    if (throttle_stuck_) {
      const double v = s_.value(*throttle_stuck_);
      mark_fault(1, v > 0.0, t, x, y, "throttle stuck at " + fixed(100.0 * v, 0) + " % (injected fault)");
    }
    if (brake_fade_) {
      const double v = s_.value(*brake_fade_);
      mark_fault(2, v > 0.0, t, x, y, "brake fade: " + fixed(100.0 * v, 0) + " % of the brake torque lost (injected fault)");
    }
    if (puncture_) {
      const double w = s_.value(*puncture_);
      mark_fault(3, w >= 0.0, t, x, y, "puncture of wheel " + fixed(w, 0) + " (" + wheel_words(static_cast<int>(w)) + ", injected fault)");
    }
  }
  static std::string wheel_words(int i) {
    const int axle = i / 2;
    const std::string side = i % 2 ? "right" : "left";
    return axle == 0 ? "front " + side : "axle " + std::to_string(axle + 1) + " " + side;
  }
  // An engine that stops while the ignition is on stalled, unless an engine failure was injected:
  // that is marked as the fault, not as the driver's stall.
  void mark_stall(double t, double x, double y) {
    if (!running_) return;
    const bool running = s_.value(*running_) != 0.0;
    const bool ignition =
        !buttons_ || (static_cast<std::uint32_t>(s_.value(*buttons_)) & static_cast<std::uint32_t>(CabButton::ignition)) != 0;
    const bool failed = engine_failure_ && s_.value(*engine_failure_) != 0.0;
    if (was_running_ && !running && ignition && !failed) events_.push_back(event("stall", t, t, x, y, "engine stalled"));
    was_running_ = running;
  }

  const SignalTable& s_;
  const ReviewOptions& o_;
  session::Session& session_;
  const std::atomic<bool>* cancel_;
  std::atomic<double>* progress_;
  std::int64_t total_steps_;
  std::vector<SignalId> columns_, wheel_surface_;
  std::vector<bool> road_;
  std::optional<SignalId> impact_, running_, buttons_, estop_, engine_failure_, throttle_stuck_, brake_fade_, puncture_;
  std::vector<FaultMark> faults_;
  IntervalMark off_road_{"off_road", o_.min_event_s};
  IntervalMark estop_mark_{"estop", 0.0};
  bool in_contact_ = false, was_running_ = false;
  double peak_ = 0.0, next_sample_t_ = 0.0, last_t_ = 0.0;
  json samples_ = json::array(), events_ = json::array();
};

// The lowest speed limit of the exercise that holds everywhere (a [[score]] of kind speed_limit
// without a zone), or nullopt. Zoned limits are marked by the exercise's own scoring events.
std::optional<double> exercise_speed_limit(const json& header) {
  if (!header.contains("exercise")) return std::nullopt;
  try {
    const TomlDocument doc = session::document_from(header["exercise"]);
    std::optional<double> limit;
    if (const toml::array* scores = (*doc.root)["score"].as_array()) {
      for (const auto& node : *scores) {
        const toml::table* t = node.as_table();
        if (!t || t->get("zone") || (*t)["kind"].value_or(std::string()) != "speed_limit") continue;
        if (const auto v = (*t)["limit_mps"].value<double>()) limit = limit ? std::min(*limit, *v) : *v;
      }
    }
    return limit;
  } catch (const std::exception&) {  // the exercise's own loader reports a bad file
    return std::nullopt;
  }
}

// Scoring events the recording carries (chunks other than set and reload with a criterion),
// with the step turned into time.
json recorded_scoring(const session::Recording& rec, double dt) {
  json out = json::array();
  for (const auto& e : rec.events) {
    if (e.type == session::ChunkType::set || e.type == session::ChunkType::reload || !e.body.is_object()) continue;
    if (!e.body.contains("criterion") && !e.body.contains("penalty")) continue;
    const double t = e.body.contains("t") && e.body["t"].is_number() ? e.body["t"].get<double>() : e.step * dt;
    std::string what = e.body.value("what", std::string());
    if (e.body.contains("penalty") && e.body["penalty"].is_number())
      what += " (-" + fixed(e.body["penalty"].get<double>(), 0) + ")";
    out.push_back(event("scoring", t, t, e.body.value("x", 0.0), e.body.value("y", 0.0), what));
  }
  return out;
}

// A write from outside the simulation in words, or "" for one the review marks otherwise (faults
// and the e-stop have marks of their own) or does not show.
std::string action_words(const std::string& signal, double value) {
  auto tail = [&](std::size_t from) {
    std::string n = signal.substr(from);
    std::string unit;
    if (const auto u = n.rfind('_'); u != std::string::npos && n.size() - u <= 3) unit = n.substr(u + 1), n.resize(u);
    std::replace(n.begin(), n.end(), '_', ' ');
    return n + " " + fixed(value, value == std::floor(value) ? 0 : 2) + (unit.empty() ? "" : " " + unit);
  };
  if (signal == "session/paused") return value != 0.0 ? "paused" : "resumed";
  if (signal.rfind("weather/", 0) == 0) return "weather: " + tail(8);
  if (signal.rfind("light/", 0) == 0 || signal.rfind("environment/", 0) == 0) return tail(signal.find('/') + 1);
  if (signal.rfind("surface/", 0) == 0 && signal.size() > 17 && signal.substr(signal.size() - 9) == "/mu_scale")
    return "friction of " + signal.substr(8, signal.size() - 17) + " scaled to " + fixed(value, 2);
  if (signal == "log/enabled") return value != 0.0 ? "logging on" : "logging off";
  return {};
}

// What was done to the session from outside it (the console's writes and tuning, an exercise's
// scripted sets): the set and reload chunks of the recording, at their step.
json recorded_actions(const session::Recording& rec, double dt) {
  json out = json::array();
  for (const auto& e : rec.events) {
    const double t = static_cast<double>(e.step) * dt;
    if (e.type == session::ChunkType::reload) {
      const std::string name = e.body.is_object() ? e.body.value("name", std::string("vehicle")) : std::string("vehicle");
      out.push_back(event("action", t, t, 0.0, 0.0, name + " parameters changed during the session (reloaded)"));
      continue;
    }
    if (e.type != session::ChunkType::set || !e.body.is_object() || !e.body.contains("signal") || !e.body["signal"].is_string() ||
        !e.body.contains("value") || !e.body["value"].is_number())
      continue;
    const std::string what = action_words(e.body["signal"].get<std::string>(), e.body["value"].get<double>());
    if (!what.empty()) out.push_back(event("action", t, t, 0.0, 0.0, what));
  }
  return out;
}

json scoring_json(const std::vector<session::ScoringEvent>& events) {
  json out = json::array();
  for (const auto& e : events)
    out.push_back(event("scoring", e.t, e.t, e.x, e.y, e.what + " (-" + fixed(e.penalty, 0) + ")"));
  return out;
}

void sort_events(json& events) {
  std::sort(events.begin(), events.end(),
            [](const json& a, const json& b) { return a["t_start"].get<double>() < b["t_start"].get<double>(); });
}

}  // namespace

json list_recordings(const fs::path& dir) {
  json out = json::array();
  std::error_code ec;
  if (dir.empty() || !fs::is_directory(dir, ec)) return out;
  struct Item {
    std::string name;
    std::uintmax_t bytes;
    double modified;
  };
  std::vector<Item> items;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path& p = it->path();
    if (p.extension() != ".cbrec" || !it->is_regular_file(ec) || !recording_path(dir, p.filename().string())) continue;
    const auto bytes = it->file_size(ec);
    const auto mtime = it->last_write_time(ec);
    // file_time to Unix time through "now" on both clocks (no clock_cast in GCC 12).
    const auto sys = std::chrono::system_clock::now() +
                     std::chrono::duration_cast<std::chrono::system_clock::duration>(mtime - fs::file_time_type::clock::now());
    items.push_back({p.filename().string(), bytes, std::chrono::duration<double>(sys.time_since_epoch()).count()});
  }
  std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) {
    return a.modified != b.modified ? a.modified > b.modified : a.name < b.name;
  });
  for (const auto& i : items) out.push_back({{"name", i.name}, {"bytes", i.bytes}, {"modified_unix_s", i.modified}});
  return out;
}

std::optional<fs::path> recording_path(const fs::path& dir, std::string_view name) {
  if (name.empty() || name.size() > 200 || name.front() == '.') return std::nullopt;
  if (name.find_first_of(std::string_view("/\\\0", 3)) != std::string_view::npos) return std::nullopt;
  constexpr std::string_view ext = ".cbrec";
  if (name.size() <= ext.size() || name.substr(name.size() - ext.size()) != ext) return std::nullopt;
  return dir / std::string(name);
}

json review_recording(const fs::path& file, const ReviewOptions& o, const std::atomic<bool>* cancel,
                      std::atomic<double>* progress) {
  std::error_code ec;
  const auto bytes = fs::file_size(file, ec);
  if (ec) throw InputError(file.string(), 0, 0, "cannot read the recording");
  if (bytes > o.max_file_bytes)
    throw InputError(file.string(), 0, 0,
                     "recording of " + std::to_string(bytes) + " bytes is too big to review (at most " +
                         std::to_string(o.max_file_bytes) + ")");
  const session::Recording rec = session::read_recording(file);
  session::SessionOptions so;
  so.fast = true;
  so.quiet = true;
  session::Session s(rec, so);
  const std::vector<std::string> surfaces = s.terrain().surfaces().names();
  const double dt = s.manager().clock().external_step_s();
  auto& probe = s.manager().add_component<ReviewProbe>(s.signals(), s.terrain().surfaces(), o, s, cancel, progress,
                                                       static_cast<std::int64_t>(rec.inputs.size()));
  json scoring = recorded_scoring(rec, dt);
  // The exercise re-scored by the session's own path (it knows the scenario's objects and routes
  // the exercise names): the replay is the session bit for bit, so its score is the run's, with
  // penalties or without. Its events are shown where the recording carries none.
  session::ExerciseComponent* exercise = nullptr;
  if (rec.header.contains("exercise")) exercise = &s.add_exercise(rec.header["exercise"]);
  json map = terrain_map_json(s.terrain());  // the recording's own terrain, whatever the console runs now
  const json summary = s.run();
  probe.finish();
  json events = std::move(probe.events());
  if (exercise && scoring.empty()) scoring = scoring_json(exercise->scoring_events());
  for (auto& e : scoring) events.push_back(std::move(e));
  for (auto& e : recorded_actions(rec, dt)) {  // where the vehicle was then: the last sample before
    const json& samples = probe.samples();
    const double t = e["t_start"].get<double>();
    auto it = std::upper_bound(samples.begin(), samples.end(), t,
                               [](double v, const json& row) { return v + 1e-9 < row[0].get<double>(); });
    if (it != samples.begin()) {
      const json& row = *std::prev(it);
      if (row[1].is_number() && row[2].is_number()) e["x"] = row[1], e["y"] = row[2];
    }
    events.push_back(std::move(e));
  }
  sort_events(events);
  const auto limit = exercise_speed_limit(rec.header);
  json out = {{"name", file.filename().string()},
              {"scenario", s.scenario().title},
              {"vehicle", s.vehicle().def().name},
              {"duration_s", summary.value("sim_time_s", 0.0)},
              {"complete", rec.complete},
              {"damage", rec.damage},
              {"cancelled", cancel && cancel->load()},
              {"sample_interval_s", o.sample_interval_s},
              {"columns", kColumns},
              {"samples", std::move(probe.samples())},
              {"events", std::move(events)},
              {"speed_limit_mps", limit ? json(*limit) : json(nullptr)},
              {"default_speed_limit_mps", o.default_speed_limit_mps},
              {"surface_names", surfaces},
              {"map", std::move(map)}};
  if (exercise)
    out["exercise"] = {{"title", exercise->def().title},
                       {"score", exercise->score()},
                       {"start_score", exercise->def().start_score},
                       {"pass_mark", exercise->def().pass_mark},
                       {"passed", exercise->passed()},
                       {"completed", exercise->completed()},
                       {"penalties", exercise->scoring_events().size()}};
  return out;
}

json speeding_events(const json& review, double limit_mps, double min_event_s) {
  json events = json::array();
  IntervalMark mark{"speeding", min_event_s};
  const auto& samples = review.at("samples");
  double peak = 0.0, last_t = 0.0;
  const std::string what_prefix = "over " + fixed(limit_mps * 3.6, 0) + " km/h";
  for (const auto& row : samples) {
    const double t = row[0].get<double>();
    const double v = row[4].is_number() ? std::fabs(row[4].get<double>()) : 0.0;
    const bool over = v > limit_mps;
    if (over && !mark.on) peak = 0.0;
    if (over) peak = std::max(peak, v);
    mark.update(over, t, row[1].is_number() ? row[1].get<double>() : 0.0, row[2].is_number() ? row[2].get<double>() : 0.0,
                what_prefix + ", up to " + fixed(peak * 3.6, 0) + " km/h", events);
    last_t = t;
  }
  mark.close(last_t, what_prefix + ", up to " + fixed(peak * 3.6, 0) + " km/h", events);
  return events;
}

ReviewService::ReviewService(fs::path dir, ReviewOptions options) : dir_(std::move(dir)), options_(options) {
  worker_ = std::thread([this] { work(); });
}

ReviewService::~ReviewService() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  cancel_.store(true);
  wake_.notify_all();
  if (worker_.joinable()) worker_.join();
}

ReviewService::Answer ReviewService::request(std::string_view name, double speed_limit_mps, const std::string& client) {
  const auto file = recording_path(dir_, name);
  if (!file) return {400, {{"error", "not a recording's name (a plain file name ending .cbrec)"}}, nullptr};
  std::error_code ec;
  if (dir_.empty() || !fs::is_regular_file(*file, ec)) return {404, {{"error", "no recording '" + std::string(name) + "'"}}, nullptr};
  const auto modified = fs::last_write_time(*file, ec);
  const auto bytes = fs::file_size(*file, ec);
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> lock(mutex_);
  auto found = entries_.find(std::string(name));
  const auto waiting = [this](const std::string* by) {
    return static_cast<std::size_t>(std::count_if(entries_.begin(), entries_.end(), [by](const auto& kv) {
      return kv.second.pending && (!by || kv.second.queued_by == *by);
    }));
  };
  const std::size_t pending = waiting(nullptr), mine = waiting(&client);
  const bool room = pending < kMaxPending && mine < kMaxPendingPerClient;
  if (found == entries_.end() && !room)
    return {503,
            {{"error", mine >= kMaxPendingPerClient
                           ? "you have " + std::to_string(mine) + " reviews waiting (at most " + std::to_string(kMaxPendingPerClient) +
                                 " a client); ask again when one is done"
                           : "the review queue is full (" + std::to_string(pending) + " recordings waiting); ask again later"}},
            nullptr};
  Entry& e = found != entries_.end() ? found->second : entries_[std::string(name)];
  e.used = ++uses_;
  const bool changed = e.modified != modified || e.bytes != bytes;
  // A recording still being written changes all the time: its review is redone at most every
  // kRereviewS, so that asking often does not keep the worker replaying it over and over.
  const bool due = !e.has_result || now - e.reviewed_at >= std::chrono::duration<double>(kRereviewS);
  if (changed && !e.pending && due && room) {  // new, or changed since: (re)review it
    e.modified = modified;
    e.bytes = bytes;
    e.pending = true;
    e.queued_by = client;
    e.progress->store(0.0);
    queue_.emplace_back(name);
    wake_.notify_one();
  }
  if (!e.has_result) return {202, {{"status", "running"}, {"progress", e.progress->load()}}, nullptr};
  if (e.failed) return {e.error_status, e.result, nullptr};
  return {200, {}, answer_text(e, speed_limit_mps, e.pending || changed)};
}

// The finished review with the speeding events for the limit, serialized once per (limit, stale).
std::shared_ptr<const std::string> ReviewService::answer_text(Entry& e, double speed_limit_mps, bool stale) const {
  const json& result = e.result;
  const auto exercise_limit = result.find("speed_limit_mps");  // find: [] on a const json must not miss
  const double limit = speed_limit_mps > 0                                                   ? speed_limit_mps
                       : exercise_limit != result.end() && exercise_limit->is_number() ? exercise_limit->get<double>()
                                                                                       : options_.default_speed_limit_mps;
  auto& cached = e.answers[{limit, stale}];
  if (cached) return cached;
  if (e.answers.size() > 16) {  // many limits asked for: keep memory bounded
    e.answers.clear();
    return answer_text(e, speed_limit_mps, stale);
  }
  json body = result;
  for (auto& s : speeding_events(body, limit, options_.min_event_s)) body["events"].push_back(std::move(s));
  sort_events(body["events"]);
  body["speed_limit_used_mps"] = limit;
  body["status"] = "done";
  body["stale"] = stale;  // a newer version of the file is being (or will be) reviewed
  cached = std::make_shared<const std::string>(body.dump(-1, ' ', false, json::error_handler_t::replace));
  return cached;
}

void ReviewService::work() {
  for (;;) {
    std::string name;
    std::shared_ptr<std::atomic<double>> progress;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      name = queue_.front();
      queue_.pop_front();
      progress = entries_[name].progress;
      ++replays_;
    }
    json result;
    int status = 200;
    try {
      result = review_recording(dir_ / name, options_, &cancel_, progress.get());
    } catch (const InputError& e) {
      result = {{"error", e.what()}};
      status = 422;
    } catch (const std::exception& e) {
      result = {{"error", std::string("review failed: ") + e.what()}};
      status = 500;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_) return;
    Entry& e = entries_[name];
    e.result = std::move(result);
    e.failed = status != 200;
    e.error_status = status;
    e.has_result = true;
    e.pending = false;
    e.reviewed_at = std::chrono::steady_clock::now();
    e.answers.clear();
    forget_old();
  }
}

void ReviewService::forget_old() {
  while (entries_.size() > kMaxKept) {
    auto oldest = entries_.end();
    for (auto it = entries_.begin(); it != entries_.end(); ++it)
      if (!it->second.pending && (oldest == entries_.end() || it->second.used < oldest->second.used)) oldest = it;
    if (oldest == entries_.end()) return;
    entries_.erase(oldest);
  }
}

}  // namespace cabsim::console
