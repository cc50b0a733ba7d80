#include "sim/app/session_commands.hpp"

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <functional>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>

#include <nlohmann/json.hpp>

#include "sim/app/rooms.hpp"
#include "sim/core/cli_support.hpp"
#include "sim/core/error.hpp"
#include "sim/core/error_text.hpp"
#include "sim/core/paths.hpp"
#include "sim/session/exercise_def.hpp"
#include "sim/session/exercise_report.hpp"
#include "sim/session/report_files.hpp"
#include "sim/session/recording.hpp"
#include "sim/session/scenario.hpp"
#include "sim/session/session.hpp"
#include "sim/terrain/surfaces.hpp"
#include "sim/vehicle/vehicle_def.hpp"

namespace cabsim::app {

namespace {
namespace fs = std::filesystem;

// Signals from the operating system reach the session through these flags only.
volatile std::sig_atomic_t g_stop = 0;
volatile std::sig_atomic_t g_reload = 0;
extern "C" void on_stop_signal(int) { g_stop = 1; }
extern "C" void on_reload_signal(int) { g_reload = 1; }

// The options of `run` that every session has; the rooms' parts add theirs (rooms.cpp).
struct RunOptions {
  std::string scenario = "content/scenarios/default.toml";
  double duration_s = -1.0;
  bool fast = false;
  bool headless = false;
  std::string inputs, log, record, summary;
  int realtime_priority = 20;
  std::string on_write_error = "stop";  // stop | continue
  std::vector<std::string> log_signals;  // --log-signals, checked
  std::string trainee;                   // --trainee, checked
};

struct ReplayOptions {
  std::string file, log, summary;
  bool realtime = false;
  std::vector<std::string> log_signals;
};

// --log-signals PATTERN[,PATTERN...]: checked as it is read, so a bad pattern is refused before
// any session starts.
void add_log_signals_option(CLI::App& command, std::vector<std::string>& patterns) {
  command.add_option_function<std::string>(
      "--log-signals", [&patterns](const std::string& text) { patterns = parse_pattern_list(text, "--log-signals"); },
      "Also log the signals matching these shell-style globs (PATTERN[,PATTERN...], e.g. 'peer/*,traffic/*'), "
      "after the standard columns");
}

using Parts = std::vector<std::unique_ptr<session::SessionPart>>;

bool has_display() {
  const char* d = std::getenv("DISPLAY");
  return d && *d;
}

// Fills in the output files the user did not name, so every session is logged and recorded.
void default_outputs(session::SessionOptions& o, const fs::path& scenario, bool need_record) {
  if (!o.log_csv.empty() && !o.summary_json.empty() && (!o.record_file.empty() || !need_record)) return;
  const fs::path dir = session::default_output_dir(scenario);
  fs::create_directories(dir);
  if (o.log_csv.empty()) o.log_csv = dir / "log.csv";
  if (o.summary_json.empty()) o.summary_json = dir / "summary.json";
  if (o.record_file.empty() && need_record) o.record_file = dir / "session.cbrec";
}

class ScopedSignalHandlers {
public:
  ScopedSignalHandlers() {
    g_stop = 0;
    g_reload = 0;
    std::signal(SIGINT, on_stop_signal);
    std::signal(SIGTERM, on_stop_signal);
    std::signal(SIGHUP, on_reload_signal);
  }
  ~ScopedSignalHandlers() {
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    std::signal(SIGHUP, SIG_DFL);
  }
};

void print_outputs(const nlohmann::json& summary, const session::SessionOptions& o) {
  std::cout << "cabsim: " << summary.value("steps", 0) << " steps, " << summary["sim_time_s"].get<double>() << " s simulated in "
            << summary["wall_time_s"].get<double>() << " s, " << summary["distance_m"].get<double>() << " m driven\n";
  if (!o.log_csv.empty()) std::cout << "cabsim: log      " << o.log_csv.string() << "\n";
  if (!o.summary_json.empty()) std::cout << "cabsim: summary  " << o.summary_json.string() << "\n";
  if (!o.record_file.empty()) std::cout << "cabsim: recording " << o.record_file.string() << "\n";
  // Diverged physics ended the session (its outputs are written): the exit code says so.
  if (!summary.value("physics_ok", true))
    throw RuntimeFailure(summary.value("failure", std::string("vehicle physics failed")) +
                         "; the session stopped, platform and cab in their safe state");
}

// Runs the loop while a watcher turns the process signals into session requests.
nlohmann::json run_with_signals(session::Session& s) {
  ScopedSignalHandlers handlers;
  std::atomic<bool> done{false};
  std::thread watcher([&] {
    while (!done.load()) {
      if (g_stop) s.request_stop();
      if (g_reload) {
        g_reload = 0;
        s.request_reload();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  nlohmann::json summary;
  try {
    summary = s.run();
  } catch (...) {
    done = true;
    watcher.join();
    throw;
  }
  done = true;
  watcher.join();
  return summary;
}

fs::path with_suffix(const fs::path& p, int n) {
  if (p.empty() || n == 0) return p;
  return p.parent_path() / (p.stem().string() + "-reset" + std::to_string(n) + p.extension().string());
}

// Exit kExitOutputLost when a session's output file failed (each already reported as it failed).
void throw_if_output_lost(const nlohmann::json& summary) {
  const nlohmann::json lost = summary.value("output_lost", nlohmann::json::array());
  if (lost.empty()) return;
  std::string files;
  for (const auto& e : lost) files += (files.empty() ? "" : "; ") + e.get<std::string>();
  throw OutputLost("output lost, the session's files are incomplete: " + files);
}

// The parts' after-session hooks, and whether one of them asks for another session.
std::optional<session::NextSession> finish_session(Parts& parts, session::Session& s, const session::SessionRequest& request) {
  for (auto& part : parts) part->finish(s, request);
  std::optional<session::NextSession> next;
  for (auto& part : parts)
    if (auto asked = part->next_session(); asked && !next) next = asked;
  return next;
}

void run_command(const RunOptions& r, Parts& parts) {
  session::SessionOptions base;
  base.scenario_file = r.scenario;
  if (r.duration_s >= 0) base.duration_s = r.duration_s;
  base.fast = r.fast;
  base.realtime_priority = r.realtime_priority;
  base.inputs_csv = r.inputs;
  base.log_csv = r.log;
  base.log_signal_patterns = r.log_signals;
  base.record_file = r.record;
  base.summary_json = r.summary;
  base.trainee = r.trainee;
  base.on_write_error = r.on_write_error == "continue" ? session::OnWriteError::continue_ : session::OnWriteError::stop;
  session::SessionRequest request;
  request.realtime = !r.fast;
  request.headless = r.headless;
  request.display = has_display();
  for (auto& part : parts) part->prepare(base, request);
  default_outputs(base, base.scenario_file, true);
  nlohmann::json lost = nlohmann::json::array();
  for (int run = 0;; ++run) {
    session::SessionOptions o = base;
    o.log_csv = with_suffix(base.log_csv, run);
    o.record_file = with_suffix(base.record_file, run);
    o.summary_json = with_suffix(base.summary_json, run);
    session::Session s(o);
    session::SessionOffers offers;
    for (auto& part : parts) part->attach(s, request, offers);
    const nlohmann::json summary = run_with_signals(s);
    const std::optional<session::NextSession> next = finish_session(parts, s, request);
    print_outputs(summary, o);
    for (const auto& e : summary.value("output_lost", nlohmann::json::array())) lost.push_back(e);
    if (!next || (!lost.empty() && base.on_write_error == session::OnWriteError::stop)) break;
    if (next->scenario) {  // a scenario chosen in the console: its own, no exercise unless one was chosen
      base.scenario_file = *next->scenario;
      if (next->exercise) std::cout << "cabsim: exercise from the console: " << next->exercise->string() << "\n";
      else std::cout << "cabsim: scenario from the console: " << next->scenario->string() << "\n";
    } else {
      std::cout << "cabsim: reset from the console: the scenario starts again\n";
    }
    for (auto& part : parts) part->restart(*next);
  }
  throw_if_output_lost({{"output_lost", lost}});
}

// A replay builds its session from the same parts as a run, so it has the same components and
// the log the same columns and values; each part reads from the recording what its run did.
void replay_command(const ReplayOptions& r, Parts& parts) {
  const session::Recording rec = session::read_recording(r.file);
  session::SessionOptions o;
  o.fast = !r.realtime;
  o.log_csv = r.log;
  o.log_signal_patterns = r.log_signals;
  o.summary_json = r.summary;
  session::SessionRequest request;
  request.replaying = &rec;
  request.realtime = r.realtime;
  request.display = has_display();
  for (auto& part : parts) part->prepare(o, request);
  session::Session s(rec, o);
  session::SessionOffers offers;
  for (auto& part : parts) part->attach(s, request, offers);
  const nlohmann::json summary = run_with_signals(s);
  finish_session(parts, s, request);
  print_outputs(summary, o);
  throw_if_output_lost(summary);
  if (!rec.complete) {
    std::cerr << "cabsim: recording " << r.file << " is incomplete (" << rec.damage << "); replayed up to t = "
              << summary["sim_time_s"].get<double>() << " s\n";
  }
}

// A recording whose JSON has a wrong type (a hand-edited header, an event without its step) is
// the file's fault, said in the project's words rather than the JSON library's.
void with_recording(const std::string& file, const std::function<void()>& use) {
  try {
    use();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file, 0, 0, "malformed recording: " + library_message(e.what()));
  }
}

void report_command(const std::string& file, const std::string& out_file) {
  const session::ReportFiles files = session::write_exercise_report(file, out_file);
  std::cout << "cabsim: report " << files.html.string() << "\n";
  if (!files.pdf.empty()) std::cout << "cabsim: report " << files.pdf.string() << "\n";
  if (!files.note.empty()) std::cerr << "cabsim: note: " << files.note << "\n";
}

// The shipped files of one content folder, by name.
std::vector<fs::path> shipped_toml_files(const char* folder) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(resolve_content_path(folder)))
    if (e.path().extension() == ".toml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

nlohmann::json list_vehicles() {
  nlohmann::json out = nlohmann::json::array();
  for (const fs::path& f : shipped_toml_files("content/vehicles")) {
    const vehicle::VehicleDef v = vehicle::load_vehicle_def(read_toml_file(f));
    out.push_back({{"name", v.name}, {"file", f.string()}, {"wheels", v.wheel_count()}, {"axles", v.axles.size()},
                   {"mass_kg", v.chassis.mass_kg}, {"title", v.title}});
  }
  return out;
}

nlohmann::json list_scenarios() {
  nlohmann::json out = nlohmann::json::array();
  for (const fs::path& f : shipped_toml_files("content/scenarios")) {
    const session::ScenarioDef s = session::load_scenario_def(read_toml_file(f));
    out.push_back({{"name", f.stem().string()}, {"file", f.string()}, {"title", s.title}});
  }
  return out;
}

nlohmann::json list_exercises() {
  nlohmann::json out = nlohmann::json::array();
  for (const fs::path& f : shipped_toml_files("content/exercises"))
    out.push_back({{"name", f.stem().string()}, {"file", f.string()}, {"title", session::load_exercise_file(f).title}});
  return out;
}

nlohmann::json list_surfaces() {
  nlohmann::json out = nlohmann::json::array();
  const auto table = terrain::SurfaceTable::load_file(resolve_content_path("content/surfaces.toml"));
  for (int i = 0; i < table.size(); ++i) {
    const auto& s = table.at(i);
    out.push_back({{"index", i}, {"name", s.name}, {"mu_scale", s.mu_scale}, {"deformable", s.deformable},
                   {"rolling_resistance", s.rolling_resistance}});
  }
  return out;
}
}  // namespace

void register_session_commands(CLI::App& app) {
  auto parts = std::make_shared<Parts>(session_parts());
  auto r = std::make_shared<RunOptions>();
  CLI::App* run = app.add_subcommand("run", "Run a training session (headless when asked or without a display)");
  run->add_option("--scenario", r->scenario, "Scenario file")->capture_default_str();
  run->add_flag("--headless", r->headless, "No window");
  run->add_option("--duration", r->duration_s, "Simulated seconds (default: the scenario's)")->check(CLI::NonNegativeNumber);
  run->add_flag("--fast", r->fast, "As fast as the machine allows instead of real time");
  run->add_option("--realtime-priority", r->realtime_priority,
                  "SCHED_FIFO priority of the simulation loop in real time (0: the ordinary scheduler); needs root or an rtprio limit")
      ->capture_default_str()->check(CLI::Range(0, 99));
  run->add_option("--inputs", r->inputs, "Scripted driver inputs CSV (t,steer,throttle,brake,clutch,gear,handbrake)");
  run->add_option("--log", r->log, "CSV log of the signals (default cabsim-out/<scenario>-<time>/log.csv)");
  add_log_signals_option(*run, r->log_signals);
  run->add_option_function<std::string>(
      "--trainee", [r](const std::string& name) { r->trainee = checked_person_name(name, "--trainee"); },
      "The trainee's name (1 to 64 characters): kept in the recording, shown by the summary, the report and the console");
  run->add_option("--record", r->record, "Recording file (default beside the log)");
  run->add_option("--summary", r->summary, "Summary JSON (default beside the log)");
  run->add_option("--on-write-error", r->on_write_error,
                  "When the log or recording cannot be written (a full disk): stop the session cleanly, or continue "
                  "without that file; either way it is reported at once and cabsim exits 3")
      ->capture_default_str()->check(CLI::IsMember({"stop", "continue"}));

  auto p = std::make_shared<ReplayOptions>();
  CLI::App* replay = app.add_subcommand("replay", "Re-simulate a recording");
  replay->add_option("FILE", p->file, "Recording")->required();
  replay->add_option("--log", p->log, "CSV log of the replay (byte-identical to the recorded session's)");
  add_log_signals_option(*replay, p->log_signals);
  replay->add_option("--summary", p->summary, "Summary JSON");
  replay->add_flag("--realtime", p->realtime, "Pace the replay in real time (default: as fast as possible)");

  for (auto& part : *parts) part->add_options(*run, *replay);
  run->callback([r, parts] { run_command(*r, *parts); });
  replay->callback([p, parts] { with_recording(p->file, [&] { replay_command(*p, *parts); }); });

  auto report_file = std::make_shared<std::string>();
  auto report_out = std::make_shared<std::string>("report.html");
  CLI::App* report = app.add_subcommand("report", "Write the trainee's report (self-contained HTML) of a recorded exercise");
  report->add_option("RECORDING", *report_file, "Recording of a session run with --exercise")->required();
  report->add_option("--out", *report_out, "HTML file, or FILE.pdf for a PDF too (printed by headless Chromium)")
      ->capture_default_str();
  report->callback([=] { with_recording(*report_file, [&] { report_command(*report_file, *report_out); }); });

  auto what = std::make_shared<std::string>();
  CLI::App* list = app.add_subcommand("list", "List shipped vehicles, scenarios, exercises or surfaces as JSON");
  list->add_option("WHAT", *what, "vehicles | scenarios | exercises | surfaces")
      ->required()
      ->check(CLI::IsMember({"vehicles", "scenarios", "exercises", "surfaces"}));
  list->callback([what] {
    const nlohmann::json out = *what == "vehicles"    ? list_vehicles()
                               : *what == "scenarios" ? list_scenarios()
                               : *what == "exercises" ? list_exercises()
                                                      : list_surfaces();
    std::cout << out.dump(2) << "\n";
  });
}

}  // namespace cabsim::app
