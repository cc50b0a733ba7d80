// The console server over a bare signal table, with a small simulation loop on its own thread
// that applies set requests between steps as Session does, and, like Session, runs no component
// while paused.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <thread>
#include <vector>

#include <sys/resource.h>
#include <sys/times.h>
#include <unistd.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "sim/console/console_component.hpp"
#include "sim/console/console_server.hpp"
#include "sim/core/error.hpp"

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using nlohmann::json;
using namespace std::chrono_literals;
using namespace cabsim;
using namespace cabsim::console;

namespace {

// What Session does with request_set: queue under a short lock, apply at the next step.
struct RequestQueue {
  std::mutex mutex;
  std::vector<std::pair<std::string, double>> pending;
  void push(const std::string& s, double v) {
    std::lock_guard<std::mutex> lock(mutex);
    pending.emplace_back(s, v);
  }
  void apply(SignalTable& table) {
    std::vector<std::pair<std::string, double>> sets;
    {
      std::lock_guard<std::mutex> lock(mutex);
      sets.swap(pending);
    }
    for (const auto& [name, value] : sets)
      if (const auto id = table.find(name)) table.try_set(*id, value);
  }
};

class ConsoleServerTest : public ::testing::Test {
protected:
  void SetUp() override {
    time_ = table_.add("session/time", {.unit = "s"});
    speed_ = table_.add_real("vehicle/speed", "m/s", "forward speed");
    x_ = table_.add_real("vehicle/x", "m");
    y_ = table_.add_real("vehicle/y", "m");
    table_.add("session/paused", {.unit = "bool", .kind = SignalKind::boolean, .access = SignalAccess::writable, .min = 0, .max = 1});
    table_.add("session/estop", {.unit = "bool", .kind = SignalKind::boolean, .access = SignalAccess::writable, .min = 0, .max = 1});
    table_.add("surface/mud/mu_scale", {.access = SignalAccess::writable, .min = 0.0, .max = 2.0, .initial = 0.6});
    table_.add("input/gear", {.unit = "index", .kind = SignalKind::integer, .access = SignalAccess::writable, .min = -1, .max = 9});
    paused_id_ = table_.resolve("session/paused");
    for (std::size_t i = 0; i < padding_signals(); ++i) table_.add_real("pad/signal_" + std::to_string(i), "m");

    ConsoleOptions o;
    o.content_dir = CABSIM_CONSOLE_CONTENT;
    o.token = "secret-token-123";
    o.request_timeout_s = 2.0;  // idle connections close within a test's time
    CommandSink sink;
    sink.set = [this](const std::string& s, double v) { requests_.push(s, v); };
    sink.reset = [this] { ++resets_; };
    server_ = std::make_unique<ConsoleServer>(o, sink);
    server_->start();
    component_ = std::make_unique<ConsoleComponent>(table_, *server_);
    sim_ = std::thread([this] { simulate(); });
  }

  void TearDown() override {
    stop_ = true;
    sim_.join();
    server_->stop();
  }

  virtual std::size_t padding_signals() const { return 0; }

  // 10 ms external steps in real time.
  void simulate() {
    std::int64_t step = 0;
    double t = 0.0;
    auto next = std::chrono::steady_clock::now();
    while (!stop_) {
      next += 10ms;
      std::this_thread::sleep_until(next);
      const double late_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - next).count();
      requests_.apply(table_);
      if (table_.value(paused_id_) != 0.0) continue;
      t += 0.01;
      time_.set(t);
      speed_.set(5.0 + 3.0 * std::sin(t));
      x_.set(10.0 * std::cos(t * 0.5));
      y_.set(10.0 * std::sin(t * 0.5));
      const auto t0 = std::chrono::steady_clock::now();
      component_->on_external_step({step++, t, 0.01});
      const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
      std::lock_guard<std::mutex> lock(step_mutex_);
      step_us_.push_back(us);
      late_us_.push_back(late_us);
    }
  }

  struct Reply {
    unsigned status = 0;
    std::string body;
    std::string content_type;
  };
  Reply get(const std::string& target, const std::string& bearer = "", std::size_t extra_header_bytes = 0) {
    net::io_context ioc;
    tcp::socket socket(ioc);
    socket.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), server_->port()));
    http::request<http::empty_body> req{http::verb::get, target, 11};
    req.set(http::field::host, "127.0.0.1");
    if (!bearer.empty()) req.set(http::field::authorization, "Bearer " + bearer);
    if (extra_header_bytes) req.set("X-Padding", std::string(extra_header_bytes, 'a'));
    http::write(socket, req);
    beast::flat_buffer buffer;
    http::response<http::string_body> res;
    http::read(socket, buffer, res);
    return {res.result_int(), res.body(), std::string(res[http::field::content_type])};
  }
  std::string tok() const { return server_->token(); }

  std::unique_ptr<websocket::stream<tcp::socket>> connect_ws(net::io_context& ioc, const std::string& target) {
    auto ws = std::make_unique<websocket::stream<tcp::socket>>(ioc);
    ws->next_layer().connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), server_->port()));
    ws->handshake("127.0.0.1", target);
    return ws;
  }
  static json read_json(websocket::stream<tcp::socket>& ws) {
    beast::flat_buffer b;
    ws.read(b);
    return json::parse(beast::buffers_to_string(b.data()));
  }
  // The next message that is not telemetry.
  static json read_reply(websocket::stream<tcp::socket>& ws) {
    for (;;) {
      json j = read_json(ws);
      if (j["type"] != "telemetry") return j;
    }
  }
  static json command(websocket::stream<tcp::socket>& ws, const std::string& text) {
    ws.text(true);
    ws.write(net::buffer(text));
    return read_reply(ws);
  }
  double state_value(const std::string& name) {
    const Reply r = get("/api/state", tok());
    return json::parse(r.body)["signals"][name].get<double>();
  }

  SignalTable table_;
  Signal time_, speed_, x_, y_;
  SignalId paused_id_ = 0;
  RequestQueue requests_;
  std::atomic<int> resets_{0};
  std::unique_ptr<ConsoleServer> server_;
  std::unique_ptr<ConsoleComponent> component_;
  std::thread sim_;
  std::atomic<bool> stop_{false};
  std::mutex step_mutex_;
  std::vector<double> step_us_;
  std::vector<double> late_us_;  // wake-up lateness of the loop: the machine's, reported, not asserted
};

