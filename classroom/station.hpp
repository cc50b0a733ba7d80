#pragma once
// The instructor station (`cabsim classroom`): the roster of the classroom's cabs as the station
// hears them, and the commands it sends. The Roster is fed samples and a wall-clock time, so it is
// tested without a network; the Station owns the Cyclone DDS link and feeds its roster.
//
// Rules (issue 16, "The instructor station"):
//   - each cab's latest session record and latest entity state are kept; the pose, time_s and
//     speed come from the newest entity state when there is one, else from the record;
//   - a cab is stale when neither came for stale_after_s (1 s, wall clock), and leaves the roster
//     after gone_after_s (5 s) without either; a cab whose record says "ended" is shown ended
//     for those 5 s, then leaves;
//   - a sample that fails check() is dropped and counted; two writers claiming one cab id: the
//     first one heard keeps it (per topic: each topic has its own writer), the other's samples
//     are dropped and counted;
//   - each cab's scoring events are kept, the last kMaxEventsPerCab.
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "classroom/dds_link.hpp"
#include "classroom/samples.hpp"

namespace cabsim::classroom {

inline constexpr std::size_t kMaxEventsPerCab = 50;
// More cabs than any classroom has (16 in the largest school's): a flood of made-up ids from the
// network is dropped beyond it rather than grown without bound.
inline constexpr std::size_t kMaxRosterCabs = 256;

struct RosterTimes {
  double stale_after_s = 1.0;  // no entity state or record for this long: stale
  double gone_after_s = 5.0;   // ... for this long (or ended this long ago): off the roster
};

// Why a scoring event must be dropped ("" when it may be kept); samples.hpp checks the others.
std::string check(const ScoringEvent& e);

class Roster {
public:
  explicit Roster(RosterTimes times = {}) : times_(times) {}

  // now_s: the station's monotonic wall clock, in seconds from any origin.
  void add(const Received<EntityState>& r, double now_s);
  void add(const Received<SessionRecord>& r, double now_s);
  void add(const Received<ScoringEvent>& r, double now_s);
  // Drops the cabs silent (or ended) for gone_after_s.
  void expire(double now_s);

  // {"cabs": [{"id", "trainee", "vehicle", "exercise", "state", "time_s", "x", "y", "yaw",
  //  "speed", "score", "alarms", "stale", "link", "age_s", "console_url", "events"}], "dropped",
  //  "duplicates"}, the cabs by id. A stale cab's alarms include "link_lost".
  nlohmann::json to_json(double now_s) const;

  std::vector<std::string> ids() const;
  bool has(const std::string& id) const { return cabs_.count(id) != 0; }
  std::uint64_t dropped() const { return dropped_; }        // failed check()
  std::uint64_t duplicates() const { return duplicates_; }  // a second writer of a known id
  // Why the latest sample was dropped, "" if it was not (for the station's log).
  const std::string& last_drop() const { return last_drop_; }

private:
  struct Cab {
    std::optional<std::uint64_t> state_writer, record_writer, event_writer;
    std::optional<EntityState> state;
    std::optional<SessionRecord> record;
    std::deque<ScoringEvent> events;
    double last_heard_s = 0.0;  // an entity state or record
    std::optional<double> ended_at_s;
  };
  // The cab of this id if `writer` may speak for it on that topic (the first one heard does),
  // else nullptr (counted as a duplicate).
  Cab* claim(const std::string& id, std::optional<std::uint64_t> Cab::*writer_of, std::uint64_t writer, double now_s);
  bool drop(const std::string& why);
  nlohmann::json cab_json(const std::string& id, const Cab& c, double now_s) const;

  RosterTimes times_;
  std::map<std::string, Cab> cabs_;
  std::uint64_t dropped_ = 0, duplicates_ = 0;
  std::string last_drop_;
};

// The station: the link, the roster behind a mutex (the console's I/O thread reads it, the
// station's loop feeds it), and the commands out, each with the next command number.
class Station {
public:
  Station(const LinkOptions& link, RosterTimes times = {});

  // Takes what arrived and expires the silent cabs; from one thread (the station's loop).
  // Returns lines for the log (a dropped sample's reason, once per cab and reason).
  std::vector<std::string> poll();

  // Thread-safe.
  nlohmann::json roster_json() const;
  std::vector<std::string> cab_ids() const;
  // Publishes a classroom::Command; action pause, resume or estop, target a cab id or "*".
  // Returns its command number.
  std::uint64_t command(const std::string& action, const std::string& target);

  const LinkOptions& link_options() const { return link_.options(); }

private:
  static double now_s();
  ClassroomLink link_;
  mutable std::mutex mutex_;  // guards roster_, noted_, next_command_ and publishing
  Roster roster_;
  std::map<std::string, bool> noted_;
  std::uint64_t next_command_ = 1;
};

}  // namespace cabsim::classroom
