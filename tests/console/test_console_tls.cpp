// The console on the school's network: HTTPS and WSS with a throwaway self-signed certificate
// made by `openssl req` at test time, spoken to by a real TLS client (Boost.Beast over OpenSSL)
// that verifies the certificate and its name; plain HTTP on the HTTPS port; the WebSocket's
// Origin over WSS; TLS files that cannot be used; a client that never starts its handshake.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <unistd.h>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <boost/beast/websocket.hpp>
#include <boost/beast/websocket/ssl.hpp>
#include <nlohmann/json.hpp>

#include "sim/console/console_server.hpp"
#include "sim/core/error.hpp"

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
namespace ssl = net::ssl;
namespace fs = std::filesystem;
using tcp = net::ip::tcp;
using nlohmann::json;
using namespace std::chrono_literals;
using namespace cabsim;
using namespace cabsim::console;

namespace {

const std::string kToken = "tls-token-12345";

struct Certificate {
  fs::path dir, cert, key;
};

// A self-signed certificate for "localhost", valid a day (made once per test process).
Certificate make_certificate(const std::string& name) {
  Certificate c;
  c.dir = fs::temp_directory_path() / ("cabsim_console_tls_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(c.dir);
  c.cert = c.dir / "cert.pem";
  c.key = c.dir / "key.pem";
  const std::string command = "openssl req -x509 -newkey rsa:2048 -nodes -subj /CN=localhost -days 1 -keyout '" +
                              c.key.string() + "' -out '" + c.cert.string() + "' 2>/dev/null";
  if (std::system(command.c_str()) != 0 || !fs::exists(c.cert)) throw std::runtime_error("cannot run: " + command);
  return c;
}
const Certificate& certificate() {
  static const struct Made {
    Certificate c = make_certificate("a");
    ~Made() { fs::remove_all(c.dir); }
  } made;
  return made.c;
}

class ConsoleTlsTest : public ::testing::Test {
protected:
  void SetUp() override {
    ConsoleOptions o;
    o.content_dir = CABSIM_CONSOLE_CONTENT;
    o.token = kToken;
    o.request_timeout_s = 1.0;
    o.tls_cert_file = certificate().cert;
    o.tls_key_file = certificate().key;
    server_ = std::make_unique<ConsoleServer>(o, CommandSink{});
    server_->start();
    client_tls_.load_verify_file(certificate().cert.string());  // trust exactly this certificate
    client_tls_.set_verify_mode(ssl::verify_peer);
  }
  void TearDown() override { server_->stop(); }

  tcp::endpoint endpoint() const { return {net::ip::make_address("127.0.0.1"), server_->port()}; }
  std::string origin() const { return "https://localhost:" + std::to_string(server_->port()); }

  // A TLS stream connected and handshaken as a browser would: SNI and the name checked.
  std::unique_ptr<beast::ssl_stream<beast::tcp_stream>> tls_connect(net::io_context& ioc) {
    auto s = std::make_unique<beast::ssl_stream<beast::tcp_stream>>(ioc, client_tls_);
    SSL_set_tlsext_host_name(s->native_handle(), "localhost");
    s->set_verify_callback(ssl::host_name_verification("localhost"));
    beast::get_lowest_layer(*s).expires_after(5s);
    beast::get_lowest_layer(*s).connect(endpoint());
    s->handshake(ssl::stream_base::client);
    return s;
  }

  http::response<http::string_body> https_get(const std::string& target) {
    net::io_context ioc;
    auto s = tls_connect(ioc);
    http::request<http::empty_body> req{http::verb::get, target, 11};
    req.set(http::field::host, "localhost:" + std::to_string(server_->port()));
    http::write(*s, req);
    beast::flat_buffer buffer;
    http::response<http::string_body> res;
    http::read(*s, buffer, res);
    return res;
  }

  ssl::context client_tls_{ssl::context::tls_client};
  std::unique_ptr<ConsoleServer> server_;
};

TEST_F(ConsoleTlsTest, AVerifyingClientGetsThePageOverHttps) {
  EXPECT_EQ(server_->url(), "https://127.0.0.1:" + std::to_string(server_->port()) + "/?token=" + kToken);
  const auto page = https_get("/?token=" + kToken);
  EXPECT_EQ(page.result_int(), 200u);
  EXPECT_NE(page.body().find("<html"), std::string::npos);
  EXPECT_EQ(https_get("/api/state").result_int(), 401u) << "the token is still needed";

  net::io_context ioc;
  auto s = tls_connect(ioc);
  const std::string version = SSL_get_version(s->native_handle());
  EXPECT_TRUE(version == "TLSv1.3" || version == "TLSv1.2") << version;
}

// TLS 1.2 is the oldest the server speaks: a client held to TLS 1.1 fails its handshake where
// the same client held to TLS 1.2 succeeds.
TEST_F(ConsoleTlsTest, AnOldProtocolIsRefused) {
  const auto handshake_at = [&](int version) {
    ssl::context ctx{ssl::context::tls_client};
    SSL_CTX_set_security_level(ctx.native_handle(), 0);  // let the client offer TLS 1.1 at all
    SSL_CTX_set_min_proto_version(ctx.native_handle(), version);
    SSL_CTX_set_max_proto_version(ctx.native_handle(), version);
    net::io_context ioc;
    beast::ssl_stream<beast::tcp_stream> s(ioc, ctx);
    beast::get_lowest_layer(s).expires_after(5s);
    beast::get_lowest_layer(s).connect(endpoint());
    beast::error_code ec;
    s.handshake(ssl::stream_base::client, ec);
    return ec;
  };
  EXPECT_FALSE(handshake_at(TLS1_2_VERSION)) << handshake_at(TLS1_2_VERSION).message();
  EXPECT_TRUE(handshake_at(TLS1_1_VERSION)) << "a TLS 1.1 handshake succeeded";
}

TEST_F(ConsoleTlsTest, PlainHttpOnTheHttpsPortIsToldToUseHttps) {
  net::io_context ioc;
  tcp::socket socket(ioc);
  socket.connect(endpoint());
  http::request<http::empty_body> req{http::verb::get, "/?token=" + kToken, 11};
  req.set(http::field::host, "localhost");
  http::write(socket, req);
  beast::flat_buffer buffer;
  http::response<http::string_body> res;
  http::read(socket, buffer, res);
  EXPECT_EQ(res.result_int(), 400u);
  EXPECT_NE(res.body().find("served over HTTPS only"), std::string::npos) << res.body();
  EXPECT_EQ(res.body().find(kToken), std::string::npos) << "the answer does not repeat the token";
  EXPECT_FALSE(res.keep_alive());
  char byte;
  beast::error_code ec;
  socket.read_some(net::buffer(&byte, 1), ec);
  EXPECT_EQ(ec, net::error::eof) << "and the connection is closed";
}

TEST_F(ConsoleTlsTest, WssStreamsFromThePagesOwnOriginOnly) {
  const auto open = [&](const std::string& origin, beast::error_code& ec) {
    net::io_context ioc;
    websocket::stream<beast::ssl_stream<beast::tcp_stream>> ws(std::move(*tls_connect(ioc)));
    beast::get_lowest_layer(ws).expires_never();
    ws.set_option(websocket::stream_base::decorator([origin](websocket::request_type& req) {
      if (!origin.empty()) req.set(http::field::origin, origin);
    }));
    ws.handshake("localhost:" + std::to_string(server_->port()), "/ws?token=" + kToken, ec);
    if (ec) return json();
    beast::flat_buffer b;
    ws.read(b);
    return json::parse(beast::buffers_to_string(b.data()));
  };
  beast::error_code ec;
  EXPECT_EQ(open(origin(), ec)["type"], "hello") << ec.message();
  open("http://localhost:" + std::to_string(server_->port()), ec);
  EXPECT_EQ(ec, websocket::error::upgrade_declined) << "the page's origin is https";
  open("https://evil.example", ec);
  EXPECT_EQ(ec, websocket::error::upgrade_declined);
  open("null", ec);
  EXPECT_EQ(ec, websocket::error::upgrade_declined) << "an opaque origin (a file:, data: or sandboxed page)";
}

// A client that connects and never says a word (nor starts its handshake) is closed after the
// request timeout (1 s here), so such connections cannot pile up.
TEST_F(ConsoleTlsTest, AClientThatNeverHandshakesIsClosed) {
  net::io_context ioc;
  tcp::socket socket(ioc);
  socket.connect(endpoint());
  const auto t0 = std::chrono::steady_clock::now();
  char byte;
  beast::error_code ec;
  socket.read_some(net::buffer(&byte, 1), ec);
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(ec, net::error::eof);
  EXPECT_GT(waited, 0.8);
  EXPECT_LT(waited, 3.0);
  // Its place under the caps is given back as the closed connection's handler ends, just after.
  const auto deadline = std::chrono::steady_clock::now() + 1s;
  while (server_->stats().connections != 0 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(5ms);
  EXPECT_EQ(server_->stats().connections, 0u);
}

// TLS files that cannot be used are one clear error naming the file.
TEST(ConsoleTls, UnusableFilesAreOneClearErrorNamingTheFile) {
  const auto error_of = [](const fs::path& cert, const fs::path& key) -> std::string {
    ConsoleOptions o;
    o.tls_cert_file = cert;
    o.tls_key_file = key;
    try {
      ConsoleServer server(o, CommandSink{});
    } catch (const InputError& e) {
      return e.what();
    }
    return "(accepted)";
  };
  const Certificate& c = certificate();
  const Certificate other = make_certificate("b");
  const fs::path garbage = c.dir / "garbage.pem";
  std::ofstream(garbage) << "-----BEGIN CERTIFICATE-----\nnot base64 at all\n-----END CERTIFICATE-----\n";

  EXPECT_EQ(error_of(c.cert, ""), "console TLS needs both a certificate (--console-tls-cert) and its key (--console-tls-key)");
  EXPECT_EQ(error_of("/no/cert.pem", c.key), "/no/cert.pem: cannot open console TLS certificate (missing or unreadable)");
  EXPECT_EQ(error_of(c.cert, "/dev/zero"), "/dev/zero: cannot read console TLS key: not a regular file (a device, FIFO or socket)");
  EXPECT_EQ(error_of(garbage, c.key).rfind(garbage.string() + ": cannot use as the console's TLS certificate (PEM)", 0), 0u)
      << error_of(garbage, c.key);
  EXPECT_EQ(error_of(c.cert, other.key).rfind(other.key.string() + ": cannot use as the console's TLS key", 0), 0u)
      << error_of(c.cert, other.key);
  EXPECT_EQ(error_of(c.cert, c.cert).rfind(c.cert.string() + ": cannot use as the console's TLS key", 0), 0u)
      << "a certificate given as the key";
  EXPECT_EQ(error_of(c.cert, c.key), "(accepted)");
  fs::remove_all(other.dir);
}

}  // namespace
