#include "sim/console/console_server.hpp"

#include <algorithm>
#include <chrono>
#include <deque>
#include <fstream>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/core/detect_ssl.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <boost/beast/version.hpp>
#include <boost/beast/websocket.hpp>
#include <boost/beast/websocket/ssl.hpp>

#include "sim/core/error.hpp"
#include "sim/core/input_file.hpp"
#include "sim/core/mailbox.hpp"
#include "sim/core/paths.hpp"

namespace cabsim::console {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

constexpr std::size_t kMaxMessageBytes = 64 * 1024;      // refused with an error reply
constexpr std::size_t kHardMessageBytes = 16 * 1024 * 1024;  // the connection is closed (1009)
constexpr std::size_t kMaxHeaderBytes = 8 * 1024;
constexpr std::size_t kMaxStaticBytes = 8 * 1024 * 1024;
constexpr std::size_t kMaxTrackPoints = 20000;
constexpr std::size_t kTelemetryBacklog = 4;   // frames waiting before a client skips telemetry
constexpr std::size_t kReplyBacklog = 64;      // messages waiting before a client is dropped
constexpr std::size_t kReadPauseBacklog = 16;  // replies waiting: stop reading until they drain
constexpr double kCommandsPerSecond = 50.0;
constexpr std::size_t kMaxConnections = 256;    // open HTTP and WebSocket connections, all clients
constexpr std::size_t kMaxPerAddress = 64;      // ... from one address
constexpr double kTokenTriesBurst = 10.0;       // wrong tokens an address may send at once,
constexpr double kTokenTriesPerSecond = 1.0;    // then one a second
constexpr std::size_t kMaxTlsFileBytes = 1024 * 1024;  // a PEM certificate chain or key

// A WebSocket client, plain or over TLS, as the telemetry broadcast sees it.
class WsClient {
public:
  virtual ~WsClient() = default;
  virtual void send(std::shared_ptr<const std::string> msg, bool droppable) = 0;
  // Sends what is queued, then closes the WebSocket (1000, normal).
  virtual void close_after_queue() = 0;
};

// Wrong-token attempts per client address, a token bucket each: a guesser gets kTokenTriesBurst
// tries, then one a second; while its bucket is empty every request from it is refused (429)
// without looking at the token, so guessing stays slow even when a guess is right. Requests
// without a token (a browser's /favicon.ico) are refused (401) but are no guess.
class TokenTries {
public:
  bool may_try(const std::string& address) {
    auto it = buckets_.find(address);
    if (it == buckets_.end()) return true;
    refill(it->second);
    return it->second.tries >= 1.0;
  }
  void failed(const std::string& address) {
    if (buckets_.size() >= 4096) forget_full();
    auto [it, added] = buckets_.try_emplace(address, Bucket{kTokenTriesBurst, Clock::now()});
    refill(it->second);
    it->second.tries = std::max(0.0, it->second.tries - 1.0);
  }

private:
  struct Bucket {
    double tries;
    Clock::time_point at;
  };
  static void refill(Bucket& b) {
    const auto now = Clock::now();
    b.tries = std::min(kTokenTriesBurst, b.tries + kTokenTriesPerSecond * std::chrono::duration<double>(now - b.at).count());
    b.at = now;
  }
  void forget_full() {
    for (auto it = buckets_.begin(); it != buckets_.end();) {
      refill(it->second);
      it = it->second.tries >= kTokenTriesBurst ? buckets_.erase(it) : std::next(it);
    }
    if (buckets_.size() >= 4096) buckets_.clear();  // a flood of addresses: start over rather than grow
  }
  std::map<std::string, Bucket> buckets_;
};

}  // namespace

struct ConsoleServer::Hub {
  ConsoleOptions options;
  CommandSink sink;
  std::string token;
  TokenDigest token_digest;  // what requests are compared with
  std::filesystem::path root;
  std::atomic<unsigned short> port{0};

  LatestMailbox<Snapshot> mailbox;  // writer: the simulation thread; reader: the I/O thread
  std::unique_ptr<ReviewService> reviews;  // its own worker thread

  mutable std::mutex map_mutex;  // the map changes with the scenario (set_map_json)
  std::shared_ptr<const std::string> map_json;
  std::shared_ptr<const std::string> session_info;  // also under map_mutex
  json trainee;  // the session info's "trainee" (null: none), also under map_mutex; in every state
  std::shared_ptr<const std::string> map() const {
    std::lock_guard<std::mutex> lock(map_mutex);
    return map_json;
  }

  // The running session's exercise events, each as the message it is sent as; writer: the
  // simulation thread (post_event), reader: the I/O thread.
  mutable std::mutex events_mutex;
  std::vector<std::shared_ptr<const std::string>> events;
  std::vector<json> event_bodies;
  std::uint64_t events_session = 0;  // counts set_session_info calls
  std::string end_reason = "the session ended";
  std::vector<std::shared_ptr<const std::string>> events_since(std::size_t& sent, std::uint64_t& session) const {
    std::lock_guard<std::mutex> lock(events_mutex);
    if (session != events_session) session = events_session, sent = 0;
    std::vector<std::shared_ptr<const std::string>> out(events.begin() + static_cast<std::ptrdiff_t>(std::min(sent, events.size())),
                                                        events.end());
    sent = events.size();
    return out;
  }
  // The first `n` events of `session` (what the open clients have been sent), for a new client.
  std::vector<std::shared_ptr<const std::string>> events_upto(std::size_t n, std::uint64_t session) const {
    std::lock_guard<std::mutex> lock(events_mutex);
    if (session != events_session) return {};  // the next broadcast sends the new session's to all
    return {events.begin(), events.begin() + static_cast<std::ptrdiff_t>(std::min(n, events.size()))};
  }
  void send_ended();

