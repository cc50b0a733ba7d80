#pragma once
// The live link to the motion computer. The simulation thread hands each frame over through a
// LatestMailbox (never waits, never allocates); a Boost.Asio io_context thread takes the latest,
// numbers it, encodes it and sends it — as a UDP datagram or SLIP-framed on a serial port — as
// soon as a new frame is there (polling the mailbox every millisecond), never closer together
// than half of `period_s`.
// With a moog: URI it speaks the Moog 6DOF2000E interface instead: a command every 1/60 s
// (the latest pose, repeated if no new one came, so the base's watchdog never trips), DOF mode
// first, then engage / new position / park by cabsim's platform state; the base's responses are
// decoded on the same thread and their machine state and fault word made available.
#include <array>
#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "motion/cueing.hpp"
#include "motion/link_protocol.hpp"
#include "sim/core/mailbox.hpp"

namespace cabsim::motion {

class PlatformLink {
public:
  // Throws InputError for a bad URI, RuntimeFailure when the port or socket cannot be opened.
  PlatformLink(const std::string& uri, double period_s);
  ~PlatformLink();
  PlatformLink(const PlatformLink&) = delete;
  PlatformLink& operator=(const PlatformLink&) = delete;

  void publish(const MotionFrame& frame) { mailbox_.publish(frame); }  // simulation thread
  std::uint64_t sent() const { return sent_.load(std::memory_order_relaxed); }
  std::uint64_t send_errors() const { return errors_.load(std::memory_order_relaxed); }

  struct MoogStatus {
    bool answered = false;     // a valid response came within the last 0.5 s
    int machine_state = -1;    // low four bits of the state word; −1 before any response
    std::uint32_t faults = 0;
    std::uint64_t malformed = 0;
  };
  bool is_moog() const { return moog_; }
  MoogStatus moog_status() const;  // any thread

private:
  struct Io;
  LatestMailbox<MotionFrame> mailbox_;
  std::unique_ptr<Io> io_;
  std::thread thread_;
  std::atomic<std::uint64_t> sent_{0}, errors_{0};
  bool moog_ = false;
  std::atomic<int> moog_state_{-1};
  std::atomic<std::uint32_t> moog_faults_{0};
  std::atomic<std::uint64_t> moog_malformed_{0};
  std::atomic<std::int64_t> moog_last_answer_ns_{0};
};

// What `cabsim platform-sim` checks on every datagram it receives.
struct LinkCheckLimits {
  PlatformGeometry geometry{};
  double period_s = 0.01;     // the rate the sender promised
  double tolerance = 1e-4;    // m and m/s slack for float32 rounding
};

struct LinkReport {
  std::uint64_t received = 0, valid = 0;
  std::uint64_t bad_size = 0, bad_magic = 0, bad_version = 0, bad_state = 0, bad_crc = 0, slip_dropped = 0;
  std::uint64_t sequence_gaps = 0, lost = 0, out_of_order = 0;
  std::uint64_t late = 0;              // arrival gaps longer than twice the period
  double mean_rate_hz = 0, max_interval_s = 0;
  std::uint64_t length_violations = 0, speed_violations = 0, jumps = 0;
  int last_state = -1;
  std::uint32_t last_sequence = 0;
  std::array<double, 6> last_lengths{};  // where the last valid datagram left the actuators, m
  std::string to_json() const;
};

class LinkChecker {
public:
  explicit LinkChecker(const LinkCheckLimits& limits) : limits_(limits) {}
  // One datagram (or SLIP frame) that arrived at `arrival_s` (receiver's clock).
  void check(std::span<const std::uint8_t> bytes, double arrival_s);
  void count_slip_dropped(std::uint64_t n) { report_.slip_dropped = n; }
  const LinkReport& report() const { return report_; }

private:
  LinkCheckLimits limits_;
  LinkReport report_{};
  std::optional<LinkRecord> last_;
  double first_arrival_ = 0, last_arrival_ = 0;
};

// Listens on `uri` for `duration_s` (wall clock) and checks everything that arrives.
LinkReport run_platform_sim(const std::string& uri, const LinkCheckLimits& limits, double duration_s);

}  // namespace cabsim::motion