TEST_F(ConsoleServerTest, EveryRequestNeedsTheToken) {
  EXPECT_EQ(get("/").status, 401u);
  EXPECT_EQ(get("/api/state").status, 401u);
  EXPECT_EQ(get("/?token=wrong").status, 401u);
  EXPECT_EQ(get("/api/state", "wrong").status, 401u);
  EXPECT_EQ(get("/?token=" + tok().substr(0, tok().size() - 1)).status, 401u);
  const Reply page = get("/?token=" + tok());
  EXPECT_EQ(page.status, 200u);
  EXPECT_NE(page.body.find("<html"), std::string::npos);
  EXPECT_EQ(page.content_type, "text/html; charset=utf-8");
  EXPECT_EQ(get("/", tok()).status, 200u);
  EXPECT_EQ(get("/app.js", tok()).status, 200u);

  // A WebSocket upgrade without the token: declined with 401.
  net::io_context ioc;
  websocket::stream<tcp::socket> ws(ioc);
  ws.next_layer().connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), server_->port()));
  beast::error_code ec;
  ws.handshake("127.0.0.1", "/ws", ec);
  EXPECT_EQ(ec, websocket::error::upgrade_declined);
  tcp::socket raw(ioc);
  raw.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), server_->port()));
  http::request<http::empty_body> up{http::verb::get, "/ws?token=nope", 11};
  up.set(http::field::host, "127.0.0.1");
  up.set(http::field::connection, "Upgrade");
  up.set(http::field::upgrade, "websocket");
  up.set(http::field::sec_websocket_key, "dGhlIHNhbXBsZSBub25jZQ==");
  up.set(http::field::sec_websocket_version, "13");
  http::write(raw, up);
  beast::flat_buffer buffer;
  http::response<http::string_body> res;
  http::read(raw, buffer, res);
  EXPECT_EQ(res.result_int(), 401u);
  EXPECT_NE(res.body().find("token"), std::string::npos);
  EXPECT_EQ(server_->stats().unauthorized, 7u);
}

TEST_F(ConsoleServerTest, MadeTokenIsLongAndRandom) {
  const std::string a = make_token(), b = make_token();
  EXPECT_EQ(a.size(), 32u);
  EXPECT_NE(a, b);
  EXPECT_EQ(a.find_first_not_of("0123456789abcdef"), std::string::npos);
}

TEST_F(ConsoleServerTest, StateAndSignalsAreJson) {
  std::this_thread::sleep_for(150ms);
  const Reply r = get("/api/state", tok());
  ASSERT_EQ(r.status, 200u);
  EXPECT_EQ(r.content_type, "application/json");
  const json j = json::parse(r.body);
  EXPECT_GT(j["step"].get<int>(), 0);
  EXPECT_GT(j["time_s"].get<double>(), 0.0);
  const double speed = j["signals"]["vehicle/speed"].get<double>();
  EXPECT_GE(speed, 2.0);
  EXPECT_LE(speed, 8.0);
  EXPECT_DOUBLE_EQ(j["signals"]["surface/mud/mu_scale"].get<double>(), 0.6);
  EXPECT_EQ(j["signals"].size(), table_.size());

  const json s = json::parse(get("/api/signals", tok()).body);
  ASSERT_EQ(s.size(), table_.size());
  bool found = false;
  for (const auto& e : s) {
    if (e["name"] == "surface/mud/mu_scale") {
      found = true;
      EXPECT_TRUE(e["writable"].get<bool>());
      EXPECT_DOUBLE_EQ(e["min"].get<double>(), 0.0);
      EXPECT_DOUBLE_EQ(e["max"].get<double>(), 2.0);
    }
    if (e["name"] == "vehicle/speed") {
      EXPECT_FALSE(e["writable"].get<bool>());
      EXPECT_EQ(e["unit"], "m/s");
      EXPECT_TRUE(e["min"].is_null());  // unbounded
    }
  }
  EXPECT_TRUE(found);
  EXPECT_EQ(get("/api/map", tok()).status, 404u);  // no terrain given
  EXPECT_EQ(get("/api/nothing", tok()).status, 404u);
  EXPECT_GT(json::parse(get("/api/track", tok()).body)["points"].size(), 0u);
}

TEST_F(ConsoleServerTest, TheTraineeIsInTheStateAndTheSessionInfo) {
  std::this_thread::sleep_for(150ms);
  const json before = json::parse(get("/api/state", tok()).body);
  ASSERT_TRUE(before.contains("trainee"));
  EXPECT_TRUE(before["trainee"].is_null()) << "no session named a trainee";
  server_->set_session_info({{"scenario", "default"}, {"title", "t"}, {"vehicle", "v"}, {"trainee", "Pte. Jan Novák"}});
  EXPECT_EQ(json::parse(get("/api/state", tok()).body)["trainee"], "Pte. Jan Novák");
  EXPECT_EQ(json::parse(get("/api/session", tok()).body)["trainee"], "Pte. Jan Novák");
  server_->set_session_info({{"scenario", "default"}, {"title", "t"}, {"vehicle", "v"}, {"trainee", nullptr}});
  EXPECT_TRUE(json::parse(get("/api/state", tok()).body)["trainee"].is_null()) << "the next session names none";
}