  // I/O thread only.
  Snapshot latest;
  Clock::time_point latest_at{};
  std::vector<std::weak_ptr<WsClient>> sessions;
  std::size_t events_broadcast = 0;        // the events every open client has been sent
  std::uint64_t events_broadcast_session = ~std::uint64_t{0};
  TokenTries token_tries;
  std::map<std::string, std::size_t> connections_from;  // open connections per client address
  std::unique_ptr<net::ssl::context> tls;                 // set: HTTPS and WSS only
  std::vector<std::array<double, 2>> track;
  std::uint64_t track_generation = ~std::uint64_t{0};
  std::optional<std::size_t> x_index, y_index;

  std::atomic<std::uint64_t> http_requests{0}, unauthorized{0}, commands{0}, command_errors{0}, telemetry_dropped{0};
  std::atomic<std::uint64_t> refused_connections{0}, accept_errors{0}, token_tries_refused{0}, commands_refused{0};
  std::atomic<std::size_t> clients{0}, connections{0};

  Clock::duration request_timeout() const {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.request_timeout_s));
  }

  // The caps on open connections (so that idle ones cannot use up the process's descriptors).
  bool admit(const std::string& address) {
    std::size_t& from = connections_from[address];
    if (connections.load() >= kMaxConnections || from >= kMaxPerAddress) {
      if (from == 0) connections_from.erase(address);
      return false;
    }
    ++from;
    ++connections;
    return true;
  }
  void release(const std::string& address) {
    --connections;
    auto it = connections_from.find(address);
    if (it != connections_from.end() && --it->second == 0) connections_from.erase(it);
  }

  // Takes the newest snapshot, if any arrived; updates the track. Returns true if one did.
  bool refresh() {
    const std::int64_t previous_step = latest.step;
    if (!mailbox.take(latest)) return false;
    latest_at = Clock::now();
    if (latest.step < previous_step) track.clear();  // a new session (reset, another scenario)
    if (latest.catalog && latest.catalog->generation != track_generation) {
      track_generation = latest.catalog->generation;
      auto find = [&](const char* n) -> std::optional<std::size_t> {
        const auto it = latest.catalog->index.find(n);
        return it == latest.catalog->index.end() ? std::nullopt : std::optional<std::size_t>(it->second);
      };
      x_index = find("vehicle/x");
      y_index = find("vehicle/y");
    }
    if (x_index && y_index && *x_index < latest.values.size() && *y_index < latest.values.size()) {
      const double x = latest.values[*x_index], y = latest.values[*y_index];
      if (std::isfinite(x) && std::isfinite(y) &&
          (track.empty() || std::hypot(x - track.back()[0], y - track.back()[1]) >= 0.5)) {
        if (track.size() >= kMaxTrackPoints) {  // keep the whole path at half the resolution
          std::size_t j = 0;
          for (std::size_t i = 0; i < track.size(); i += 2) track[j++] = track[i];
          track.resize(j);
        }
        track.push_back({x, y});
      }
    }
    return true;
  }

  double age_s() const {
    if (latest.step < 0) return -1.0;
    return std::chrono::duration<double>(Clock::now() - latest_at).count();
  }

  json state() {
    refresh();
    json j = state_json(latest);
    j["age_s"] = age_s();
    j["trainee"] = current_trainee();
    return j;
  }

  json current_trainee() const {
    std::lock_guard<std::mutex> lock(map_mutex);
    return trainee;
  }

  // A request without any token is not a guess; one with a wrong token is (the rate limit counts it).
  enum class TokenCheck { missing, wrong, right };
  TokenCheck check_token(const http::request<http::string_body>& req, std::string_view query) const {
    bool given = false;
    const auto auth = req.find(http::field::authorization);
    if (auth != req.end()) {
      const std::string_view v(auth->value().data(), auth->value().size());
      constexpr std::string_view bearer = "Bearer ";
      given = v.substr(0, bearer.size()) == bearer;
      if (given && token_matches(v.substr(bearer.size()), token_digest)) return TokenCheck::right;
    }
    if (const auto q = query_param(query, "token")) {
      if (token_matches(*q, token_digest)) return TokenCheck::right;
      given = true;
    }
    return given ? TokenCheck::wrong : TokenCheck::missing;
  }

  // A browser's WebSocket must come from the console's own page: its Origin (when it sends one;
  // other clients send none and are held to the token alone) is this server's scheme and Host.
  bool same_origin(const http::request<http::string_body>& req) const {
    const auto origin = req.find(http::field::origin);
    if (origin == req.end()) return true;
    const auto host = req.find(http::field::host);
    if (host == req.end()) return false;
    const std::string own = std::string(tls ? "https://" : "http://") + std::string(host->value());
    return beast::iequals(origin->value(), own);
  }

  void broadcast_telemetry();
};

