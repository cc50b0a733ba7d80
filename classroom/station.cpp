#include "classroom/station.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace cabsim::classroom {

using nlohmann::json;

std::string check(const ScoringEvent& e) {
  if (e.type_version != kTypeVersion)
    return "a foreign type version " + std::to_string(e.type_version) + " (this build speaks " + std::to_string(kTypeVersion) + ")";
  if (std::string id = check_cab_id(e.cab_id); !id.empty()) return id;
  for (double v : {e.time_s, e.x_m, e.y_m, e.penalty})
    if (!std::isfinite(v)) return "a non-finite number";
  return "";
}

bool Roster::drop(const std::string& why) {
  if (why.empty()) return false;
  ++dropped_;
  last_drop_ = why;
  return true;
}

Roster::Cab* Roster::claim(const std::string& id, std::optional<std::uint64_t> Cab::*writer_of, std::uint64_t writer,
                           double now_s) {
  if (cabs_.size() >= kMaxRosterCabs && !cabs_.count(id)) {
    drop("the roster is full (" + std::to_string(kMaxRosterCabs) + " cabs)");
    return nullptr;
  }
  auto [it, added] = cabs_.try_emplace(id);
  Cab& c = it->second;
  if (added) c.last_heard_s = now_s;
  std::optional<std::uint64_t>& w = c.*writer_of;
  if (!w) w = writer;
  if (*w != writer) {
    ++duplicates_;
    last_drop_ = "another cab already claims this id (the first one heard is kept)";
    return nullptr;
  }
  return &c;
}

void Roster::add(const Received<EntityState>& r, double now_s) {
  last_drop_.clear();
  if (drop(check(r.sample))) return;
  Cab* c = claim(r.sample.cab_id, &Cab::state_writer, r.writer, now_s);
  if (!c) return;
  c->state = r.sample;  // one writer's samples arrive in order (keep last 1)
  c->last_heard_s = now_s;
}

void Roster::add(const Received<SessionRecord>& r, double now_s) {
  last_drop_.clear();
  if (drop(check(r.sample))) return;
  Cab* c = claim(r.sample.cab_id, &Cab::record_writer, r.writer, now_s);
  if (!c) return;
  c->record = r.sample;
  c->last_heard_s = now_s;
  if (r.sample.state == "ended") {
    if (!c->ended_at_s) c->ended_at_s = now_s;
  } else {
    c->ended_at_s.reset();  // a new session of that cab (a console's reset)
  }
}

void Roster::add(const Received<ScoringEvent>& r, double now_s) {
  last_drop_.clear();
  if (drop(check(r.sample))) return;
  Cab* c = claim(r.sample.cab_id, &Cab::event_writer, r.writer, now_s);
  if (!c) return;
  c->events.push_back(r.sample);
  while (c->events.size() > kMaxEventsPerCab) c->events.pop_front();
}

void Roster::expire(double now_s) {
  for (auto it = cabs_.begin(); it != cabs_.end();) {
    const Cab& c = it->second;
    const bool silent = now_s - c.last_heard_s >= times_.gone_after_s;
    const bool ended = c.ended_at_s && now_s - *c.ended_at_s >= times_.gone_after_s;
    it = silent || ended ? cabs_.erase(it) : std::next(it);
  }
}

std::vector<std::string> Roster::ids() const {
  std::vector<std::string> out;
  for (const auto& [id, c] : cabs_) out.push_back(id);
  return out;
}

json Roster::cab_json(const std::string& id, const Cab& c, double now_s) const {
  const SessionRecord r = c.record.value_or(SessionRecord{});
  json j = {{"id", id},
            {"trainee", r.trainee},
            {"vehicle", c.record ? r.vehicle_kind : c.state ? c.state->vehicle_kind : ""},
            {"exercise", r.exercise},
            {"state", c.record ? r.state : "unknown"},
            {"time_s", r.time_s},
            {"x", r.x_m},
            {"y", r.y_m},
            {"yaw", r.yaw_rad},
            {"speed", r.speed_mps},
            {"score", r.score},
            {"console_url", r.console_url}};
  if (c.state) {
    const EntityState& s = *c.state;
    const double yaw = s.attitude_rad.z;
    j["time_s"] = s.time_s;
    j["x"] = s.position_m.x;
    j["y"] = s.position_m.y;
    j["yaw"] = yaw;
    // Along the heading (the vehicle's own speed signal is signed: reversing is negative).
    j["speed"] = s.velocity_mps.x * std::cos(yaw) + s.velocity_mps.y * std::sin(yaw);
  }
  const double age = now_s - c.last_heard_s;
  const bool stale = age >= times_.stale_after_s;
  std::vector<std::string> alarms = r.alarms;
  if (stale && std::find(alarms.begin(), alarms.end(), "link_lost") == alarms.end()) alarms.push_back("link_lost");
  j["alarms"] = alarms;
  j["stale"] = stale;
  j["link"] = stale ? "stale" : "ok";
  j["age_s"] = std::max(0.0, age);
  json events = json::array();
  for (const ScoringEvent& e : c.events)
    events.push_back({{"time_s", e.time_s}, {"x", e.x_m}, {"y", e.y_m}, {"criterion", e.criterion}, {"what", e.what}, {"penalty", e.penalty}});
  j["events"] = std::move(events);
  return j;
}

json Roster::to_json(double now_s) const {
  json cabs = json::array();
  for (const auto& [id, c] : cabs_) cabs.push_back(cab_json(id, c, now_s));
  return {{"cabs", std::move(cabs)}, {"dropped", dropped_}, {"duplicates", duplicates_}};
}

Station::Station(const LinkOptions& link, RosterTimes times) : link_(link), roster_(times) {}

double Station::now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::vector<std::string> Station::poll() {
  auto states = link_.take_entity_states();
  auto records = link_.take_session_records();
  auto events = link_.take_scoring_events();
  (void)link_.take_departures();  // a gone writer shows as silence: the roster's timeouts decide
  (void)link_.take_commands();    // another station's commands are not this one's business
  std::vector<std::string> lines;
  const double now = now_s();
  std::lock_guard<std::mutex> lock(mutex_);
  auto note = [&](const std::string& id) {
    if (roster_.last_drop().empty()) return;
    const std::string key = id.substr(0, 40) + ": " + roster_.last_drop();
    if (!noted_.emplace(key, true).second || noted_.size() > 1000) return;
    lines.push_back("cabsim: classroom: dropped a sample of cab '" + key + " (counted in /api/classroom's dropped and duplicates)");
  };
  for (const auto& r : records) {
    roster_.add(r, now);
    note(r.sample.cab_id);
  }
  for (const auto& s : states) {
    roster_.add(s, now);
    note(s.sample.cab_id);
  }
  for (const auto& e : events) {
    roster_.add(e, now);
    note(e.sample.cab_id);
  }
  roster_.expire(now);
  return lines;
}

json Station::roster_json() const {
  std::lock_guard<std::mutex> lock(mutex_);
  json j = roster_.to_json(now_s());
  j["classroom"] = link_.options().classroom;
  j["domain"] = link_.options().domain;
  return j;
}

std::vector<std::string> Station::cab_ids() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return roster_.ids();
}

std::uint64_t Station::command(const std::string& action, const std::string& target) {
  std::lock_guard<std::mutex> lock(mutex_);
  Command c;
  c.target = target;
  c.action = action;
  c.command_number = next_command_++;
  link_.publish(c);
  return c.command_number;
}

}  // namespace cabsim::classroom
