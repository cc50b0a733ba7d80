#include "cab_io/link_transport.hpp"

#include <array>
#include <charconv>
#include <chrono>
#include <deque>
#include <optional>
#include <thread>

#include <utility>  // Boost 1.74's asio/awaitable.hpp uses std::exchange without including it
#include <boost/asio.hpp>

#include "sim/core/error.hpp"

namespace cabsim::cab {

namespace asio = boost::asio;
using asio::ip::udp;

namespace {

[[noreturn]] void bad_uri(const std::string& uri, const std::string& why) {
  throw InputError("link URI '" + uri + "': " + why +
                   " (expected udp:HOST:PORT, serial:DEVICE or serial:DEVICE@BAUD)");
}

template <class T>
bool parse_unsigned(std::string_view text, T& out) {
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return !text.empty() && ec == std::errc() && ptr == text.data() + text.size();
}

}  // namespace

LinkUri parse_link_uri(const std::string& uri) {
  LinkUri out;
  out.text = uri;
  const std::string_view s(uri);
  if (s.starts_with("udp:")) {
    out.kind = LinkUri::Kind::udp;
    const std::string_view rest = s.substr(4);
    const std::size_t colon = rest.rfind(':');
    if (colon == std::string_view::npos || colon == 0) bad_uri(uri, "missing HOST or PORT");
    out.host = std::string(rest.substr(0, colon));
    if (!parse_unsigned(rest.substr(colon + 1), out.port)) bad_uri(uri, "PORT must be a number 0..65535");
    return out;
  }
  if (s.starts_with("serial:")) {
    out.kind = LinkUri::Kind::serial;
    const std::string_view rest = s.substr(7);
    const std::size_t at = rest.rfind('@');
    out.device = std::string(rest.substr(0, at));
    if (out.device.empty()) bad_uri(uri, "missing DEVICE");
    if (at != std::string_view::npos &&
        (!parse_unsigned(rest.substr(at + 1), out.baud) || out.baud < 50 || out.baud > 4000000))
      bad_uri(uri, "BAUD must be a number 50..4000000");
    return out;
  }
  bad_uri(uri, "unknown scheme");
}

struct LinkTransport::Impl {
  Impl(const LinkUri& u, TransportDef d, OnBytes b, OnOpen o)
      : uri(u), def(d), on_bytes(std::move(b)), on_open(std::move(o)), serial(io), socket(io), reopen_timer(io) {}

  LinkUri uri;
  TransportDef def;
  OnBytes on_bytes;
  OnOpen on_open;
  asio::io_context io;
  std::optional<asio::executor_work_guard<asio::io_context::executor_type>> work;
  std::thread thread;

  asio::serial_port serial;
  udp::socket socket;
  udp::endpoint remote;       // connect: the far end; listen: the last sender
  bool have_remote = false;
  udp::endpoint sender;       // filled by async_receive_from
  asio::steady_timer reopen_timer;
  std::array<char, 2048> read_buffer{};
  std::deque<std::string> writes;  // serial: front is in flight while writing
  bool writing = false;

  void open_serial() {
    serial.open(uri.device);
    serial.set_option(asio::serial_port_base::baud_rate(uri.baud));
    serial.set_option(asio::serial_port_base::character_size(8));
    serial.set_option(asio::serial_port_base::parity(asio::serial_port_base::parity::none));
    serial.set_option(asio::serial_port_base::stop_bits(asio::serial_port_base::stop_bits::one));
    serial.set_option(asio::serial_port_base::flow_control(asio::serial_port_base::flow_control::none));
  }

  void open_udp() {
    udp::resolver resolver(io);
    const auto results = resolver.resolve(udp::v4(), uri.host, std::to_string(uri.port));
    const udp::endpoint target = *results.begin();
    socket.open(udp::v4());
    if (def.udp_role == UdpRole::listen) {
      socket.bind(target);
    } else {
      socket.bind(udp::endpoint(udp::v4(), 0));
      remote = target;
      have_remote = true;
    }
  }