namespace {

using Hub = ConsoleServer::Hub;

void split_target(std::string_view target, std::string_view& path, std::string_view& query) {
  const std::size_t q = target.find('?');
  path = target.substr(0, q);
  query = q == std::string_view::npos ? std::string_view() : target.substr(q + 1);
}

http::response<http::string_body> make_response(const http::request<http::string_body>& req, http::status status,
                                                std::string body, std::string_view type) {
  http::response<http::string_body> res{status, req.version()};
  res.set(http::field::server, "cabsim");
  res.set(http::field::content_type, beast::string_view(type.data(), type.size()));
  res.set(http::field::cache_control, "no-store");
  res.set("X-Content-Type-Options", "nosniff");
  res.keep_alive(req.keep_alive());
  res.body() = std::move(body);
  res.prepare_payload();
  if (req.method() == http::verb::head) res.body().clear();
  return res;
}

http::response<http::string_body> json_response(const http::request<http::string_body>& req, http::status status,
                                                const json& body) {
  return make_response(req, status, body.dump(), "application/json");
}

http::response<http::string_body> error_response(const http::request<http::string_body>& req, http::status status,
                                                 const std::string& what) {
  return json_response(req, status, json{{"error", what}});
}

using Response = http::response<http::string_body>;
using Request = http::request<http::string_body>;

// /api/recordings and /api/recordings/NAME/review: names only, never paths.
Response recordings_request(Hub& hub, const Request& req, std::string_view path, std::string_view query,
                            const std::string& address) {
  const std::string dir = hub.options.recordings_dir.string();
  if (path == "/api/recordings")
    return json_response(req, http::status::ok,
                         json{{"dir", dir.empty() ? json(nullptr) : json(dir)},
                              {"recordings", hub.reviews ? hub.reviews->list() : json::array()}});
  std::string_view rest = path.substr(16);
  constexpr std::string_view suffix = "/review";
  if (rest.size() <= suffix.size() || rest.substr(rest.size() - suffix.size()) != suffix)
    return error_response(req, http::status::not_found, "no such endpoint: /api/recordings/NAME/review");
  const auto name = percent_decode(rest.substr(0, rest.size() - suffix.size()));
  if (!name) return error_response(req, http::status::bad_request, "malformed recording name");
  if (!recording_path(hub.options.recordings_dir, *name))
    return error_response(req, http::status::forbidden, "a recording is named by its file name only (NAME.cbrec)");
  if (!hub.reviews) return error_response(req, http::status::not_found, "this session has no recordings folder");
  double limit_mps = -1.0;
  if (const auto v = query_param(query, "speed_limit_kmh")) {
    char* end = nullptr;
    const double kmh = std::strtod(v->c_str(), &end);
    if (v->empty() || *end != '\0' || !std::isfinite(kmh) || kmh <= 0.0 || kmh > 400.0)
      return error_response(req, http::status::bad_request, "speed_limit_kmh must be a number in (0, 400]");
    limit_mps = kmh / 3.6;
  }
  ReviewService::Answer a = hub.reviews->request(*name, limit_mps, address);
  if (a.text) return make_response(req, static_cast<http::status>(a.status), *a.text, "application/json");
  auto res = json_response(req, static_cast<http::status>(a.status), a.body);
  if (a.status == 503) res.set(http::field::retry_after, "2");
  return res;
}

// /api/configs and /api/configs/NAME: the files the forms edit (names only, from the sink's list).
Response configs_request(Hub& hub, const Request& req, std::string_view path) {
  if (path == "/api/configs") {
    json list = json::array();
    for (const auto& c : hub.sink.configs) list.push_back({{"name", c.name}, {"file", c.file ? c.file().string() : ""}});
    return json_response(req, http::status::ok, list);
  }
  const std::string_view name = path.substr(13);
  for (const auto& c : hub.sink.configs) {
    if (c.name != name || !c.file) continue;
    const std::filesystem::path file = c.file();
    std::error_code ec;
    const auto size = std::filesystem::file_size(file, ec);
    if (ec || size > kMaxStaticBytes) return error_response(req, http::status::not_found, "cannot read " + file.string());
    std::ifstream in(file, std::ios::binary);
    std::string text(static_cast<std::size_t>(size), '\0');
    if (!in.read(text.data(), static_cast<std::streamsize>(size)))
      return error_response(req, http::status::internal_server_error, "cannot read " + file.string());
    return json_response(req, http::status::ok, json{{"name", c.name}, {"file", file.string()}, {"text", text}});
  }
  return error_response(req, http::status::not_found, "no editable configuration of that name");
}

// /api/thumbnails and /api/thumbnail/N.png.
Response thumbnail_request(Hub& hub, const Request& req, std::string_view path) {
  const ThumbnailSource& t = hub.options.thumbnails;
  if (path == "/api/thumbnails") return json_response(req, http::status::ok, json{{"channels", t.channels}});
  if (t.channels.empty() || !t.png) return error_response(req, http::status::not_found, "this session does not render");
  std::string_view rest = path.substr(15);
  std::size_t n = 0, digits = 0;
  while (digits < rest.size() && digits < 3 && rest[digits] >= '0' && rest[digits] <= '9') n = n * 10 + (rest[digits++] - '0');
  if (digits == 0 || rest.substr(digits) != ".png" || n >= t.channels.size())
    return error_response(req, http::status::not_found, "thumbnails are /api/thumbnail/N.png, N < " + std::to_string(t.channels.size()));
  hub.refresh();
  std::string png = hub.latest.step < 0 ? std::string() : t.png(n, hub.latest.step);
  if (png.empty()) return error_response(req, http::status::not_found, "no image of this channel yet");
  return make_response(req, http::status::ok, std::move(png), "image/png");
}

// The token check every request passes, with the wrong-token limit of its address: nullopt when
// it may go on, else the refusal to send.
std::optional<Response> refuse_unauthorized(Hub& hub, const Request& req, std::string_view query, const std::string& address,
                                            std::string_view how) {
  if (!hub.token_tries.may_try(address)) {
    ++hub.token_tries_refused;
    auto res = error_response(req, http::status::too_many_requests, "too many wrong tokens from this address: wait a second");
    res.set(http::field::retry_after, "1");
    res.keep_alive(false);
    return res;
  }
  const Hub::TokenCheck check = hub.check_token(req, query);
  if (check == Hub::TokenCheck::right) return std::nullopt;
  ++hub.unauthorized;
  if (check == Hub::TokenCheck::wrong) hub.token_tries.failed(address);
  auto res = error_response(req, http::status::unauthorized, "missing or wrong token: " + std::string(how));
  res.set(http::field::www_authenticate, "Bearer realm=\"cabsim console\"");
  return res;
}

http::response<http::string_body> handle_request(Hub& hub, const http::request<http::string_body>& req,
                                                 const std::string& address) {
  ++hub.http_requests;
  std::string_view path, query;
  split_target(std::string_view(req.target().data(), req.target().size()), path, query);
  if (auto refusal = refuse_unauthorized(hub, req, query, address, "send 'Authorization: Bearer TOKEN' or '?token=TOKEN'"))
    return std::move(*refusal);
  if (req.method() != http::verb::get && req.method() != http::verb::head) {
    auto res = error_response(req, http::status::method_not_allowed, "only GET and HEAD are served");
    res.set(http::field::allow, "GET, HEAD");
    return res;
  }
  if (!req.body().empty()) return error_response(req, http::status::bad_request, "requests take no body");
  if (path == "/api/state") {
    hub.refresh();
    if (hub.latest.step < 0)
      return error_response(req, http::status::service_unavailable, "no simulation state yet");
    return json_response(req, http::status::ok, hub.state());
  }
  if (path == "/api/signals") {
    hub.refresh();
    if (!hub.latest.catalog) return error_response(req, http::status::service_unavailable, "no simulation state yet");
    return json_response(req, http::status::ok, signals_json(*hub.latest.catalog));
  }
  if (path == "/api/map") {
    const auto map = hub.map();
    if (!map || map->empty()) return error_response(req, http::status::not_found, "this session has no terrain map");
    return make_response(req, http::status::ok, *map, "application/json");
  }
  if (path == "/api/session") {
    std::shared_ptr<const std::string> info;
    {
      std::lock_guard<std::mutex> lock(hub.map_mutex);
      info = hub.session_info;
    }
    if (!info) return error_response(req, http::status::not_found, "no session described yet");
    return make_response(req, http::status::ok, *info, "application/json");
  }
  if (path == "/api/scenarios")
    return json_response(req, http::status::ok,
                         json{{"available", static_cast<bool>(hub.sink.scenario)},
                              {"scenarios", scenarios_json(hub.sink.scenarios_dir)},
                              {"exercises_available", static_cast<bool>(hub.sink.exercise)},
                              {"exercises", hub.sink.exercise ? exercises_json(hub.sink.exercises_dir) : json::array()}});
  if (path == "/api/recordings" || path.substr(0, 16) == "/api/recordings/") return recordings_request(hub, req, path, query, address);
  if (path == "/api/configs" || path.substr(0, 13) == "/api/configs/") return configs_request(hub, req, path);
  if (path == "/api/thumbnails" || path.substr(0, 15) == "/api/thumbnail/") return thumbnail_request(hub, req, path);
  if (path == "/api/exercise") {
    json j;
    {
      std::lock_guard<std::mutex> lock(hub.events_mutex);
      j = {{"session", hub.events_session}, {"events", hub.event_bodies}};
    }
    return json_response(req, http::status::ok, j);
  }
  if (path == "/api/track") {
    hub.refresh();
    return json_response(req, http::status::ok, json{{"points", hub.track}});
  }
  if (path == "/ws") return error_response(req, http::status::bad_request, "/ws takes a WebSocket upgrade");
  if (path.substr(0, 5) == "/api/" && hub.options.extra_api)
    if (std::optional<json> extra = hub.options.extra_api(path))  // what came from a network may not be UTF-8
      return make_response(req, http::status::ok, extra->dump(-1, ' ', false, json::error_handler_t::replace), "application/json");
  if (path.substr(0, 5) == "/api/") return error_response(req, http::status::not_found, "no such endpoint");

  const StaticFile f = resolve_static(hub.root, path);
  switch (f.result) {
    case StaticLookup::bad_request: return error_response(req, http::status::bad_request, "malformed path");
    case StaticLookup::forbidden:
      return error_response(req, http::status::forbidden, "path outside the console's folder refused");
    case StaticLookup::not_found: return error_response(req, http::status::not_found, "not found");
    case StaticLookup::found: break;
  }
  std::error_code ec;
  const auto size = std::filesystem::file_size(f.file, ec);
  if (ec || size > kMaxStaticBytes) return error_response(req, http::status::not_found, "not found");
  std::ifstream in(f.file, std::ios::binary);
  std::string body(static_cast<std::size_t>(size), '\0');
  if (!in.read(body.data(), static_cast<std::streamsize>(size)))
    return error_response(req, http::status::internal_server_error, "cannot read file");
  return make_response(req, http::status::ok, std::move(body), mime_type(f.file));
}

// One open connection's place under the caps (Hub::admit), given back when the last holder goes.
struct ConnectionSlot {
  ConnectionSlot(std::shared_ptr<Hub> h, std::string a) : hub(std::move(h)), address(std::move(a)) {}
  ConnectionSlot(const ConnectionSlot&) = delete;
  ConnectionSlot& operator=(const ConnectionSlot&) = delete;
  ~ConnectionSlot() { hub->release(address); }
  std::shared_ptr<Hub> hub;
  std::string address;
};

// Shuts a connection down: a TLS one says close_notify first (bounded by the stream's timeout).
void shut_down(beast::tcp_stream& stream, const std::shared_ptr<void>&) {
  beast::error_code ec;
  stream.socket().shutdown(tcp::socket::shutdown_send, ec);
}
void shut_down(beast::ssl_stream<beast::tcp_stream>& stream, const std::shared_ptr<void>& keep) {
  beast::get_lowest_layer(stream).expires_after(std::chrono::seconds(2));
  stream.async_shutdown([keep](beast::error_code) {});
}

template <class Stream>
class WsSession : public WsClient, public std::enable_shared_from_this<WsSession<Stream>> {
public:
  WsSession(Stream&& stream, std::shared_ptr<Hub> hub, std::shared_ptr<ConnectionSlot> slot)
      : ws_(std::move(stream)), hub_(std::move(hub)), slot_(std::move(slot)) {}
  ~WsSession() override {
    if (counted_) --hub_->clients;
  }