TEST_F(ConsoleServerTest, PathTraversalIsRefused) {
  for (const char* t : {"/../../../../etc/passwd", "/%2e%2e/%2e%2e/%2e%2e/etc/passwd", "/..%2f..%2f..%2fetc%2fpasswd",
                        "/.hidden", "/a/../../index.html", "/%5c..%5c..%5cetc%5cpasswd"}) {
    const Reply r = get(std::string(t) + (std::string(t).find('?') == std::string::npos ? "?" : "&") + "token=" + tok());
    EXPECT_EQ(r.status, 403u) << t;
    EXPECT_EQ(r.body.find("root:"), std::string::npos) << t;
  }
  EXPECT_EQ(get("/%zz?token=" + tok()).status, 400u);
  EXPECT_EQ(get("/%00?token=" + tok()).status, 400u);
  EXPECT_EQ(get("/no_such_file.js?token=" + tok()).status, 404u);

  // A symbolic link out of the folder is refused by the canonical-path check.
  namespace fs = std::filesystem;
  const fs::path root = fs::temp_directory_path() / ("cabsim_console_root_" + std::to_string(::getpid()));
  fs::create_directories(root);
  std::ofstream(root / "index.html") << "<html></html>";
  fs::remove(root / "out");
  fs::create_directory_symlink("/etc", root / "out");
  const fs::path canon = fs::canonical(root);
  EXPECT_EQ(resolve_static(canon, "/index.html").result, StaticLookup::found);
  EXPECT_EQ(resolve_static(canon, "/").result, StaticLookup::found);
  EXPECT_EQ(resolve_static(canon, "/out/passwd").result, StaticLookup::forbidden);
  EXPECT_EQ(resolve_static(canon, "relative").result, StaticLookup::bad_request);
  fs::remove_all(root);
}

TEST_F(ConsoleServerTest, OversizedHeadersGetOneErrorReply) {
  EXPECT_EQ(get("/api/state", tok(), 16 * 1024).status, 431u);
  EXPECT_EQ(get("/api/state", tok()).status, 200u);  // the server goes on
}

TEST_F(ConsoleServerTest, WebSocketStreamsTelemetryAtTwentyHertz) {
  net::io_context ioc;
  auto ws = connect_ws(ioc, "/ws?token=" + tok());
  const json hello = read_json(*ws);
  EXPECT_EQ(hello["type"], "hello");
  EXPECT_TRUE(hello["reset_available"].get<bool>());
  int frames = 0;
  double first_t = -1, last_t = -1;
  const auto t0 = std::chrono::steady_clock::now();
  while (frames < 20) {
    const json j = read_json(*ws);
    if (j["type"] != "telemetry") continue;
    ++frames;
    const double t = j["time_s"].get<double>();
    if (first_t < 0) first_t = t;
    last_t = t;
    EXPECT_TRUE(j["signals"].contains("vehicle/speed"));
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(wall, 2.0) << "20 frames must take about 1 s at 20 Hz (>= 10 Hz)";
  EXPECT_GT(last_t, first_t) << "simulation time moves in the telemetry";
  ws->close(websocket::close_code::normal);
}

TEST_F(ConsoleServerTest, SetChangesAWritableSignalAndPauseStopsTime) {
  net::io_context ioc;
  auto ws = connect_ws(ioc, "/ws?token=" + tok());
  EXPECT_EQ(read_json(*ws)["type"], "hello");
  const json ack = command(*ws, R"({"cmd":"set","signal":"surface/mud/mu_scale","value":0.25,"id":7})");
  EXPECT_EQ(ack["type"], "ack") << ack.dump();
  EXPECT_EQ(ack["id"], 7);
  bool changed = false;
  for (int i = 0; i < 50 && !changed; ++i) {
    std::this_thread::sleep_for(20ms);
    changed = state_value("surface/mud/mu_scale") == 0.25;
  }
  EXPECT_TRUE(changed);

  EXPECT_EQ(command(*ws, R"({"cmd":"pause"})")["type"], "ack");
  std::this_thread::sleep_for(200ms);
  const double t1 = state_value("session/time");
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(state_value("session/time"), t1) << "paused: time stands still";
  EXPECT_EQ(command(*ws, R"({"cmd":"resume"})")["type"], "ack");
  std::this_thread::sleep_for(300ms);
  EXPECT_GT(state_value("session/time"), t1);

  EXPECT_EQ(command(*ws, R"({"cmd":"estop"})")["type"], "ack");
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(state_value("session/estop"), 1.0);
  EXPECT_EQ(command(*ws, R"({"cmd":"engage"})")["type"], "ack");
  EXPECT_EQ(command(*ws, R"({"cmd":"reset"})")["type"], "ack");
  EXPECT_EQ(resets_.load(), 1);
  const json stop = command(*ws, R"({"cmd":"stop"})");
  EXPECT_EQ(stop["type"], "error");
  EXPECT_NE(stop["error"].get<std::string>().find("not available"), std::string::npos);
}

TEST_F(ConsoleServerTest, HostileMessagesGetOneErrorEachAndNothingIsApplied) {
  net::io_context ioc;
  auto ws = connect_ws(ioc, "/ws?token=" + tok());
  EXPECT_EQ(read_json(*ws)["type"], "hello");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{not json", "malformed JSON"},
      {"", "malformed JSON"},
      {"[1,2,3]", "JSON object"},
      {R"({"cmd":42})", "\"cmd\" must be a string"},
      {R"({"command":"pause"})", "missing \"cmd\""},
      {R"({"cmd":"paus"})", "did you mean 'pause'?"},
      {R"({"cmd":"launch_missiles"})", "unknown command"},
      {R"({"cmd":"pause","extra":1})", "unknown key 'extra'"},
      {R"({"cmd":"set","signal":"surface/mud/mu_scal","value":1})", "did you mean 'surface/mud/mu_scale'?"},
      {R"({"cmd":"set","signal":"vehicle/speed","value":1})", "read-only"},
      {R"({"cmd":"set","signal":"surface/mud/mu_scale","value":5})", "[0, 2]"},
      {R"({"cmd":"set","signal":"surface/mud/mu_scale","value":"fast"})", "must be a number"},
      {R"({"cmd":"set","signal":"surface/mud/mu_scale"})", "needs \"value\""},
      {R"({"cmd":"set","signal":7,"value":1})", "\"signal\" must be a string"},
      {R"({"cmd":"set","signal":"session/paused","value":0.5})", "0 or 1"},
      {R"({"cmd":"set","signal":"input/gear","value":1.5})", "not whole"},
      {R"({"cmd":"set","signal":"surface/mud/mu_scale","value":1e999})", "malformed JSON"},
      {R"({"cmd":"pause","id":{"a":1}})", "\"id\" must be"},
      {std::string(100, '[') + std::string(100, ']'), "nested too deeply"},
  };
  for (const auto& [text, expected] : cases) {
    const json r = command(*ws, text);
    EXPECT_EQ(r["type"], "error") << text;
    EXPECT_NE(r["error"].get<std::string>().find(expected), std::string::npos) << text << " -> " << r.dump();
  }
  ws->binary(true);
  ws->write(net::buffer(std::string("\x01\x02")));
  const json bin = read_reply(*ws);
  EXPECT_NE(bin["error"].get<std::string>().find("binary"), std::string::npos);
  std::this_thread::sleep_for(100ms);
  EXPECT_DOUBLE_EQ(state_value("surface/mud/mu_scale"), 0.6) << "nothing applied";
  EXPECT_EQ(state_value("session/paused"), 0.0);
  EXPECT_GE(server_->stats().command_errors, cases.size() + 1);
}

TEST_F(ConsoleServerTest, OversizedMessageIsRefusedAndTheConnectionGoesOn) {
  net::io_context ioc;
  auto ws = connect_ws(ioc, "/ws?token=" + tok());
  EXPECT_EQ(read_json(*ws)["type"], "hello");
  // 70 KiB in one frame, then 200 KiB in fragments of one message.
  const json r = command(*ws, R"({"cmd":"set","signal":"surface/mud/mu_scale","value":1,"pad":")" + std::string(70 * 1024, 'x') + "\"}");
  EXPECT_EQ(r["type"], "error");
  EXPECT_NE(r["error"].get<std::string>().find("at most 65536"), std::string::npos) << r.dump();
  ws->auto_fragment(true);
  ws->write_buffer_bytes(4096);
  const json r2 = command(*ws, std::string(200 * 1024, ' '));
  EXPECT_NE(r2["error"].get<std::string>().find("refused"), std::string::npos) << r2.dump();
  EXPECT_EQ(command(*ws, R"({"cmd":"pause"})")["type"], "ack");
  EXPECT_EQ(command(*ws, R"({"cmd":"resume"})")["type"], "ack");
  std::this_thread::sleep_for(100ms);
  EXPECT_DOUBLE_EQ(state_value("surface/mud/mu_scale"), 0.6) << "the oversized set was not applied";
}