  void read_serial() {
    serial.async_read_some(asio::buffer(read_buffer), [this](boost::system::error_code ec, std::size_t n) {
      if (ec) return serial_lost();
      on_bytes(read_buffer.data(), n);
      read_serial();
    });
  }

  void read_udp() {
    socket.async_receive_from(asio::buffer(read_buffer), sender, [this](boost::system::error_code ec, std::size_t n) {
      if (ec == asio::error::operation_aborted) return;
      if (!ec) {
        if (def.udp_role == UdpRole::listen) {
          remote = sender;
          have_remote = true;
        }
        on_bytes(read_buffer.data(), n);
      }
      // Other errors (an ICMP port-unreachable from a peer that went away) are transient on UDP.
      read_udp();
    });
  }

  // The device went away (or broke): close it, tell the owner, and try again later.
  void serial_lost() {
    boost::system::error_code ignored;
    serial.close(ignored);
    writes.clear();
    writing = false;
    if (on_open) on_open(false);
    schedule_reopen();
  }

  void schedule_reopen() {
    reopen_timer.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(def.reopen_interval_s)));
    reopen_timer.async_wait([this](boost::system::error_code ec) {
      if (ec) return;
      try {
        open_serial();
      } catch (const boost::system::system_error&) {
        boost::system::error_code ignored;
        serial.close(ignored);
        return schedule_reopen();
      }
      if (on_open) on_open(true);
      read_serial();
    });
  }

  void enqueue(std::string bytes) {
    if (uri.kind == LinkUri::Kind::udp) {
      if (!have_remote) return;
      boost::system::error_code ignored;  // a datagram that cannot go is simply lost, like any UDP
      socket.send_to(asio::buffer(bytes), remote, 0, ignored);
      return;
    }
    if (!serial.is_open()) return;
    writes.push_back(std::move(bytes));
    while (writes.size() > def.max_queued_writes + (writing ? 1 : 0)) writes.erase(writes.begin() + (writing ? 1 : 0));
    if (!writing) write_next();
  }

  void write_next() {
    if (writes.empty() || !serial.is_open()) {
      writing = false;
      return;
    }
    writing = true;
    asio::async_write(serial, asio::buffer(writes.front()), [this](boost::system::error_code ec, std::size_t) {
      if (ec) {
        writing = false;
        if (ec != asio::error::operation_aborted) writes.clear();
        return;  // the read side notices a lost device and re-opens it
      }
      writes.pop_front();
      write_next();
    });
  }
};

LinkTransport::LinkTransport(const LinkUri& uri, TransportDef def, OnBytes on_bytes, OnOpen on_open)
    : impl_(std::make_unique<Impl>(uri, def, std::move(on_bytes), std::move(on_open))) {
  try {
    if (uri.kind == LinkUri::Kind::serial) impl_->open_serial();
    else impl_->open_udp();
  } catch (const boost::system::system_error& e) {
    throw InputError("link '" + uri.text + "': cannot open: " + e.code().message());
  }
}

LinkTransport::~LinkTransport() { stop(); }

boost::asio::io_context& LinkTransport::context() { return impl_->io; }

void LinkTransport::start() {
  if (impl_->thread.joinable()) return;
  impl_->work.emplace(impl_->io.get_executor());
  if (impl_->uri.kind == LinkUri::Kind::serial) impl_->read_serial();
  else impl_->read_udp();
  impl_->thread = std::thread([this] { impl_->io.run(); });
}

void LinkTransport::stop() {
  if (!impl_->thread.joinable()) return;
  impl_->io.stop();
  impl_->thread.join();
  impl_->work.reset();
}

void LinkTransport::send(std::string bytes) {
  asio::post(impl_->io, [impl = impl_.get(), b = std::move(bytes)]() mutable { impl->enqueue(std::move(b)); });
}

std::uint16_t LinkTransport::local_port() const {
  if (impl_->uri.kind != LinkUri::Kind::udp) return 0;
  boost::system::error_code ec;
  const auto ep = impl_->socket.local_endpoint(ec);
  return ec ? 0 : ep.port();
}

const LinkUri& LinkTransport::uri() const { return impl_->uri; }

}  // namespace cabsim::cab