  void run(http::request<http::string_body> req) {
    websocket::stream_base::timeout t = websocket::stream_base::timeout::suggested(beast::role_type::server);
    t.idle_timeout = std::chrono::seconds(20);  // a dead client: pinged at 10 s, dropped at 20 s
    t.keep_alive_pings = true;
    ws_.set_option(t);
    ws_.set_option(websocket::stream_base::decorator(
        [](websocket::response_type& res) { res.set(http::field::server, "cabsim"); }));
    ws_.read_message_max(kHardMessageBytes);
    ++hub_->clients;
    counted_ = true;
    ws_.async_accept(req, beast::bind_front_handler(&WsSession::on_accept, this->shared_from_this()));
  }

  // Telemetry frames may be skipped for a client that lags; replies are not.
  void send(std::shared_ptr<const std::string> msg, bool droppable) override {
    if (!open_) return;
    if (droppable && queue_.size() >= kTelemetryBacklog) {
      ++hub_->telemetry_dropped;
      return;
    }
    if (queue_.size() >= kReplyBacklog) {  // not reading at all: let it go
      open_ = false;
      beast::get_lowest_layer(ws_).socket().close();
      return;
    }
    queue_.push_back(std::move(msg));
    if (queue_.size() == 1) do_write();
  }

  void close_after_queue() override {
    if (!open_ || closing_) return;
    closing_ = true;
    if (queue_.empty()) do_close();
  }

private:
  void do_close() {
    open_ = false;
    ws_.async_close(websocket::close_code::normal, [self = this->shared_from_this()](beast::error_code) {});
  }