TEST_F(ConsoleServerTest, CommandFloodIsLimited) {
  net::io_context ioc;
  auto ws = connect_ws(ioc, "/ws?token=" + tok());
  EXPECT_EQ(read_json(*ws)["type"], "hello");
  ws->text(true);
  for (int i = 0; i < 60; ++i) ws->write(net::buffer(std::string(R"({"cmd":"set","signal":"input/gear","value":1})")));
  int acks = 0, limited = 0;
  for (int i = 0; i < 60; ++i) {
    const json r = read_reply(*ws);
    if (r["type"] == "ack") ++acks;
    else if (r["error"].get<std::string>().find("too many") != std::string::npos) ++limited;
  }
  EXPECT_GE(acks, 50);
  EXPECT_GE(limited, 1);
  EXPECT_EQ(acks + limited, 60);
}

TEST_F(ConsoleServerTest, SixteenClientsAtTwentyHertzNeverSlowTheSimulation) {
  {
    std::lock_guard<std::mutex> lock(step_mutex_);
    step_us_.clear();
    late_us_.clear();
  }
  constexpr int kClients = 16;
  std::vector<int> frames(kClients, 0);
  std::vector<std::thread> readers;
  std::atomic<int> failures{0};
  for (int c = 0; c < kClients; ++c) {
    readers.emplace_back([&, c] {
      try {
        net::io_context io;
        auto ws = connect_ws(io, "/ws?token=" + tok());
        const auto end = std::chrono::steady_clock::now() + 2s;
        while (std::chrono::steady_clock::now() < end) {
          if (read_json(*ws)["type"] == "telemetry") ++frames[c];
        }
        ws->close(websocket::close_code::normal);
      } catch (const std::exception&) {
        ++failures;
      }
    });
  }
  for (auto& t : readers) t.join();
  EXPECT_EQ(failures.load(), 0);
  for (int c = 0; c < kClients; ++c) EXPECT_GE(frames[c], 20) << "client " << c << " got < 10 Hz";
  std::vector<double> us, late;
  {
    std::lock_guard<std::mutex> lock(step_mutex_);
    us = step_us_;
    late = late_us_;
  }
  ASSERT_GT(us.size(), 100u);
  std::sort(late.begin(), late.end());
  std::sort(us.begin(), us.end());
  const double p99 = us[us.size() * 99 / 100];
  EXPECT_LT(p99, 1000.0) << "the console's share of an external step, p99 in us";
  std::cout << "[ console ] 16 clients: frames/2s min " << *std::min_element(frames.begin(), frames.end())
            << ", component step p99 " << p99 << " us, max " << us.back() << " us, telemetry skipped "
            << server_->stats().telemetry_dropped << ", loop wake-up lateness p99 " << late[late.size() * 99 / 100]
            << " us\n";
}

// Telemetry of 4000 signals (about 150 kB a frame, 3 MB/s) to a client that never reads: the
// kernel's buffers fill, the server skips that client's frames, and the simulation and a client
// that does read go on at full rate.
class ConsoleServerBigTableTest : public ConsoleServerTest {
protected:
  std::size_t padding_signals() const override { return 4000; }
};

