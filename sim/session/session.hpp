#pragma once
// A training session: the scenario's world built in one place, in its run order, and the loop
// that steps it. The run order of one external step, the only place it is decided:
//   1. signal writes and reloads queued from outside are applied (and recorded), then what
//      arrived from other machines (add_arrivals: the classroom's other cabs, recorded too);
//   2. the input source is sampled once; the safe state is applied to it; it is recorded;
//   3. the game manager runs its ticks: physics (Bullet step, which calls the vehicle's tyre and
//      driveline forces), then the vehicle publishes its state;
//   4. the components take the step: those the rooms' parts added (sim/app/rooms.cpp lists them
//      in their order: cab outputs, motion, frames, sound, exercise, console), then the CSV
//      logger last, so it logs their outputs too.
// run() is set-up (the logger and the recording's header), the loop, and the finish (the
// summary, written once, with the exercise's result). A vehicle whose physics diverges ends the
// loop at that step; before the finish, the components bring what they drive to rest
// (Component::on_safe_stop: the motion platform e-stopped to park, frame by frame in real time).
#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/core/game_manager.hpp"
#include "sim/core/input_source.hpp"
#include "sim/core/pacer.hpp"
#include "sim/session/recording.hpp"
#include "sim/session/scenario.hpp"
#include "sim/terrain/terrain.hpp"
#include "sim/vehicle/physics_world.hpp"
#include "sim/vehicle/vehicle.hpp"

namespace cabsim::session {

class CsvLogger;
class ExerciseComponent;
class ScenarioObjects;

// What a session does when one of its output files cannot be written (a full disk): either way
// the failure is reported at once and in the summary's "output_lost", and the program exits
// with kExitOutputLost.
enum class OnWriteError {
  stop,      // end the session cleanly (the safe state, the other files finished)
  continue_  // drive on without that file (a lesson is not cut short for a log)
};

struct SessionOptions {
  std::filesystem::path scenario_file = "content/scenarios/default.toml";
  std::optional<double> duration_s;  // default: the scenario's
  bool fast = false;                 // as fast as possible; otherwise paced in real time
  // Real time: the loop's SCHED_FIFO priority (1..99; 0: the ordinary scheduler), when allowed.
  int realtime_priority = 20;
  std::filesystem::path inputs_csv;  // scripted driver
  std::filesystem::path vehicle_file;  // instead of the scenario's vehicle
  std::filesystem::path log_csv;
  // Signals logged after the standard columns (or a replay's recorded ones): fnmatch(3) globs
  // over the names declared when the run starts (CsvLogger::add_matching_columns).
  std::vector<std::string> log_signal_patterns;
  std::filesystem::path record_file;
  std::filesystem::path summary_json;
  OnWriteError on_write_error = OnWriteError::stop;
  // The start moved this far back along the scenario's course (along the start heading when it
  // has none): a classroom cab's slot, so that several cabs on one scenario start apart.
  double start_behind_m = 0.0;
  bool quiet = false;
  // Who drives ("": nobody named), checked by the caller (checked_person_name): the recording's
  // and the summary's "trainee". A replay takes the recording's.
  std::string trainee;
};

class Session {
public:
  // Loads the scenario and everything it names; throws InputError with the file and line.
  explicit Session(const SessionOptions& options);
  // Rebuilds the recorded session from the texts a recording holds.
  Session(const Recording& recording, const SessionOptions& options);
  ~Session();

  GameManager& manager() { return *manager_; }
  SignalTable& signals() { return manager_->signals(); }
  const terrain::Terrain& terrain() const { return *terrain_; }
  const ScenarioDef& scenario() const { return scenario_; }
  vehicle::Vehicle& vehicle() { return *vehicle_; }
  const nlohmann::json& recording_header() const { return header_; }
  ScenarioObjects& objects() { return *objects_; }
  // Notes what the application added (e.g. motion on), so a replay can add the same.
  void annotate_recording(const std::string& key, const nlohmann::json& value) { header_[key] = value; }

  // Adds the training exercise from the document_json() of its file (the app passes the file it
  // read; a replay passes the recording header's "exercise"). Its set actions go through
  // request_set (recorded, so a replay applies them at the same step), its stop ends the session
  // (not in a replay: the recording's length does), hit("name") resolves against the scenario's
  // objects. Each scoring event is written into the recording as a score chunk when it happens,
  // the result into the end chunk and the summary's "exercise": a reader of the recording gets
  // them without re-simulating. `out` gets its messages and penalties. Call before run().
  ExerciseComponent& add_exercise(const nlohmann::json& exercise_document, std::ostream* out = nullptr);
  ExerciseComponent* exercise() { return exercise_; }

  // The default is the virtual driver on the scenario's course (or scripted inputs if given).
  void set_input_source(std::unique_ptr<InputSource> source, bool is_cab_link = false);
  // Thread-safe requests, applied at the start of the next external step.
  void request_set(const std::string& signal, double value);
  void request_reload();
  // Another configuration the application keeps (the washout tuning, say), re-read with the
  // vehicle on a reload request. `reload` re-reads and applies it and returns what it applied
  // (recorded with the step; an InputError leaves the old one in force); `apply` applies such a
  // record again in a replay.
  void add_reloadable(const std::string& name, std::function<nlohmann::json()> reload,
                      std::function<void(const nlohmann::json&)> apply);
  // `why` becomes the summary's "stopped" (the first request's, when several come).
  void request_stop(const std::string& why = "stopped by signal");
  // Marks a signal whose value comes from outside the simulation (a cab link's state and
  // counters): it is recorded every step and restored in a replay, so the replay's log matches.
  // Call before run(); the signal must exist.
  void record_external(const std::string& signal);