  void on_accept(beast::error_code ec) {
    if (ec) return;
    open_ = true;
    last_refill_ = Clock::now();
    hub_->sessions.push_back(this->weak_from_this());
    json hello = {{"type", "hello"},
                  {"telemetry_hz", hub_->options.telemetry_hz},
                  {"max_message_bytes", kMaxMessageBytes},
                  {"commands", {"pause", "resume", "reset", "estop", "engage", "stop", "set", "scenario", "exercise", "config", "classroom"}},
                  {"classroom_available", static_cast<bool>(hub_->sink.classroom)},
                  {"reset_available", static_cast<bool>(hub_->sink.reset)},
                  {"stop_available", static_cast<bool>(hub_->sink.stop)},
                  {"scenario_available", static_cast<bool>(hub_->sink.scenario)},
                  {"exercise_available", static_cast<bool>(hub_->sink.exercise)},
                  {"configs", hub_->sink.configs.size()},
                  {"thumbnails", hub_->options.thumbnails.channels.size()},
                  {"recordings", static_cast<bool>(hub_->reviews)},
                  {"map", static_cast<bool>(hub_->map())}};
    send(std::make_shared<const std::string>(hello.dump()), false);
    for (auto& e : hub_->events_upto(hub_->events_broadcast, hub_->events_broadcast_session)) send(std::move(e), false);
    do_read();
  }

  // Reads in pieces so that a message over the limit is counted and thrown away as it comes,
  // never held: the client gets one error reply and the connection goes on.
  void do_read() {
    ws_.async_read_some(buffer_, 16 * 1024, beast::bind_front_handler(&WsSession::on_read, this->shared_from_this()));
  }

  void on_read(beast::error_code ec, std::size_t n) {
    if (ec) {  // closed, timed out, or over the hard limit (Beast has sent close 1009 then)
      open_ = false;
      return;
    }
    message_bytes_ += n;
    if (message_bytes_ > kMaxMessageBytes) buffer_.consume(buffer_.size());
    if (!ws_.is_message_done()) return do_read();
    json reply;
    if (message_bytes_ > kMaxMessageBytes) {
      reply = {{"type", "error"},
               {"error", "message of " + std::to_string(message_bytes_) + " bytes refused: at most " +
                             std::to_string(kMaxMessageBytes)}};
    } else if (!ws_.got_text()) {
      reply = {{"type", "error"}, {"error", "binary messages are not accepted: send JSON text"}};
    } else if (!take_token()) {
      ++hub_->commands_refused;
      reply = {{"type", "error"}, {"error", "too many commands: at most 50 a second"}};
    } else {
      const std::string text = beast::buffers_to_string(buffer_.data());
      hub_->refresh();
      reply = handle_command(text, hub_->latest.catalog.get(), hub_->sink);
    }
    buffer_.consume(buffer_.size());
    message_bytes_ = 0;
    ++hub_->commands;
    if (reply.value("type", "") == "error") ++hub_->command_errors;
    send(std::make_shared<const std::string>(reply.dump(-1, ' ', false, json::error_handler_t::replace)), false);
    // A burst of commands is answered, each with its ack or the rate limit's refusal: while its
    // replies wait to be written the client's next messages wait in the socket (TCP pushes back)
    // instead of piling up here, so a burst is never a reason to drop the client.
    if (queue_.size() >= kReadPauseBacklog) reading_paused_ = true;
    else do_read();
  }

  bool take_token() {
    const auto now = Clock::now();
    tokens_ = std::min(kCommandsPerSecond, tokens_ + kCommandsPerSecond * std::chrono::duration<double>(now - last_refill_).count());
    last_refill_ = now;
    if (tokens_ < 1.0) return false;
    tokens_ -= 1.0;
    return true;
  }

  void do_write() {
    ws_.text(true);
    ws_.async_write(net::buffer(*queue_.front()), beast::bind_front_handler(&WsSession::on_write, this->shared_from_this()));
  }

  void on_write(beast::error_code ec, std::size_t) {
    if (ec) {
      open_ = false;
      queue_.clear();
      return;
    }
    queue_.pop_front();
    if (!queue_.empty()) do_write();
    else if (closing_) return do_close();
    if (reading_paused_ && queue_.size() <= kReadPauseBacklog / 2) {
      reading_paused_ = false;
      do_read();
    }
  }

  websocket::stream<Stream> ws_;
  beast::flat_buffer buffer_;
  std::shared_ptr<Hub> hub_;
  std::shared_ptr<ConnectionSlot> slot_;
  std::deque<std::shared_ptr<const std::string>> queue_;
  bool open_ = false;
  bool counted_ = false;
  bool reading_paused_ = false;
  bool closing_ = false;  // the final message is queued: close once it is written
  std::size_t message_bytes_ = 0;
  double tokens_ = kCommandsPerSecond;
  Clock::time_point last_refill_{};
};

using TlsStream = beast::ssl_stream<beast::tcp_stream>;

// One connection's HTTP requests, over plain TCP or TLS; a WebSocket upgrade hands the stream
// on to a WsSession. `buffer` holds what was read before (the TLS detection's bytes).
template <class Stream>
class HttpSession : public std::enable_shared_from_this<HttpSession<Stream>> {
public:
  HttpSession(Stream&& stream, std::shared_ptr<Hub> hub, std::shared_ptr<ConnectionSlot> slot, beast::flat_buffer buffer = {})
      : stream_(std::move(stream)), buffer_(std::move(buffer)), hub_(std::move(hub)), slot_(std::move(slot)) {}

