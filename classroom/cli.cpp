#include "classroom/cli.hpp"

#include <chrono>
#include <csignal>
#include <iostream>
#include <memory>
#include <string>
#include <thread>

#include "sim/core/error.hpp"
#ifdef CABSIM_CLASSROOM_STATION
#include "classroom/station.hpp"
#include "sim/console/console_map.hpp"
#include "sim/console/console_server.hpp"
#include "sim/core/config.hpp"
#include "sim/core/paths.hpp"
#include "sim/session/scenario.hpp"
#include "sim/terrain/surfaces.hpp"
#include "sim/terrain/terrain.hpp"
#endif

namespace cabsim {

namespace {

struct StationOptions {
  std::string classroom;
  unsigned domain = 0;
  int port = -1;
  std::string token, token_file, bind = "127.0.0.1", tls_cert, tls_key;
  double duration_s = -1.0;  // < 0: until SIGINT or SIGTERM
  std::string scenario = "content/scenarios/default.toml";
  bool scenario_given = false;  // then a scenario that does not load is an error, not a grid
};

#ifdef CABSIM_CLASSROOM_STATION
// How often the station takes what arrived: the roster's 1 s staleness is seen within this.
constexpr std::chrono::milliseconds kPollEvery{50};

volatile std::sig_atomic_t g_station_stop = 0;
extern "C" void on_station_stop(int) { g_station_stop = 1; }

// The map of the scenario's terrain (the classroom's cabs drive it), as the cab console shows it;
// "" (a grid on the page) when the default scenario or its terrain does not load; one the user
// named that does not load is an InputError.
std::string map_of(const std::string& scenario, bool given) {
  try {
    const session::ScenarioDef def = session::load_scenario_def(read_toml_file(resolve_content_path(scenario)));
    const terrain::Terrain t(terrain::load_terrain_def(read_toml_file(def.terrain_file)), terrain::SurfaceTable::load_file(def.surfaces_file));
    return console::terrain_map_json(t).dump();
  } catch (const InputError& e) {
    if (given) throw;
    std::cerr << "cabsim: note: the station's map has no terrain (" << e.what() << "); it shows a grid\n";
    return "";
  }
}

void run_station(const StationOptions& o) {
  if (o.classroom.empty() || o.classroom.size() > 64 || o.classroom.find_first_of(std::string("*?[]\\\0", 6)) != std::string::npos)
    throw InputError("--classroom: a classroom name is 1 to 64 characters, without * ? [ ] \\ (DDS partition wildcards)");
  std::unique_ptr<classroom::Station> station;
  try {
    station = std::make_unique<classroom::Station>(classroom::LinkOptions{o.classroom, o.domain});
  } catch (const classroom::LinkError& e) {
    throw RuntimeFailure(e.what());
  }
  console::ConsoleOptions co;
  co.port = static_cast<unsigned short>(o.port);
  const console::ChosenToken token = console::choose_console_token(o.token, o.token_file);
  co.token = token.token;
  co.bind_address = o.bind;
  co.tls_cert_file = o.tls_cert;
  co.tls_key_file = o.tls_key;
  co.content_dir = resolve_content_path("content/classroom");
  co.map_json = map_of(o.scenario, o.scenario_given);
  classroom::Station* st = station.get();
  co.extra_api = [st](std::string_view path) -> std::optional<nlohmann::json> {
    if (path == "/api/classroom") return st->roster_json();
    return std::nullopt;
  };
  console::CommandSink sink;
  sink.classroom_cabs = [st] { return st->cab_ids(); };
  sink.classroom = [st](const std::string& action, const std::string& cab) { st->command(action, cab); };
  if (o.tls_cert.empty() && !console::is_loopback_address(o.bind))
    std::cerr << "cabsim: note: the station on " << o.bind << " is reachable from the network over plain HTTP, its token "
                 "in clear: give --console-tls-cert and --console-tls-key for HTTPS\n";
  console::ConsoleServer server(co, sink);
  server.start();
  const std::string where = "classroom '" + o.classroom + "', DDS domain " + std::to_string(o.domain);
  // As the cab console does: a token the user gave is never printed, one made here is, once.
  if (token.from.empty()) std::cout << "cabsim: classroom station at " << server.url() << " (" << where << ")\n" << std::flush;
  else
    std::cout << "cabsim: classroom station at " << server.url_without_token() << " (token from " << token.from << "; " << where
              << ")\n" << std::flush;
  if (token.from == "--console-token")
    std::cerr << "cabsim: note: --console-token can be read by every user of this machine (ps, /proc/PID/cmdline); "
                 "give it in a file (--console-token-file) or in CABSIM_CONSOLE_TOKEN\n";

  g_station_stop = 0;
  std::signal(SIGINT, on_station_stop);
  std::signal(SIGTERM, on_station_stop);
  const auto start = std::chrono::steady_clock::now();
  while (!g_station_stop) {
    for (const std::string& line : station->poll()) std::cerr << line << "\n";
    if (o.duration_s >= 0.0 && std::chrono::steady_clock::now() - start >= std::chrono::duration<double>(o.duration_s)) break;
    std::this_thread::sleep_for(kPollEvery);
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  server.stop();
  std::cout << "cabsim: classroom station stopped\n";
}
#else
void run_station(const StationOptions&) {
  throw InputError("this build has no console room (CABSIM_SKIP_ROOMS): the station serves its page on the console's server");
}
#endif

}  // namespace

void register_classroom_commands(CLI::App& app) {
  auto o = std::make_shared<StationOptions>();
  CLI::App* c = app.add_subcommand("classroom", "The instructor station: every cab of a classroom on one page (Cyclone DDS)");
  c->add_option("--classroom", o->classroom, "The classroom's name (the cabs' --classroom)")->required();
  c->add_option("--dds-domain", o->domain, "The classroom's DDS domain id")->check(CLI::Range(0u, 232u));
  c->add_option("--console", o->port, "Serve the station's page on this port (0: a free one, printed)")
      ->required()
      ->check(CLI::Range(0, 65535));
  auto* token = c->add_option("--console-token", o->token,
                              "Access token (default: made and printed); the cabs' consoles are opened with it too. Every user "
                              "of this machine can read it (ps): prefer --console-token-file or CABSIM_CONSOLE_TOKEN");
  c->add_option("--console-token-file", o->token_file, "Read the access token from this file's first line")->excludes(token);
  auto* cert = c->add_option("--console-tls-cert", o->tls_cert, "Serve over HTTPS with this PEM certificate (chain)");
  auto* key = c->add_option("--console-tls-key", o->tls_key, "The PEM private key of --console-tls-cert");
  cert->needs(key);
  key->needs(cert);
  c->add_option("--console-bind", o->bind, "Address the station listens on")->capture_default_str();
  c->add_option("--duration", o->duration_s, "Run this long (s), then exit (default: until SIGINT or SIGTERM)")
      ->check(CLI::Range(0.0, 1e7));
  auto* scenario = c->add_option("--scenario", o->scenario, "The scenario whose terrain the map shows")->capture_default_str();
  c->callback([o, scenario] {
    o->scenario_given = scenario->count() > 0;
    run_station(*o);
  });
}

}  // namespace cabsim