  // What comes from other machines during the session (the classroom's samples of other cabs):
  // before each step's ticks (after the step's set requests), `poll` says what arrived (null:
  // nothing); what it returns is recorded with the step and given to `apply`. A replay polls
  // nothing and gives `apply` the recorded bodies at the same steps, so the session replays
  // exactly without the network. `poll` is not called in a replay (pass an empty one there).
  void add_arrivals(const std::string& name, std::function<nlohmann::json()> poll,
                    std::function<void(const nlohmann::json&)> apply);
  // A key of the summary that a part fills in when the session ends (the classroom's figures).
  void add_summary(const std::string& key, std::function<nlohmann::json()> make);
  vehicle::PhysicsWorld& physics() { return *physics_; }
  // The vehicle file's name without .toml (the recorded one in a replay): what kind it is.
  std::string vehicle_kind() const;

  // Runs to the duration (or until stopped); returns the summary, also written if asked (a
  // failed write throws OutputLost naming the file and the cause).
  nlohmann::json run();
  const SessionOptions& options() const { return options_; }

private:
  void build(const TomlDocument& scenario_doc, const TomlDocument& vehicle_doc, const TomlDocument& terrain_doc,
             const TomlDocument& surfaces_doc);
  nlohmann::json add_road_surfaces();  // the scenario's [[road_surface]]s; their files' CRCs
  void pack_far_ruts(std::int64_t step);
  void apply_requests(std::int64_t step);
  void apply_recorded_events(std::int64_t step);
  void apply_arrivals(std::int64_t step);
  DriverInput apply_safe_state(DriverInput in, bool link_ok, double dt);
  StepContext run_step(std::int64_t step, bool every_tick, InputRecord& record);
  static void note_input(InputRecord& record, std::int64_t tick_in_step, const DriverInput& in, bool link_ok);
  nlohmann::json make_summary(double wall_s) const;
  void start_run();
  void run_loop();
  void bring_to_rest();
  nlohmann::json finish_run();
  void check_outputs();

  SessionOptions options_;
  ScenarioDef scenario_;
  nlohmann::json header_;
  std::unique_ptr<terrain::Terrain> terrain_;
  std::unique_ptr<GameManager> manager_;
  vehicle::PhysicsWorld* physics_ = nullptr;
  vehicle::Vehicle* vehicle_ = nullptr;
  ScenarioObjects* objects_ = nullptr;
  ExerciseComponent* exercise_ = nullptr;
  std::unique_ptr<InputSource> source_;
  bool cab_link_ = false;
  std::unique_ptr<RecordingWriter> recorder_;
  const Recording* replaying_ = nullptr;
  std::vector<SignalId> externals_;
  struct Reloadable {
    std::string name;
    std::function<nlohmann::json()> reload;
    std::function<void(const nlohmann::json&)> apply;
  };
  std::vector<Reloadable> reloadables_;
  struct Arrivals {
    std::string name;
    std::function<nlohmann::json()> poll;
    std::function<void(const nlohmann::json&)> apply;
  };
  std::vector<Arrivals> arrivals_;
  std::vector<std::pair<std::string, std::function<nlohmann::json()>>> summary_parts_;
  std::size_t replay_event_ = 0;

  Signal safe_state_, time_signal_;
  SignalId estop_id_ = 0, paused_id_ = 0;
  double safe_brake_ = 0.0;
  RealTimePacer pacer_;
  std::optional<RealTimePriority> priority_;  // held while the loop runs in real time
  std::chrono::steady_clock::time_point wall_start_;
  CsvLogger* logger_ = nullptr;
  bool sampled_every_tick_ = false;
  bool realtime_priority_ = false;  // the loop ran at a real-time priority

  std::mutex requests_mutex_;
  std::vector<std::pair<std::string, double>> set_requests_;
  std::atomic<bool> reload_requested_{false};
  std::atomic<bool> stop_{false};
  std::string stop_reason_;  // under requests_mutex_
  std::vector<std::string> output_lost_;  // each failed output file's error, once

  double distance_m_ = 0.0;
  double max_speed_mps_ = 0.0;
  std::int64_t steps_ = 0;
  std::string stopped_because_;
};

// The scenario's start `behind_m` back along its course, heading along the course there (a
// closed course wraps); without a course, back along the start heading.
vehicle::StartPose start_behind(const ScenarioDef& scenario, double behind_m);

// The folder of the files a session writes when the user names none, created here and its own:
// cabsim-out/<scenario>-<time>/, or <scenario>-<time>-2, -3 … when another session (a classroom's
// cab on the same machine) took that name in the same second. A RuntimeFailure if none can be made.
std::filesystem::path default_output_dir(const std::filesystem::path& scenario_file);

}  // namespace cabsim::session