  void run() {
    net::dispatch(stream_.get_executor(), beast::bind_front_handler(&HttpSession::start, this->shared_from_this()));
  }

private:
  static constexpr bool kPlain = std::is_same_v<Stream, beast::tcp_stream>;

  void start() {
    if constexpr (kPlain) {
      do_read();
    } else {  // the TLS handshake first, within the request's time
      beast::get_lowest_layer(stream_).expires_after(hub_->request_timeout());
      stream_.async_handshake(net::ssl::stream_base::server, buffer_.data(),
                              [self = this->shared_from_this()](beast::error_code ec, std::size_t used) {
                                if (ec) return;  // not TLS after all, or a failed or timed-out handshake
                                self->buffer_.consume(used);
                                self->do_read();
                              });
    }
  }

  void do_read() {
    parser_.emplace();
    parser_->header_limit(kMaxHeaderBytes);
    parser_->body_limit(4096);
    // An idle or half-sent request (a client that connects and says nothing, or trickles its
    // headers) is closed after the request timeout, so such connections cannot pile up.
    beast::get_lowest_layer(stream_).expires_after(hub_->request_timeout());
    http::async_read(stream_, buffer_, *parser_, beast::bind_front_handler(&HttpSession::on_read, this->shared_from_this()));
  }

  void on_read(beast::error_code ec, std::size_t) {
    if (ec == http::error::end_of_stream || ec == beast::error::timeout || ec == net::error::operation_aborted ||
        ec == net::error::connection_reset || ec == net::error::eof || ec == net::ssl::error::stream_truncated)
      return close();
    if (ec) {  // a malformed or oversized request: one error reply, then close
      http::status status = http::status::bad_request;
      if (ec == http::error::header_limit) status = http::status::request_header_fields_too_large;
      else if (ec == http::error::body_limit) status = http::status::payload_too_large;
      http::request<http::string_body> bare_request{http::verb::get, "/", 11};
      bare_request.keep_alive(false);
      return write(error_response(bare_request, status, "bad request: " + ec.message()));
    }
    http::request<http::string_body> req = parser_->release();
    if (kPlain && hub_->tls) {  // plain HTTP on the HTTPS port: told so in plain words, then closed
      req.keep_alive(false);
      return write(error_response(req, http::status::bad_request,
                                  "this console is served over HTTPS only: use https:// in the address (a token sent "
                                  "over plain HTTP may have been seen on the network)"));
    }
    if (websocket::is_upgrade(req)) return upgrade(std::move(req));
    write(handle_request(*hub_, req, slot_->address));
  }

  void upgrade(http::request<http::string_body> req) {
    std::string_view path, query;
    split_target(std::string_view(req.target().data(), req.target().size()), path, query);
    ++hub_->http_requests;
    req.keep_alive(false);  // every refusal below ends the connection
    if (auto refusal = refuse_unauthorized(*hub_, req, query, slot_->address, "add '?token=TOKEN'")) return write(std::move(*refusal));
    if (!hub_->same_origin(req))
      return write(error_response(req, http::status::forbidden, "WebSocket from another page refused: its Origin is not this console's"));
    if (path != "/ws") return write(error_response(req, http::status::not_found, "WebSocket is served on /ws"));
    if (hub_->clients.load() >= hub_->options.max_clients)
      return write(error_response(req, http::status::service_unavailable, "too many console clients"));
    req.keep_alive(true);
    beast::get_lowest_layer(stream_).expires_never();
    std::make_shared<WsSession<Stream>>(std::move(stream_), hub_, slot_)->run(std::move(req));
  }

  void write(http::response<http::string_body> res) {
    auto sp = std::make_shared<http::response<http::string_body>>(std::move(res));
    response_ = sp;
    http::async_write(stream_, *sp, beast::bind_front_handler(&HttpSession::on_write, this->shared_from_this(), sp->need_eof()));
  }

  void on_write(bool close_after, beast::error_code ec, std::size_t) {
    if (ec) return;
    response_.reset();
    if (close_after) return close();
    do_read();
  }

  void close() { shut_down(stream_, this->shared_from_this()); }

  Stream stream_;
  beast::flat_buffer buffer_;
  std::shared_ptr<Hub> hub_;
  std::shared_ptr<ConnectionSlot> slot_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<void> response_;
};

// On the HTTPS port, the first bytes tell TLS from plain HTTP: a browser given an http:// address
// gets a plain answer saying to use https:// instead of a dropped connection.
class TlsDetector : public std::enable_shared_from_this<TlsDetector> {
public:
  TlsDetector(beast::tcp_stream&& stream, std::shared_ptr<Hub> hub, std::shared_ptr<ConnectionSlot> slot)
      : stream_(std::move(stream)), hub_(std::move(hub)), slot_(std::move(slot)) {}

  void run() {
    stream_.expires_after(hub_->request_timeout());  // a client that says nothing is closed
    beast::async_detect_ssl(stream_, buffer_, beast::bind_front_handler(&TlsDetector::on_detect, shared_from_this()));
  }

private:
  void on_detect(beast::error_code ec, bool tls) {
    if (ec) return;  // closed or timed out before a byte told
    if (tls)
      std::make_shared<HttpSession<TlsStream>>(TlsStream(std::move(stream_), *hub_->tls), hub_, slot_, std::move(buffer_))->run();
    else
      std::make_shared<HttpSession<beast::tcp_stream>>(std::move(stream_), hub_, slot_, std::move(buffer_))->run();
  }

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::shared_ptr<Hub> hub_;
  std::shared_ptr<ConnectionSlot> slot_;
};

}  // namespace

