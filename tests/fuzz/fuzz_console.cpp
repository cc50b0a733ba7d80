// The instructor console's input: WebSocket command messages (JSON) and HTTP requests (Beast's
// parser, then the target's path and query as the server takes them apart).
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include "fuzz_support.hpp"
#include "sim/console/console_protocol.hpp"

using namespace cabsim;
namespace http = boost::beast::http;

namespace {
const console::SignalCatalog& catalog() {
  static const auto c = [] {
    SignalTable t;
    t.add("fault/brake_fade", {.unit = "", .access = SignalAccess::writable, .min = 0.0, .max = 1.0});
    t.add("conditions/fog_m", {.unit = "m", .access = SignalAccess::writable, .min = 10.0, .max = 10000.0});
    t.add("vehicle/speed", {.unit = "m/s"});
    return console::SignalCatalog::of(t, 1);
  }();
  return *c;
}

void http_request(std::string_view bytes) {
  http::request_parser<http::string_body> parser;
  parser.body_limit(64 * 1024);
  parser.header_limit(16 * 1024);
  boost::beast::error_code ec;
  parser.put(boost::asio::buffer(bytes.data(), bytes.size()), ec);
  if (ec || !parser.is_header_done()) return;
  const auto target = parser.get().target();
  const std::string_view t(target.data(), target.size());
  const auto q = t.find('?');
  const std::string_view path = t.substr(0, q), query = q == std::string_view::npos ? "" : t.substr(q + 1);
  if (const auto decoded = console::percent_decode(path))
    (void)console::resolve_static(std::filesystem::path(CABSIM_SOURCE_DIR) / "content/console", *decoded);
  (void)console::query_param(query, "token");
  (void)console::query_param(query, "speed_limit_kmh");
  (void)console::token_matches(console::query_param(query, "token").value_or(""), "0123456789abcdef0123456789abcdef");
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view text = fuzz::text_of(data + 1, size - 1);
  if (data[0] & 1) {
    http_request(text);
    return 0;
  }
  console::CommandSink sink;
  double last = 0.0;
  sink.set = [&](const std::string&, double v) { last = v; };
  sink.stop = [] {};
  sink.reset = [] {};
  sink.classroom_cabs = [] { return std::vector<std::string>{"a", "cab-2"}; };  // the station's command
  sink.classroom = [](const std::string&, const std::string&) {};
  const nlohmann::json reply = console::handle_command(text, &catalog(), sink);  // never throws
  if (!reply.contains("type")) __builtin_trap();
  (void)reply.dump();  // the reply is valid UTF-8 JSON even when the command was not
  return 0;
}
