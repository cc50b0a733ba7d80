#pragma once
// The instructor console's server: HTTP and WebSocket on one port (Boost.Beast), on its own
// io_context thread. It never touches the signal table: the simulation thread hands it snapshots
// by value (publish(), a lock-free triple buffer) and it hands validated commands to a
// CommandSink. Endpoints (every request needs the token, else 401):
//   GET /               the page (content/console/index.html); other paths: files of that folder
//   GET /api/state      {"step", "time_s", "age_s", "signals": {name: value}}
//   GET /api/signals    [{"name", "unit", "kind", "writable", "min", "max", "description"}]
//   GET /api/map        the terrain map (console_map.hpp); 404 without a terrain
//   GET /api/track      {"points": [[x, y], ...]} the vehicle's path so far (vehicle/x, vehicle/y)
//   GET /api/session    {"scenario", "title", "vehicle", "trainee", "exercise": null or {"name",
//                       "title", "start_score", "pass_mark"}} of the running session (404 before one)
//   GET /api/exercise   {"session": N, "events": [...]} the running session's exercise events so far
//                       (post_event; N counts the sessions this server has described)
//   GET /api/scenarios  {"available", "scenarios": [{"name", "title", "file"}], "exercises_available",
//                       "exercises": [{"name", "title", "scenario", "file"}]} (console_protocol.hpp)
//   GET /api/recordings {"dir", "recordings": [{"name", "bytes", "modified_unix_s"}]}
//   GET /api/recordings/NAME/review[?speed_limit_kmh=V]  the review (console_review.hpp): 202
//                       {"status": "running", "progress"} while the replay runs, then 200
//   GET /api/configs    [{"name", "file"}] the files the forms edit; /api/configs/NAME {.., "text"}
//   GET /api/thumbnails {"channels": [...]}; /api/thumbnail/N.png the latest image of channel N
//   GET /api/...        any other path under /api/ that ConsoleOptions::extra_api answers (a room's
//                       own routes: the classroom station's /api/classroom); else 404
//   GET /ws             WebSocket: {"type": "hello"} first, then {"type": "telemetry", ...} at
//                       telemetry_hz; takes commands (console_protocol.hpp), answers each with
//                       one {"type": "ack"} or {"type": "error"}. Each exercise event as it
//                       happens: {"type": "exercise", "session": N, "n": its index, "event": {...}} (a client that
//                       connects later gets the session's events so far after its hello). When
//                       the server stops (the last session has ended): {"type": "ended", "why"},
//                       then the WebSocket closes (code 1000), so that a page tells an ended
//                       session from a lost connection.
// Limits: requests of at most 8 KiB of headers and no body; a WebSocket message over 64 KiB is
// discarded as it arrives and answered with an error (over 16 MiB the connection is closed with
// code 1009, too big); at most max_clients WebSockets (else 503);
// 50 commands a second per client (more are answered with the limit's refusal; a client whose
// replies pile up is read no further until they drain, never dropped for a burst); a client
// that does not read gets no more telemetry until it does, and is dropped when 64 replies are
// waiting. At most 256 open connections (64 from one address; more are closed at once), each
// given request_timeout_s (10 s) for a request or a TLS handshake; out of descriptors, accepting
// backs off (10 ms doubling to 1 s) instead of spinning.
// The school's network: HTTPS and WSS only when given a certificate and key (plain HTTP on that
// port is answered 400, saying to use https://); a WebSocket whose Origin is not the page's own
// is refused (403); tokens are compared in constant time over a SHA-256 of each, so neither
// where they differ nor the token's length shows; an address that sent 10 wrong tokens gets one
// try a second, every request from it refused (429) meanwhile.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string_view>
#include <memory>
#include <string>

#include "sim/console/console_protocol.hpp"
#include "sim/console/console_review.hpp"

namespace cabsim::console {

struct ConsoleOptions {
  std::string bind_address = "127.0.0.1";
  unsigned short port = 0;              // 0: an ephemeral port (port() tells which)
  std::string token;                    // empty: one is made (make_token)
  std::filesystem::path content_dir;    // the page; empty: content/console found like other content
  std::string map_json;                 // serialized terrain_map_json(); empty: no map
  double telemetry_hz = 20.0;
  std::size_t max_clients = 32;
  double request_timeout_s = 10.0;  // for a request, or a TLS handshake, to arrive (idle connections close)
  std::filesystem::path recordings_dir;  // the recordings the review lists; empty: none
  ThumbnailSource thumbnails;            // no channels: the session does not render
  std::filesystem::path tls_cert_file;   // both set: HTTPS (PEM certificate chain and its key)
  std::filesystem::path tls_key_file;
  // A room's own GET routes under /api/ (the built-in ones above come first): called on the I/O
  // thread with the path (no query), must be thread-safe and quick; nullopt: no such endpoint.
  std::function<std::optional<nlohmann::json>(std::string_view path)> extra_api;
};

struct ConsoleStats {
  std::uint64_t http_requests = 0;
  std::uint64_t unauthorized = 0;
  std::uint64_t commands = 0;
  std::uint64_t command_errors = 0;
  std::uint64_t telemetry_dropped = 0;  // frames skipped for clients that lag behind
  std::size_t clients = 0;              // open WebSockets
  std::size_t connections = 0;          // open connections (HTTP and WebSocket)
  std::uint64_t refused_connections = 0;  // closed at once: over the connection caps
  std::uint64_t accept_errors = 0;        // failed accepts (out of descriptors), each backed off
  std::uint64_t token_tries_refused = 0;  // requests refused while their address guessed too often
  std::uint64_t commands_refused = 0;     // commands over the rate limit, answered with its refusal
};

class ConsoleServer {
public:
  ConsoleServer(ConsoleOptions options, CommandSink sink);
  ~ConsoleServer();  // stops
  ConsoleServer(const ConsoleServer&) = delete;
  ConsoleServer& operator=(const ConsoleServer&) = delete;

  // Binds and starts the I/O thread. Throws InputError for a bad bind address or a missing page
  // folder, RuntimeFailure when the port cannot be bound. (The constructor throws InputError
  // for TLS files that cannot be used.)
  void start();
  void stop();

  unsigned short port() const;
  const std::string& token() const;
  std::string url() const;  // http(s)://ADDRESS:PORT/?token=TOKEN
  std::string url_without_token() const;  // what is printed when the user gave the token

  // From one producer thread (the simulation thread): never blocks, never allocates once the
  // buffers have grown to the table's size.
  void publish(const Snapshot& snapshot);

  ConsoleStats stats() const;

  // The terrain map served from now on (a new scenario's), thread-safe.
  void set_map_json(std::string map_json);
  // What GET /api/session answers (the running scenario's name and title), thread-safe. Its
  // "trainee" (a name, or null) is also given in every state (GET /api/state, telemetry).
  void set_session_info(nlohmann::json info);
  // One exercise event of the running session (ConsoleComponent::forward_exercise), from the
  // simulation thread: kept for the clients that connect later and sent to every client once.
  // set_session_info (a new session) forgets them. Takes a lock the I/O thread holds briefly;
  // events are rare (a penalty, a message), so this never slows a step.
  void post_event(nlohmann::json event);
  // What the final message says when the server stops ("ended from the console", ...).
  void set_end_reason(std::string why);

  struct Hub;

private:
  std::shared_ptr<Hub> hub_;
  struct Runner;
  std::unique_ptr<Runner> runner_;
};

}  // namespace cabsim::console
