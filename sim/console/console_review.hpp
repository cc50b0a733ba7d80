#pragma once
// Review of recorded sessions: the recordings of a folder, and what the console's review shows of
// one — the vehicle's path and key signals at 10 Hz, and the events marked on the timeline —
// made by re-simulating the recording (the session's replay, which reproduces the session bit for
// bit) on a worker thread of its own: never on the simulation thread, never on the I/O thread.
//
// Events marked automatically, from every external step of the replay (not from the 10 Hz
// samples, so that a 10 ms impact is not missed):
//   off_road   at least half the wheels on a surface that is not paved (the surface table's
//              `paved`), for at least min_event_s
//   collision  vehicle/impact_impulse_ns above collision_impulse_ns (one event per contact)
//   stall      engine/running falls to 0 while the ignition button is on, and no engine failure
//              was injected (that is the fault's mark)
//   fault      each injected fault while it is set, in words: fault/engine_failure,
//              throttle_stuck, brake_fade, puncture_wheel (whoever set it: console or exercise)
//   estop      session/estop set, until released
//   action     what was done from outside the simulation, from the recording's set and reload
//              chunks: pause and resume, weather and light, a surface's friction, logging, a
//              vehicle or washout reload (a change of parameters); the console's writes and an
//              exercise's scripted sets alike, since the recording does not tell them apart
//   speeding   vehicle/speed above the limit for at least min_event_s: the exercise's global
//              speed_limit if the recording has an exercise, else the limit asked for
//              (computed from the samples, so changing the limit needs no new replay)
//   scoring    the exercise's scoring events: those the recording carries if any, else the
//              exercise re-scored during the replay (the same text, so the same events)
// An event: {"kind", "t_start", "t_end", "x", "y", "what"} (a point event has t_end = t_start).
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>

#include <nlohmann/json.hpp>

namespace cabsim::console {

struct ReviewOptions {
  double sample_interval_s = 0.1;
  double collision_impulse_ns = 500.0;  // about a 0.3 m/s change of speed of a 1.5 t vehicle
  double min_event_s = 0.3;             // shorter off-road or speeding is noise, not an event
  std::uintmax_t max_file_bytes = 64ull * 1024 * 1024;  // about four hours of session
  double default_speed_limit_mps = 50.0 / 3.6;
};

// The recordings (*.cbrec files) directly in `dir`, newest first:
// [{"name", "bytes", "modified_unix_s"}]. An empty or missing folder gives [].
nlohmann::json list_recordings(const std::filesystem::path& dir);

// The file a recording's name stands for, or nullopt when the name is not a plain name of one:
// empty, over 200 characters, a slash or backslash, a leading '.', a NUL, or not ending .cbrec.
std::optional<std::filesystem::path> recording_path(const std::filesystem::path& dir, std::string_view name);

// Re-simulates the recording: {"name", "scenario", "vehicle", "duration_s", "complete", "damage",
// "sample_interval_s", "columns", "samples" (rows of the columns), "events" (not speeding),
// "exercise" (when the recording has one, with or without penalties: {"title", "score",
// "start_score", "pass_mark", "passed", "completed", "penalties"}),
// "speed_limit_mps" (the exercise's, or null), "surface_names", "map" (terrain_map_json of the
// recording's own terrain, so a review of another scenario's session draws that one's ground)}. Throws InputError for a file
// that is not a recording, is too big, or whose terrain changed. `cancel` stops it early;
// `progress` (0..1) is updated as it goes. Both may be null.
nlohmann::json review_recording(const std::filesystem::path& file, const ReviewOptions& options,
                                const std::atomic<bool>* cancel = nullptr, std::atomic<double>* progress = nullptr);

// The speeding events of a review (from its samples) for a limit in m/s.
nlohmann::json speeding_events(const nlohmann::json& review, double limit_mps, double min_event_s);

// Reviews on demand, one at a time on its own worker thread, kept for as long as the file does
// not change (a recording still being written is reviewed again once it has grown).
class ReviewService {
public:
  ReviewService(std::filesystem::path dir, ReviewOptions options = {});
  ~ReviewService();  // cancels the running replay and joins
  ReviewService(const ReviewService&) = delete;
  ReviewService& operator=(const ReviewService&) = delete;

  struct Answer {
    int status = 200;  // 200 done, 202 running (body {"status": "running", "progress"}), 4xx error
    nlohmann::json body;                      // the 202 and error answers
    std::shared_ptr<const std::string> text;  // a finished review, serialized once per speed limit
  };
  // Thread-safe and quick: starts the replay if needed, never waits for it. A speed limit below
  // 0 means "the exercise's or the default". The text of a finished review has "events" with
  // the speeding events for that limit added, and "speed_limit_used_mps"; it is made once and
  // kept, so asking again costs nothing. At most kMaxPending reviews wait or run at once, at most
  // kMaxPendingPerClient asked for by one `client` (the server's: its address); more: 503. A
  // recording that is still growing is reviewed again at most every kRereviewS.
  Answer request(std::string_view name, double speed_limit_mps = -1.0, const std::string& client = "");
  static constexpr std::size_t kMaxPending = 4;
  static constexpr std::size_t kMaxPendingPerClient = 2;
  static constexpr double kRereviewS = 10.0;
  nlohmann::json list() const { return list_recordings(dir_); }
  std::uint64_t replays() const { return replays_.load(); }  // reviews computed so far
  const std::filesystem::path& dir() const { return dir_; }

private:
  struct Entry {
    std::filesystem::file_time_type modified{};
    std::uintmax_t bytes = 0;
    bool pending = false;     // queued or being reviewed
    std::string queued_by;    // the client whose request queued it
    bool has_result = false;  // a review (perhaps of an older version of the file) is at hand
    bool failed = false;
    int error_status = 0;
    nlohmann::json result;  // the review, or {"error"} when failed
    std::chrono::steady_clock::time_point reviewed_at{};
    std::map<std::pair<double, bool>, std::shared_ptr<const std::string>> answers;  // (limit, stale): the text
    std::shared_ptr<std::atomic<double>> progress = std::make_shared<std::atomic<double>>(0.0);
    std::uint64_t used = 0;
  };
  void work();
  void forget_old();  // keeps the kMaxKept most recently used
  std::shared_ptr<const std::string> answer_text(Entry& e, double speed_limit_mps, bool stale) const;

  std::filesystem::path dir_;
  ReviewOptions options_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::map<std::string, Entry> entries_;
  std::deque<std::string> queue_;
  std::uint64_t uses_ = 0;
  std::atomic<std::uint64_t> replays_{0};
  std::atomic<bool> cancel_{false};
  bool stopping_ = false;
  std::thread worker_;
};

}  // namespace cabsim::console
