#include "cab_io/cab_link.hpp"

#include <algorithm>

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>

namespace cabsim::cab {

using Clock = std::chrono::steady_clock;

namespace {
Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}
}  // namespace

// Everything that runs on the I/O thread.
struct CabLink::IoSide {
  IoSide(boost::asio::io_context& io, CabLinkDef d, LatestMailbox<CabLinkSnapshot>& m)
      : def(d), timeout(seconds(d.link_timeout_s)), watchdog(io), mailbox(m) {
    // Checking ten times per timeout bounds how late a lost link is noticed; 1..10 ms.
    period = std::clamp(timeout / 10, Clock::duration(std::chrono::milliseconds(1)),
                        Clock::duration(std::chrono::milliseconds(10)));
  }

  void on_bytes(const char* data, std::size_t size) {
    bool got = false;
    decoder.feed(data, size, [&](const CabInFrame& f) {
      state.frame = f;
      got = true;
    });
    if (got) {
      state.has_frame = true;
      state.last_valid = Clock::now();
      state.link_ok = true;
    }
    state.stats = decoder.stats();
    mailbox.publish(state);
  }

  void on_open(bool open) {
    state.port_open = open;
    if (open) {
      ++state.reopens;
      decoder.reset_sequence();  // a cab that restarted begins its count anew
    }
    mailbox.publish(state);
  }

  void arm() {
    watchdog.expires_after(period);
    watchdog.async_wait([this](boost::system::error_code ec) {
      if (ec) return;
      const bool ok = state.has_frame && Clock::now() - state.last_valid <= timeout;
      if (ok != state.link_ok) {
        state.link_ok = ok;
        mailbox.publish(state);
      }
      arm();
    });
  }

  CabLinkDef def;
  Clock::duration timeout;
  Clock::duration period{};
  boost::asio::steady_timer watchdog;
  LatestMailbox<CabLinkSnapshot>& mailbox;
  CabInDecoder decoder;
  CabLinkSnapshot state;
};

CabLink::CabLink(const LinkUri& uri, CabLinkDef def) {
  TransportDef tdef;
  tdef.udp_role = UdpRole::listen;
  tdef.reopen_interval_s = def.reopen_interval_s;
  // The transport opens the port first; the I/O side needs its io_context, so the callbacks reach
  // it through this object, and they cannot run before start().
  transport_ = std::make_unique<LinkTransport>(
      uri, tdef, [this](const char* d, std::size_t n) { io_->on_bytes(d, n); },
      [this](bool open) { io_->on_open(open); });
  io_ = std::make_unique<IoSide>(transport_->context(), def, mailbox_);
  io_->arm();
  transport_->start();
}

CabLink::~CabLink() {
  transport_->stop();
  io_.reset();  // its timer belongs to the transport's io_context, which must outlive it
}

const CabLinkSnapshot& CabLink::latest() {
  mailbox_.take(current_);
  return current_;
}

void CabLink::send_line(std::string_view line) {
  std::string bytes;
  bytes.reserve(line.size() + 2);
  bytes.append(line).append("\r\n");
  transport_->send(std::move(bytes));
}

std::uint16_t CabLink::local_port() const { return transport_->local_port(); }
const LinkUri& CabLink::uri() const { return transport_->uri(); }

}  // namespace cabsim::cab