TEST_F(ConsoleServerBigTableTest, AStalledClientNeverSlowsTheSimulationOrOthers) {
  net::io_context ioc;
  websocket::stream<tcp::socket> stalled(ioc);
  stalled.next_layer().open(tcp::v4());
  stalled.next_layer().set_option(net::socket_base::receive_buffer_size(4096));
  stalled.next_layer().connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), server_->port()));
  stalled.handshake("127.0.0.1", "/ws?token=" + tok());
  {
    std::lock_guard<std::mutex> lock(step_mutex_);
    step_us_.clear();
  }
  auto reader = connect_ws(ioc, "/ws?token=" + tok());
  int frames = 0;
  const auto end = std::chrono::steady_clock::now() + 4s;
  while (std::chrono::steady_clock::now() < end)
    if (read_json(*reader)["type"] == "telemetry") ++frames;
  EXPECT_GE(frames, 40) << "the reading client keeps >= 10 Hz";
  EXPECT_GT(server_->stats().telemetry_dropped, 0u) << "the stalled client's frames are skipped";
  std::vector<double> us;
  {
    std::lock_guard<std::mutex> lock(step_mutex_);
    us = step_us_;
  }
  ASSERT_GT(us.size(), 200u) << "the simulation kept stepping";
  std::sort(us.begin(), us.end());
  EXPECT_LT(us[us.size() * 99 / 100], 1000.0);
  std::cout << "[ console ] 4000 signals, one stalled client: reader frames/4s " << frames << ", skipped "
            << server_->stats().telemetry_dropped << ", component step p99 " << us[us.size() * 99 / 100] << " us\n";
}

// A burst far over the rate limit from a client that reads only afterwards: every command is
// answered (an ack, or the limit's refusal), in order, and the connection stays open (the reply
// queue used to overflow and drop the client).
TEST_F(ConsoleServerTest, ABurstOfCommandsIsAnsweredNotDisconnected) {
  net::io_context ioc;
  auto ws = connect_ws(ioc, "/ws?token=" + tok());
  EXPECT_EQ(read_json(*ws)["type"], "hello");
  constexpr int kBurst = 400;
  std::thread writer([&ws] {
    for (int i = 0; i < kBurst; ++i)
      ws->write(net::buffer("{\"cmd\":\"set\",\"signal\":\"input/gear\",\"value\":1,\"id\":" + std::to_string(i) + "}"));
  });
  std::this_thread::sleep_for(300ms);  // the burst lands before anything is read
  int acks = 0, limited = 0, next_id = 0;
  for (int i = 0; i < kBurst; ++i) {
    const json r = read_reply(*ws);
    if (r["type"] == "ack") ++acks, next_id = r["id"].get<int>() + 1;
    else if (r["error"].get<std::string>().find("too many commands") != std::string::npos) ++limited;
  }
  writer.join();
  EXPECT_EQ(acks + limited, kBurst);
  EXPECT_GE(acks, 50);
  EXPECT_GE(limited, kBurst / 2);
  EXPECT_GT(next_id, 0);
  std::this_thread::sleep_for(1100ms);  // the bucket refills
  EXPECT_EQ(command(*ws, R"({"cmd":"pause"})")["type"], "ack") << "still connected, commands accepted again";
  EXPECT_EQ(server_->stats().commands_refused, static_cast<std::uint64_t>(limited));
}

// A browser's WebSocket from another page (a site the instructor has open beside the console)
// is refused: its Origin is not the console's own. One without an Origin (a script) is held to
// the token alone.
TEST_F(ConsoleServerTest, AWebSocketFromAnotherOriginIsRefused) {
  const auto upgrade = [&](const std::string& origin) {
    net::io_context ioc;
    tcp::socket socket(ioc);
    socket.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), server_->port()));
    http::request<http::empty_body> req{http::verb::get, "/ws?token=" + tok(), 11};
    req.set(http::field::host, "127.0.0.1:" + std::to_string(server_->port()));
    req.set(http::field::connection, "Upgrade");
    req.set(http::field::upgrade, "websocket");
    req.set(http::field::sec_websocket_version, "13");
    req.set(http::field::sec_websocket_key, "dGhlIHNhbXBsZSBub25jZQ==");
    if (!origin.empty()) req.set(http::field::origin, origin);
    http::write(socket, req);
    beast::flat_buffer buffer;
    http::response_parser<http::empty_body> res;
    res.skip(true);  // the head only: a 101 has no body, a refusal's is not needed
    http::read_header(socket, buffer, res);
    return res.get().result_int();
  };
  EXPECT_EQ(upgrade("http://evil.example"), 403u);
  EXPECT_EQ(upgrade("http://127.0.0.1:1"), 403u) << "another port is another origin";
  EXPECT_EQ(upgrade("https://127.0.0.1:" + std::to_string(server_->port())), 403u) << "another scheme too";
  EXPECT_EQ(upgrade("http://127.0.0.1:" + std::to_string(server_->port())), 101u);
  EXPECT_EQ(upgrade(""), 101u);
}

// Ten wrong tokens from one address, then one a second: meanwhile every request from it is
// refused with 429, the right token too (so that guessing stays slow); other addresses are not.
TEST_F(ConsoleServerTest, WrongTokensAreRateLimitedPerAddress) {
  for (int i = 0; i < 10; ++i) EXPECT_EQ(get("/api/state?token=guess" + std::to_string(i)).status, 401u) << i;
  EXPECT_EQ(get("/api/state?token=guess10").status, 429u);
  EXPECT_EQ(get("/api/state", tok()).status, 429u) << "no guess gets through while the address is limited";
  EXPECT_GE(server_->stats().token_tries_refused, 2u);
  // Another address (loopback 127.0.0.2) is not limited.
  net::io_context ioc;
  tcp::socket other(ioc);
  other.open(tcp::v4());
  other.bind(tcp::endpoint(net::ip::make_address("127.0.0.2"), 0));
  other.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), server_->port()));
  http::request<http::empty_body> req{http::verb::get, "/api/signals", 11};
  req.set(http::field::host, "127.0.0.1");
  req.set(http::field::authorization, "Bearer " + tok());
  http::write(other, req);
  beast::flat_buffer buffer;
  http::response<http::string_body> res;
  http::read(other, buffer, res);
  EXPECT_NE(res.result_int(), 429u);
  std::this_thread::sleep_for(1200ms);  // one try back
  EXPECT_NE(get("/api/signals", tok()).status, 429u);
}

