#include "sim/app/session_commands.hpp"

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>

#include <nlohmann/json.hpp>

#include "sim/core/error.hpp"
#include "sim/core/paths.hpp"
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

struct RunOptions {
  std::string scenario = "content/scenarios/default.toml";
  double duration_s = -1.0;
  bool fast = false;
  bool headless = false;
  std::string inputs, log, record, summary, frames, audio_out, motion, cab_input, console_token;
  int frame_every = 1;
  int console_port = 0;
};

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
  explicit ScopedSignalHandlers(session::Session& s) : session_(s) {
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

private:
  session::Session& session_;
};

void print_outputs(const nlohmann::json& summary, const session::SessionOptions& o) {
  std::cout << "cabsim: " << summary.value("steps", 0) << " steps, " << summary["sim_time_s"].get<double>() << " s simulated in "
            << summary["wall_time_s"].get<double>() << " s, " << summary["distance_m"].get<double>() << " m driven\n";
  if (!o.log_csv.empty()) std::cout << "cabsim: log      " << o.log_csv.string() << "\n";
  if (!o.summary_json.empty()) std::cout << "cabsim: summary  " << o.summary_json.string() << "\n";
  if (!o.record_file.empty()) std::cout << "cabsim: recording " << o.record_file.string() << "\n";
}

// Runs the loop while a watcher turns the process signals into session requests.
nlohmann::json run_with_signals(session::Session& s) {
  ScopedSignalHandlers handlers(s);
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

void unsupported_until_built(const std::string& option, const std::string& value) {
  if (!value.empty())
    throw InputError(option + " is not available in this build of cabsim (its room is not linked)");
}

void run_command(const RunOptions& r) {
  session::SessionOptions o;
  o.scenario_file = r.scenario;
  if (r.duration_s >= 0) o.duration_s = r.duration_s;
  o.fast = r.fast;
  o.inputs_csv = r.inputs;
  o.log_csv = r.log;
  o.record_file = r.record;
  o.summary_json = r.summary;
  unsupported_until_built("--frames", r.frames);
  unsupported_until_built("--audio-out", r.audio_out);
  unsupported_until_built("--motion", r.motion);
  unsupported_until_built("--cab-input", r.cab_input);
  if (r.console_port != 0) throw InputError("--console is not available in this build of cabsim");
  if (!r.headless && !has_display())
    std::cerr << "cabsim: no display: running headless\n";
  default_outputs(o, o.scenario_file, true);
  session::Session s(o);
  const nlohmann::json summary = run_with_signals(s);
  print_outputs(summary, o);
}

void replay_command(const std::string& file, const std::string& log, const std::string& summary_file, bool realtime) {
  const session::Recording rec = session::read_recording(file);
  session::SessionOptions o;
  o.fast = !realtime;
  o.log_csv = log;
  o.summary_json = summary_file;
  session::Session s(rec, o);
  const nlohmann::json summary = run_with_signals(s);
  print_outputs(summary, o);
  if (!rec.complete) {
    std::cerr << "cabsim: recording " << file << " is incomplete (" << rec.damage << "); replayed up to t = "
              << summary["sim_time_s"].get<double>() << " s\n";
  }
}

nlohmann::json list_vehicles() {
  nlohmann::json out = nlohmann::json::array();
  const fs::path dir = resolve_content_path("content/vehicles");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".toml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    const vehicle::VehicleDef v = vehicle::load_vehicle_def(read_toml_file(f));
    out.push_back({{"name", v.name}, {"file", f.string()}, {"wheels", v.wheel_count()}, {"axles", v.axles.size()},
                   {"mass_kg", v.chassis.mass_kg}, {"title", v.title}});
  }
  return out;
}

nlohmann::json list_scenarios() {
  nlohmann::json out = nlohmann::json::array();
  const fs::path dir = resolve_content_path("content/scenarios");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".toml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    const session::ScenarioDef s = session::load_scenario_def(read_toml_file(f));
    out.push_back({{"name", f.stem().string()}, {"file", f.string()}, {"title", s.title}});
  }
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
  auto r = std::make_shared<RunOptions>();
  CLI::App* run = app.add_subcommand("run", "Run a training session (headless when asked or without a display)");
  run->add_option("--scenario", r->scenario, "Scenario file")->capture_default_str();
  run->add_flag("--headless", r->headless, "No window");
  run->add_option("--duration", r->duration_s, "Simulated seconds (default: the scenario's)")->check(CLI::NonNegativeNumber);
  run->add_flag("--fast", r->fast, "As fast as the machine allows instead of real time");
  run->add_option("--inputs", r->inputs, "Scripted driver inputs CSV (t,steer,throttle,brake,clutch,gear,handbrake)");
  run->add_option("--log", r->log, "CSV log of the signals (default cabsim-out/<scenario>-<time>/log.csv)");
  run->add_option("--record", r->record, "Recording file (default beside the log)");
  run->add_option("--summary", r->summary, "Summary JSON (default beside the log)");
  run->add_option("--frames", r->frames, "Write rendered frames to this folder");
  run->add_option("--frame-every", r->frame_every, "Write every Nth external step's frame")->check(CLI::PositiveNumber);
  run->add_option("--audio-out", r->audio_out, "Render the session's sound to a WAV file");
  run->add_option("--motion", r->motion, "Motion platform link: udp:HOST:PORT or serial:DEVICE[@BAUD]");
  run->add_option("--cab-input", r->cab_input, "Cab link: udp:HOST:PORT or serial:DEVICE[@BAUD]");
  run->add_option("--console", r->console_port, "Serve the instructor console on this port")->check(CLI::Range(1, 65535));
  run->add_option("--console-token", r->console_token, "Console access token (default: made and printed)");
  run->callback([r] { run_command(*r); });

  auto replay_file = std::make_shared<std::string>();
  auto replay_log = std::make_shared<std::string>();
  auto replay_summary = std::make_shared<std::string>();
  auto replay_realtime = std::make_shared<bool>(false);
  CLI::App* replay = app.add_subcommand("replay", "Re-simulate a recording");
  replay->add_option("FILE", *replay_file, "Recording")->required();
  replay->add_option("--log", *replay_log, "CSV log of the replay (byte-identical to the recorded session's)");
  replay->add_option("--summary", *replay_summary, "Summary JSON");
  replay->add_flag("--realtime", *replay_realtime, "Pace the replay in real time (default: as fast as possible)");
  replay->callback([=] { replay_command(*replay_file, *replay_log, *replay_summary, *replay_realtime); });

  auto what = std::make_shared<std::string>();
  CLI::App* list = app.add_subcommand("list", "List shipped vehicles, scenarios or surfaces as JSON");
  list->add_option("WHAT", *what, "vehicles | scenarios | surfaces")->required()->check(CLI::IsMember({"vehicles", "scenarios", "surfaces"}));
  list->callback([what] {
    const nlohmann::json out = *what == "vehicles" ? list_vehicles() : *what == "scenarios" ? list_scenarios() : list_surfaces();
    std::cout << out.dump(2) << "\n";
  });
}

}  // namespace cabsim::app