void ConsoleServer::Hub::broadcast_telemetry() {
  const bool fresh = refresh();
  // Forget closed sessions.
  sessions.erase(std::remove_if(sessions.begin(), sessions.end(), [](const auto& w) { return w.expired(); }), sessions.end());
  // Exercise events first, never skipped: a penalty seen once is in the page's list for good.
  for (const auto& e : events_since(events_broadcast, events_broadcast_session))
    for (const auto& w : sessions)
      if (auto s = w.lock()) s->send(e, false);
  if (sessions.empty() || latest.step < 0) return;
  json j = state_json(latest);
  j["type"] = "telemetry";
  j["fresh"] = fresh;
  j["age_s"] = age_s();
  j["catalog"] = latest.catalog ? latest.catalog->generation : 0;
  j["clients"] = clients.load();
  j["trainee"] = current_trainee();
  auto msg = std::make_shared<const std::string>(j.dump(-1, ' ', false, json::error_handler_t::replace));
  for (const auto& w : sessions)
    if (auto s = w.lock()) s->send(msg, true);
}

// The last word to every client before the server stops: the page then says the session ended
// instead of reconnecting to a server that is gone.
void ConsoleServer::Hub::send_ended() {
  std::string why;
  {
    std::lock_guard<std::mutex> lock(events_mutex);
    why = end_reason;
  }
  refresh();
  const json j = {{"type", "ended"}, {"why", why}, {"time_s", latest.step < 0 ? json(nullptr) : json(latest.time_s)}};
  auto msg = std::make_shared<const std::string>(j.dump(-1, ' ', false, json::error_handler_t::replace));
  for (const auto& w : sessions)
    if (auto s = w.lock()) {
      s->send(msg, false);
      s->close_after_queue();
    }
}

namespace {
// The server's TLS: TLS 1.2 or newer, the certificate chain and key from PEM files. Both files
// are needed; a file that is missing or unreadable, or a key that does not match, is an InputError.
std::unique_ptr<net::ssl::context> tls_context(const std::filesystem::path& cert, const std::filesystem::path& key) {
  if (cert.empty() || key.empty()) throw InputError("console TLS needs both a certificate (--console-tls-cert) and its key (--console-tls-key)");
  check_input_file(cert, kMaxTlsFileBytes, "console TLS certificate");
  check_input_file(key, kMaxTlsFileBytes, "console TLS key");
  auto ctx = std::make_unique<net::ssl::context>(net::ssl::context::tls_server);
  ctx->set_options(net::ssl::context::default_workarounds | net::ssl::context::no_sslv2 | net::ssl::context::no_sslv3 |
                   net::ssl::context::no_tlsv1 | net::ssl::context::no_tlsv1_1 | net::ssl::context::single_dh_use);
  boost::system::error_code ec;
  ctx->use_certificate_chain_file(cert.string(), ec);
  if (ec) throw InputError(cert.string(), 0, 0, "cannot use as the console's TLS certificate (PEM): " + ec.message());
  ctx->use_private_key_file(key.string(), net::ssl::context::pem, ec);
  if (ec) throw InputError(key.string(), 0, 0, "cannot use as the console's TLS key (PEM), or it is not the certificate's: " + ec.message());
  return ctx;
}
}  // namespace

struct ConsoleServer::Runner {
  net::io_context ioc{1};
  tcp::acceptor acceptor{ioc};
  net::steady_timer timer{ioc};
  net::steady_timer accept_backoff{ioc};
  std::chrono::milliseconds backoff{0};
  std::thread thread;
  std::shared_ptr<Hub> hub;
  std::chrono::nanoseconds period{50'000'000};
  Clock::time_point next{};

  void do_accept() {
    acceptor.async_accept(net::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
      if (ec == net::error::operation_aborted) return;
      if (ec) return retry_accept(ec);
      backoff = std::chrono::milliseconds(0);
      serve(std::move(socket));
      do_accept();
    });
  }

  // Out of descriptors (EMFILE, ENFILE) or memory the accept fails at once, again and again,
  // while the connection waits in the backlog: waiting before the next try, longer each time up
  // to a second, keeps the thread answering the clients it has instead of spinning.
  void retry_accept(beast::error_code ec) {
    ++hub->accept_errors;
    if (backoff.count() == 0) std::cerr << "cabsim: console: cannot accept a connection: " << ec.message() << "; retrying\n";
    backoff = std::clamp(backoff * 2, std::chrono::milliseconds(10), std::chrono::milliseconds(1000));
    accept_backoff.expires_after(backoff);
    accept_backoff.async_wait([this](beast::error_code e) {
      if (!e) do_accept();
    });
  }

  void serve(tcp::socket socket) {
    beast::error_code ec;
    const auto remote = socket.remote_endpoint(ec);
    if (ec) return;
    std::string address = remote.address().to_string();
    if (!hub->admit(address)) {  // over the caps: closed at once, its descriptor given back
      ++hub->refused_connections;
      socket.close(ec);
      return;
    }
    auto slot = std::make_shared<ConnectionSlot>(hub, std::move(address));
    if (hub->tls) std::make_shared<TlsDetector>(beast::tcp_stream(std::move(socket)), hub, std::move(slot))->run();
    else std::make_shared<HttpSession<beast::tcp_stream>>(beast::tcp_stream(std::move(socket)), hub, std::move(slot))->run();
  }

  void do_tick() {
    next += period;
    const auto now = Clock::now();
    if (next < now) next = now + period;  // fell behind: do not try to catch up
    timer.expires_at(next);
    timer.async_wait([this](beast::error_code ec) {
      if (ec) return;
      hub->broadcast_telemetry();
      do_tick();
    });
  }
};