TEST(ConsoleProtocol, TokensCompareByDigest) {
  EXPECT_TRUE(token_matches("0123456789abcdef", "0123456789abcdef"));
  EXPECT_FALSE(token_matches("0123456789abcdef0", "0123456789abcdef")) << "a longer guess";
  EXPECT_FALSE(token_matches("0123456789abcde", "0123456789abcdef")) << "a shorter one";
  EXPECT_FALSE(token_matches("", ""));
  EXPECT_FALSE(token_matches("x", ""));
}

// The token from a file (its first line), else the command line's, else the environment's; a
// bad one names where it came from, never the token.
TEST(ConsoleProtocol, TokenFromAFileOrTheEnvironment) {
  const auto file = std::filesystem::temp_directory_path() / ("cabsim_console_token_test_" + std::to_string(::getpid()));
  std::ofstream(file) << "file-token-1234\r\nsecond line ignored\n";
  setenv("CABSIM_CONSOLE_TOKEN", "env-token-12345", 1);
  ChosenToken t = choose_console_token("", file);
  EXPECT_EQ(t.token, "file-token-1234") << "the line end (CR LF) is not part of it";
  EXPECT_EQ(t.from, file.string());
  t = choose_console_token("cmdline-token-1", "");
  EXPECT_EQ(t.token, "cmdline-token-1");
  EXPECT_EQ(t.from, "--console-token");
  t = choose_console_token("", "");
  EXPECT_EQ(t.token, "env-token-12345");
  EXPECT_EQ(t.from, "CABSIM_CONSOLE_TOKEN");
  unsetenv("CABSIM_CONSOLE_TOKEN");
  t = choose_console_token("", "");
  EXPECT_EQ(t.from, "");
  EXPECT_EQ(t.token.size(), 32u) << "none given: one is made";

  const auto error_of = [](const std::string& given, const std::filesystem::path& f) -> std::string {
    try {
      choose_console_token(given, f);
    } catch (const InputError& e) {
      return e.what();
    }
    return "(accepted)";
  };
  std::ofstream(file) << "secret7\n";
  EXPECT_EQ(error_of("", file), file.string() + ":1: a console token is 8 to 256 printable ASCII characters without spaces");
  std::ofstream(file) << "\nthe-token-on-line-2\n";
  EXPECT_EQ(error_of("", file), file.string() + ":1: the console token file's first line is empty");
  EXPECT_EQ(error_of("with space 123", ""), "--console-token: a console token is 8 to 256 printable ASCII characters without spaces");
  setenv("CABSIM_CONSOLE_TOKEN", std::string(257, 'x').c_str(), 1);
  EXPECT_EQ(error_of("", ""), "CABSIM_CONSOLE_TOKEN: a console token is 8 to 256 printable ASCII characters without spaces");
  unsetenv("CABSIM_CONSOLE_TOKEN");
  EXPECT_EQ(error_of("", "/dev/zero"), "/dev/zero: cannot read console token file: not a regular file (a device, FIFO or socket)");
  EXPECT_EQ(error_of("", file.string() + ".missing"), file.string() + ".missing: cannot open console token file (missing or unreadable)");
  std::filesystem::remove(file);
}

namespace {
double process_cpu_s() {
  tms t{};
  times(&t);
  return static_cast<double>(t.tms_utime + t.tms_stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}
std::size_t open_descriptors() {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator("/proc/self/fd")) ++n;
  return n;
}
}  // namespace

// Idle connections beyond the caps are closed at once and those within them after the request
// timeout; a client at another address is still served meanwhile.
TEST_F(ConsoleServerTest, IdleConnectionsAreCappedAndTimedOut) {
  net::io_context ioc;
  std::vector<std::unique_ptr<tcp::socket>> idle;
  for (int i = 0; i < 100; ++i) {
    auto s = std::make_unique<tcp::socket>(ioc);
    s->open(tcp::v4());
    s->bind(tcp::endpoint(net::ip::make_address("127.0.0.2"), 0));
    s->connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), server_->port()));
    idle.push_back(std::move(s));
  }
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(server_->stats().refused_connections, 36u) << "64 from one address at most";
  EXPECT_LE(server_->stats().connections, 64u);
  EXPECT_EQ(get("/api/signals", tok()).status, 200u) << "another address is served";
  std::this_thread::sleep_for(2500ms);  // the 2 s request timeout of the fixture
  EXPECT_EQ(server_->stats().connections, 0u) << "the idle ones were closed";
  std::size_t closed = 0;
  for (auto& s : idle) {
    char byte;
    beast::error_code ec;
    s->read_some(net::buffer(&byte, 1), ec);
    closed += ec == net::error::eof || ec == net::error::connection_reset;
  }
  EXPECT_EQ(closed, idle.size());
}

// Out of file descriptors the accept fails at once while the connections wait in the backlog:
// the server backs off instead of spinning (it used to take a whole core), and serves again when
// descriptors are free.
TEST_F(ConsoleServerTest, OutOfDescriptorsTheServerBacksOffInsteadOfSpinning) {
  rlimit old{};
  ASSERT_EQ(getrlimit(RLIMIT_NOFILE, &old), 0);
  net::io_context ioc;
  std::vector<std::unique_ptr<tcp::socket>> waiting;
  rlimit tight = old;
  tight.rlim_cur = open_descriptors() + 30;
  ASSERT_EQ(setrlimit(RLIMIT_NOFILE, &tight), 0);
  for (int i = 0; i < 20; ++i) {  // each takes a descriptor here and, once accepted, one in the server
    auto s = std::make_unique<tcp::socket>(ioc);
    beast::error_code ec;
    s->connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), server_->port()), ec);
    if (ec) break;
    waiting.push_back(std::move(s));
  }
  std::this_thread::sleep_for(200ms);
  const double cpu0 = process_cpu_s();
  std::this_thread::sleep_for(1000ms);
  const double cpu = process_cpu_s() - cpu0;
  const std::uint64_t errors = server_->stats().accept_errors;
  waiting.clear();
  ASSERT_EQ(setrlimit(RLIMIT_NOFILE, &old), 0);
  EXPECT_GT(errors, 0u) << "the accepts did fail for want of descriptors";
  EXPECT_LT(errors, 40u) << "and were retried with a back-off, not in a loop";
  EXPECT_LT(cpu, 0.5) << "the process's CPU seconds in one second";
  std::this_thread::sleep_for(1200ms);  // the back-off is at most a second
  EXPECT_EQ(get("/api/signals", tok()).status, 200u) << "served again once descriptors are free";
}

