#pragma once
// The simulator's end of the cab link. The I/O thread only reassembles and parses $CABIN lines
// and hands the latest frame, the counters and the link state to the simulation thread through
// a LatestMailbox; it never touches simulation state. Whether the link is alive is decided on
// the I/O side's steady clock (no valid line for link_timeout_s), so a stalled simulation thread
// cannot make a dead link look alive or a live one look dead.
#include <chrono>
#include <cstdint>
#include <memory>
#include <string_view>

#include "cab_io/cab_protocol.hpp"
#include "cab_io/link_transport.hpp"
#include "sim/core/mailbox.hpp"

namespace cabsim::cab {

struct CabLinkDef {
  double link_timeout_s = 0.1;     // CONTRACT's default
  double reopen_interval_s = 0.5;  // serial: retry period after the device vanished
};

struct CabLinkSnapshot {
  CabInFrame frame;                // the latest valid line
  bool has_frame = false;          // false until the first valid line
  bool link_ok = false;            // a valid line within link_timeout_s, on the I/O side's clock
  bool port_open = true;           // serial: false while the device is gone
  CabInStats stats;
  std::uint64_t reopens = 0;       // serial: times the device came back
  std::chrono::steady_clock::time_point last_valid{};  // I/O side's clock
};

class CabLink {
public:
  // Opens the link now (InputError when it cannot) and starts its I/O thread.
  explicit CabLink(const LinkUri& uri, CabLinkDef def = {});
  ~CabLink();
  CabLink(const CabLink&) = delete;
  CabLink& operator=(const CabLink&) = delete;

  // The newest state. Simulation thread only (the mailbox has one reader); every caller on that
  // thread (input source, output component) sees the same value.
  const CabLinkSnapshot& latest();

  // Sends one line (without its "\r\n", which is added). Any thread.
  void send_line(std::string_view line);

  std::uint16_t local_port() const;
  const LinkUri& uri() const;

private:
  struct IoSide;
  std::unique_ptr<IoSide> io_;
  LatestMailbox<CabLinkSnapshot> mailbox_;
  CabLinkSnapshot current_;
  std::unique_ptr<LinkTransport> transport_;  // last: stopped (joined) first on destruction
};

}  // namespace cabsim::cab