ConsoleServer::ConsoleServer(ConsoleOptions options, CommandSink sink) : hub_(std::make_shared<Hub>()) {
  hub_->options = std::move(options);
  hub_->sink = std::move(sink);
  hub_->token = hub_->options.token.empty() ? make_token() : hub_->options.token;
  hub_->token_digest = token_digest(hub_->token);
  if (!hub_->options.map_json.empty()) hub_->map_json = std::make_shared<const std::string>(hub_->options.map_json);
  if (!hub_->options.recordings_dir.empty()) hub_->reviews = std::make_unique<ReviewService>(hub_->options.recordings_dir);
  if (hub_->options.telemetry_hz < 10.0 || hub_->options.telemetry_hz > 100.0)
    throw InputError("console telemetry rate must be 10 to 100 Hz");
  if (!hub_->options.tls_cert_file.empty() || !hub_->options.tls_key_file.empty())
    hub_->tls = tls_context(hub_->options.tls_cert_file, hub_->options.tls_key_file);
}

ConsoleServer::~ConsoleServer() { stop(); }

void ConsoleServer::start() {
  if (runner_) return;
  namespace fs = std::filesystem;
  const fs::path dir = hub_->options.content_dir.empty() ? resolve_content_path("content/console") : hub_->options.content_dir;
  std::error_code ec;
  hub_->root = fs::canonical(dir, ec);
  if (ec || !fs::is_directory(hub_->root)) throw InputError("console page folder " + dir.string() + " not found");

  boost::system::error_code bec;
  const auto address = net::ip::make_address(hub_->options.bind_address, bec);
  if (bec) throw InputError("console bind address '" + hub_->options.bind_address + "' is not an IP address");

  auto r = std::make_unique<Runner>();
  r->hub = hub_;
  r->period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / hub_->options.telemetry_hz));
  const tcp::endpoint endpoint(address, hub_->options.port);
  r->acceptor.open(endpoint.protocol(), bec);
  if (!bec) r->acceptor.set_option(net::socket_base::reuse_address(true), bec);
  if (!bec) r->acceptor.bind(endpoint, bec);
  if (!bec) r->acceptor.listen(net::socket_base::max_listen_connections, bec);
  if (bec)
    throw RuntimeFailure("console: cannot listen on " + hub_->options.bind_address + ":" +
                         std::to_string(hub_->options.port) + ": " + bec.message());
  hub_->port = r->acceptor.local_endpoint().port();
  r->do_accept();
  r->next = Clock::now();
  r->do_tick();
  Runner* raw = r.get();
  r->thread = std::thread([raw] {
    for (;;) {
      try {
        raw->ioc.run();
        return;
      } catch (const std::exception& e) {  // a handler that throws must not end the server
        std::cerr << "cabsim: console: " << e.what() << "\n";
      }
    }
  });
  runner_ = std::move(r);
}

void ConsoleServer::stop() {
  if (!runner_) return;
  // The final message and a clean close, given a second at most (a client that does not read
  // is not waited for).
  net::post(runner_->ioc, [hub = hub_] { hub->send_ended(); });
  for (int i = 0; i < 100 && hub_->clients.load() > 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  runner_->ioc.stop();
  if (runner_->thread.joinable()) runner_->thread.join();
  runner_.reset();  // destroys pending handlers and with them the sessions
}

unsigned short ConsoleServer::port() const { return hub_->port.load(); }
const std::string& ConsoleServer::token() const { return hub_->token; }

std::string ConsoleServer::url() const { return url_without_token() + "?token=" + hub_->token; }

std::string ConsoleServer::url_without_token() const {
  std::string host = hub_->options.bind_address;
  if (host.find(':') != std::string::npos) host = "[" + host + "]";
  return std::string(hub_->tls ? "https://" : "http://") + host + ":" + std::to_string(port()) + "/";
}

void ConsoleServer::publish(const Snapshot& snapshot) { hub_->mailbox.publish(snapshot); }

void ConsoleServer::set_session_info(json info) {
  json trainee = info.is_object() ? info.value("trainee", json(nullptr)) : json(nullptr);
  auto text = std::make_shared<const std::string>(info.dump(-1, ' ', false, json::error_handler_t::replace));
  {
    std::lock_guard<std::mutex> lock(hub_->events_mutex);
    hub_->events.clear();
    hub_->event_bodies.clear();
    ++hub_->events_session;
  }
  std::lock_guard<std::mutex> lock(hub_->map_mutex);
  hub_->session_info = std::move(text);
  hub_->trainee = std::move(trainee);
}

void ConsoleServer::post_event(json event) {
  std::lock_guard<std::mutex> lock(hub_->events_mutex);
  const json msg = {{"type", "exercise"}, {"session", hub_->events_session}, {"n", hub_->events.size()}, {"event", event}};
  hub_->events.push_back(std::make_shared<const std::string>(msg.dump(-1, ' ', false, json::error_handler_t::replace)));
  hub_->event_bodies.push_back(std::move(event));
}

void ConsoleServer::set_end_reason(std::string why) {
  std::lock_guard<std::mutex> lock(hub_->events_mutex);
  hub_->end_reason = std::move(why);
}

void ConsoleServer::set_map_json(std::string map_json) {
  auto m = map_json.empty() ? nullptr : std::make_shared<const std::string>(std::move(map_json));
  std::lock_guard<std::mutex> lock(hub_->map_mutex);
  hub_->map_json = std::move(m);
}

ConsoleStats ConsoleServer::stats() const {
  ConsoleStats s;
  s.http_requests = hub_->http_requests.load();
  s.unauthorized = hub_->unauthorized.load();
  s.commands = hub_->commands.load();
  s.command_errors = hub_->command_errors.load();
  s.telemetry_dropped = hub_->telemetry_dropped.load();
  s.clients = hub_->clients.load();
  s.connections = hub_->connections.load();
  s.refused_connections = hub_->refused_connections.load();
  s.accept_errors = hub_->accept_errors.load();
  s.token_tries_refused = hub_->token_tries_refused.load();
  s.commands_refused = hub_->commands_refused.load();
  return s;
}

}  // namespace cabsim::console