// Which --console-bind addresses are this machine's only (the others get a note without TLS).
TEST(ConsoleProtocol, LoopbackAddressesAreThisMachinesOnly) {
  for (const char* a : {"127.0.0.1", "127.0.0.2", "127.255.255.254", "::1"}) EXPECT_TRUE(is_loopback_address(a)) << a;
  for (const char* a : {"0.0.0.0", "::", "10.1.2.3", "192.168.0.10", "fe80::1", "128.0.0.1", "localhost", "", "127.0.0.1 "})
    EXPECT_FALSE(is_loopback_address(a)) << a;
}

TEST(ConsoleProtocol, CommandsWithoutStateOrSinkAreRefused) {
  CommandSink none;
  const json r = handle_command(R"({"cmd":"pause"})", nullptr, none);
  EXPECT_EQ(r["type"], "error");
  EXPECT_NE(r["error"].get<std::string>().find("no simulation state"), std::string::npos);
  SignalTable t;
  t.add("session/paused", {.kind = SignalKind::boolean, .access = SignalAccess::writable, .min = 0, .max = 1});
  const auto cat = SignalCatalog::of(t, 1);
  const json r2 = handle_command(R"({"cmd":"pause"})", cat.get(), none);
  EXPECT_NE(r2["error"].get<std::string>().find("not available"), std::string::npos);
  const json r3 = handle_command(R"({"cmd":"estop"})", cat.get(), CommandSink{[](const std::string&, double) {}, {}, {}, {}, {}, {}, {}, {}});
  EXPECT_NE(r3["error"].get<std::string>().find("session/estop"), std::string::npos) << r3.dump();
}

// The station's classroom command: needs the station's sink, a known action and a cab the
// station knows (or "*"); validated without a signal table (the station has none).
TEST(ConsoleProtocol, ClassroomCommandIsValidated) {
  std::vector<std::pair<std::string, std::string>> sent;
  CommandSink sink;
  sink.classroom_cabs = [] { return std::vector<std::string>{"a", "b"}; };
  sink.classroom = [&](const std::string& action, const std::string& cab) { sent.emplace_back(action, cab); };

  json r = handle_command(R"({"cmd":"classroom","action":"pause","cab":"a","id":7})", nullptr, sink);
  EXPECT_EQ(r["type"], "ack") << r.dump();
  EXPECT_EQ(r["cmd"], "classroom");
  EXPECT_EQ(r["action"], "pause");
  EXPECT_EQ(r["cab"], "a");
  EXPECT_EQ(r["id"], 7);
  r = handle_command(R"({"cmd":"classroom","action":"estop","cab":"*"})", nullptr, sink);
  EXPECT_EQ(r["type"], "ack") << r.dump();
  ASSERT_EQ(sent.size(), 2u);
  EXPECT_EQ(sent[1], (std::pair<std::string, std::string>{"estop", "*"}));

  auto refused = [&](const char* text, const char* says) {
    const json e = handle_command(text, nullptr, sink);
    EXPECT_EQ(e["type"], "error") << text;
    EXPECT_NE(e.value("error", std::string()).find(says), std::string::npos) << text << " -> " << e.dump();
  };
  refused(R"({"cmd":"classroom","action":"pasue","cab":"a"})", "unknown classroom action 'pasue' (did you mean 'pause'?)");
  refused(R"({"cmd":"classroom","action":"engage","cab":"a"})", "actions: pause, resume, estop");
  refused(R"({"cmd":"classroom","cab":"a"})", "needs \"action\"");
  refused(R"({"cmd":"classroom","action":"pause"})", "needs \"cab\"");
  refused(R"({"cmd":"classroom","action":"pause","cab":3})", "needs \"cab\"");
  refused(R"({"cmd":"classroom","action":"pause","cab":"c"})", "no cab 'c' in the classroom (cabs: a, b");
  refused(R"({"cmd":"classroom","action":"pause","cab":"a","signal":"x"})", "unknown key 'signal'");
  EXPECT_EQ(sent.size(), 2u) << "nothing refused was sent";

  const json none = handle_command(R"({"cmd":"classroom","action":"pause","cab":"a"})", nullptr, CommandSink{});
  EXPECT_NE(none.value("error", std::string()).find("instructor station"), std::string::npos) << none.dump();
  CommandSink empty_room = sink;
  empty_room.classroom_cabs = [] { return std::vector<std::string>{}; };
  const json nobody = handle_command(R"({"cmd":"classroom","action":"pause","cab":"a"})", nullptr, empty_room);
  EXPECT_NE(nobody.value("error", std::string()).find("no cabs now"), std::string::npos) << nobody.dump();
}

// A room's own route (ConsoleOptions::extra_api) behind the same token; the built-in routes and
// the 404 for the rest are unchanged; a classroom command over the WebSocket reaches the sink.
TEST(ConsoleServerExtra, ARoomsRouteAndClassroomCommand) {
  ConsoleOptions o;
  o.content_dir = CABSIM_CONSOLE_CONTENT;
  o.token = "secret-token-456";
  o.extra_api = [](std::string_view path) -> std::optional<json> {
    if (path == "/api/classroom") return json{{"cabs", json::array({{{"id", "a"}, {"trainee", "Jan \xff"}}})}};
    return std::nullopt;
  };
  std::mutex m;
  std::vector<std::string> sent;
  CommandSink sink;
  sink.classroom_cabs = [] { return std::vector<std::string>{"a"}; };
  sink.classroom = [&](const std::string& action, const std::string& cab) {
    std::lock_guard<std::mutex> lock(m);
    sent.push_back(action + " " + cab);
  };
  ConsoleServer server(o, sink);
  server.start();
  auto get = [&](const std::string& target, const std::string& bearer) {
    net::io_context ioc;
    tcp::socket socket(ioc);
    socket.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), server.port()));
    http::request<http::empty_body> req{http::verb::get, target, 11};
    req.set(http::field::host, "127.0.0.1");
    if (!bearer.empty()) req.set(http::field::authorization, "Bearer " + bearer);
    http::write(socket, req);
    beast::flat_buffer buffer;
    http::response<http::string_body> res;
    http::read(socket, buffer, res);
    return std::make_pair(res.result_int(), res.body());
  };
  const auto [status, body] = get("/api/classroom", "secret-token-456");
  EXPECT_EQ(status, 200u);
  const json j = json::parse(body);
  EXPECT_EQ(j["cabs"][0]["id"], "a");
  EXPECT_EQ(j["cabs"][0]["trainee"], "Jan \xef\xbf\xbd") << "a network's bad UTF-8 replaced, not a failed reply";
  EXPECT_EQ(get("/api/classroom", "").first, 401u);
  EXPECT_EQ(get("/api/nothing", "secret-token-456").first, 404u);
  EXPECT_EQ(get("/api/state", "secret-token-456").first, 503u) << "the built-in routes come first";

  net::io_context ioc;
  websocket::stream<tcp::socket> ws(ioc);
  ws.next_layer().connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), server.port()));
  ws.handshake("127.0.0.1", "/ws?token=secret-token-456");
  auto next = [&] {
    beast::flat_buffer b;
    ws.read(b);
    return json::parse(beast::buffers_to_string(b.data()));
  };
  const json hello = next();
  EXPECT_EQ(hello["classroom_available"], true);
  ws.text(true);
  ws.write(net::buffer(std::string(R"({"cmd":"classroom","action":"resume","cab":"a"})")));
  json reply = next();
  EXPECT_EQ(reply["type"], "ack") << reply.dump();
  ws.write(net::buffer(std::string(R"({"cmd":"classroom","action":"resume","cab":"zz"})")));
  reply = next();
  EXPECT_EQ(reply["type"], "error") << reply.dump();
  std::lock_guard<std::mutex> lock(m);
  EXPECT_EQ(sent, std::vector<std::string>{"resume a"});
}

TEST(ConsoleProtocol, QueryAndPercentDecoding) {
  EXPECT_EQ(query_param("a=1&token=ab%20c", "token").value(), "ab c");
  EXPECT_FALSE(query_param("a=1", "token").has_value());
  EXPECT_FALSE(query_param("token=%4", "token").has_value());
  EXPECT_TRUE(token_matches("abc", "abc"));
  EXPECT_FALSE(token_matches("abd", "abc"));
  EXPECT_FALSE(token_matches("", ""));
}

}  // namespace

// Exercise events: each reaches every open client once, as it happens; a client that connects
// later gets the session's events so far after its hello; GET /api/exercise lists them; a new
// session (set_session_info) forgets them.
TEST_F(ConsoleServerTest, ExerciseEventsReachEveryClientOnceAndLateClientsToo) {
  net::io_context ioc;
  auto early = connect_ws(ioc, "/ws?token=" + tok());
  EXPECT_EQ(read_json(*early)["type"], "hello");
  server_->post_event({{"kind", "message"}, {"t", 0.5}, {"text", "Weave between the cones"}});
  server_->post_event({{"kind", "penalty"}, {"t", 3.25}, {"what", "knocked over cone_2"}, {"penalty", 15.0}, {"score", 85.0}});
  const json a = read_reply(*early), b = read_reply(*early);
  EXPECT_EQ(a["type"], "exercise");
  EXPECT_EQ(a["n"], 0);
  EXPECT_EQ(a["event"]["text"], "Weave between the cones");
  EXPECT_EQ(b["n"], 1);
  EXPECT_EQ(b["event"]["what"], "knocked over cone_2");
  EXPECT_EQ(a["session"], b["session"]);

  auto late = connect_ws(ioc, "/ws?token=" + tok());
  EXPECT_EQ(read_json(*late)["type"], "hello");
  const json la = read_reply(*late), lb = read_reply(*late);
  EXPECT_EQ(la["n"], 0);
  EXPECT_EQ(lb["event"]["score"], 85.0);

  json listed = json::parse(get("/api/exercise", tok()).body);
  ASSERT_EQ(listed["events"].size(), 2u);
  EXPECT_EQ(listed["events"][1]["penalty"], 15.0);
  EXPECT_EQ(listed["session"], a["session"]);

  server_->set_session_info({{"scenario", "slalom"}, {"title", "t"}, {"vehicle", "v"}, {"trainee", nullptr}});
  listed = json::parse(get("/api/exercise", tok()).body);
  EXPECT_TRUE(listed["events"].empty());
  EXPECT_EQ(listed["session"], a["session"].get<int>() + 1);
  server_->post_event({{"kind", "message"}, {"t", 0.5}, {"text", "again"}});
  const json c = read_reply(*early);  // the early client got no event twice: the next is the new session's
  EXPECT_EQ(c["n"], 0);
  EXPECT_EQ(c["session"], listed["session"]);
  early->close(websocket::close_code::normal);
  late->close(websocket::close_code::normal);
}

// When the server stops (the last session ended) each client gets {"type": "ended"} and a clean
// close (1000), not a dropped connection: the page tells the two apart.
TEST_F(ConsoleServerTest, StoppingSendsEndedThenClosesCleanly) {
  net::io_context ioc;
  auto ws = connect_ws(ioc, "/ws?token=" + tok());
  EXPECT_EQ(read_json(*ws)["type"], "hello");
  server_->set_end_reason("ended from the console");
  std::thread stopper([this] { server_->stop(); });
  const json ended = read_reply(*ws);
  EXPECT_EQ(ended["type"], "ended");
  EXPECT_EQ(ended["why"], "ended from the console");
  EXPECT_TRUE(ended["time_s"].is_number());
  beast::flat_buffer b;
  beast::error_code ec;
  while (!ec) ws->read(b, ec);
  EXPECT_EQ(ec, websocket::error::closed) << ec.message();
  EXPECT_EQ(ws->reason().code, websocket::close_code::normal);
  stopper.join();
}
