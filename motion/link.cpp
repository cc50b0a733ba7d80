#include "motion/link.hpp"

#include <chrono>
#include <cmath>

#include <utility>  // Boost 1.74 Asio uses std::exchange without including it (C++20)

#include <boost/asio.hpp>
#include <nlohmann/json.hpp>

#include "motion/moog.hpp"
#include "sim/core/error.hpp"

namespace cabsim::motion {

namespace asio = boost::asio;
using Clock = std::chrono::steady_clock;

struct PlatformLink::Io {
  asio::io_context context;
  asio::executor_work_guard<asio::io_context::executor_type> work{context.get_executor()};
  std::optional<asio::ip::udp::socket> udp;
  asio::ip::udp::endpoint target;
  std::optional<asio::serial_port> serial;
  asio::steady_timer timer{context};
  Clock::duration period{};
  Clock::time_point last_send{};
  std::uint32_t sequence = 0;
  Datagram datagram{};
  std::vector<std::uint8_t> framed;
  bool busy = false;
  std::function<void()> poll;
  // Moog: the frame repeated each period, the first commands select DOF mode, responses read here.
  bool moog = false;
  std::optional<MotionFrame> latest;
  int mode_commands_left = 30;
  std::array<std::uint8_t, 32> moog_command{};
  std::array<std::uint8_t, 256> rx{};
  asio::ip::udp::endpoint from;
  std::function<void()> receive;
};

namespace {
std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}
}  // namespace

PlatformLink::MoogStatus PlatformLink::moog_status() const {
  MoogStatus s;
  s.machine_state = moog_state_.load(std::memory_order_relaxed);
  s.faults = moog_faults_.load(std::memory_order_relaxed);
  s.malformed = moog_malformed_.load(std::memory_order_relaxed);
  const std::int64_t last = moog_last_answer_ns_.load(std::memory_order_relaxed);
  s.answered = last != 0 && now_ns() - last < 500'000'000;
  return s;
}

PlatformLink::PlatformLink(const std::string& uri_text, double period_s) : io_(std::make_unique<Io>()) {
  const LinkUri uri = parse_link_uri(uri_text);
  Io& io = *io_;
  moog_ = io.moog = uri.kind == LinkUri::Kind::moog;
  if (moog_) period_s = kMoogPeriod;
  // Moog: the base wants its commands at 60 Hz, so its period is kept closely. cabsim's own link
  // sends each new frame as soon as the 1 ms poll sees it, never closer than half a period: the
  // simulation publishes once per external step, so the rate is the step's. A gap of 0.95 of the
  // period was tried first and held frames back: with publishes exactly one period apart and the
  // sends quantised to the poll, the send's lag behind its publish did a random walk up to a whole
  // period (end to end p99 16-20 ms instead of one step + 2 ms, tests/motion/bench_end_to_end).
  io.period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period_s * (moog_ ? 0.95 : 0.5)));
  boost::system::error_code ec;
  if (uri.kind == LinkUri::Kind::udp || uri.kind == LinkUri::Kind::moog) {
    asio::ip::udp::resolver resolver(io.context);
    const auto found = resolver.resolve(asio::ip::udp::v4(), uri.host, std::to_string(uri.port), ec);
    if (ec || found.empty()) throw InputError("link URI '" + uri_text + "': cannot resolve '" + uri.host + "': " + ec.message());
    io.target = *found.begin();
    io.udp.emplace(io.context);
    io.udp->open(asio::ip::udp::v4(), ec);
    if (ec) throw RuntimeFailure("motion link: cannot open a UDP socket: " + ec.message());
  } else {
    io.serial.emplace(io.context);
    io.serial->open(uri.device, ec);
    if (ec) throw RuntimeFailure("motion link: cannot open " + uri.device + ": " + ec.message());
    io.serial->set_option(asio::serial_port::baud_rate(uri.baud), ec);
    if (!ec) io.serial->set_option(asio::serial_port::character_size(8), ec);
    if (!ec) io.serial->set_option(asio::serial_port::parity(asio::serial_port::parity::none), ec);
    if (!ec) io.serial->set_option(asio::serial_port::stop_bits(asio::serial_port::stop_bits::one), ec);
    if (ec) throw RuntimeFailure("motion link: cannot set " + std::to_string(uri.baud) + " 8N1 on " + uri.device + ": " + ec.message());
  }
  // Poll every millisecond: the latest frame goes out within ~1 ms of being published.
  io.poll = [this]() {
    Io& s = *io_;
    MotionFrame frame;
    const auto now = Clock::now();
    if (s.moog) {
      if (mailbox_.take(frame)) s.latest = frame;
      if (!s.busy && s.latest && now - s.last_send >= s.period) {
        const bool selecting = s.mode_commands_left > 0 && s.latest->state == PlatformState::parked;
        if (selecting) --s.mode_commands_left;
        s.moog_command = moog_encode_command(selecting ? MoogCommand::dof_mode : moog_command_for(s.latest->state),
                                             s.latest->pose);
        s.last_send = now;
        s.busy = true;
        s.udp->async_send_to(asio::buffer(s.moog_command), s.target, [this](const boost::system::error_code& e, std::size_t) {
          io_->busy = false;
          if (e) errors_.fetch_add(1, std::memory_order_relaxed);
          else sent_.fetch_add(1, std::memory_order_relaxed);
        });
      }
    } else if (!s.busy && now - s.last_send >= s.period && mailbox_.take(frame)) {
      s.datagram = encode(to_record(frame, s.sequence++));
      s.last_send = now;
      s.busy = true;
      const auto done = [this](const boost::system::error_code& e, std::size_t) {
        io_->busy = false;
        if (e) errors_.fetch_add(1, std::memory_order_relaxed);
        else sent_.fetch_add(1, std::memory_order_relaxed);
      };
      if (s.udp) {
        s.udp->async_send_to(asio::buffer(s.datagram), s.target, done);
      } else {
        s.framed = slip_encode(s.datagram);
        asio::async_write(*s.serial, asio::buffer(s.framed), done);
      }
    }
    s.timer.expires_after(std::chrono::milliseconds(1));
    s.timer.async_wait([this](const boost::system::error_code& e) {
      if (!e) io_->poll();
    });
  };
  if (moog_) {
    io.receive = [this]() {
      Io& s = *io_;
      s.udp->async_receive_from(asio::buffer(s.rx), s.from, [this](const boost::system::error_code& e, std::size_t n) {
        if (e == asio::error::operation_aborted) return;
        if (!e) {
          const auto fb = moog_decode_response(std::span<const std::uint8_t>(io_->rx.data(), n));
          if (fb) {
            moog_state_.store(fb->machine_state(), std::memory_order_relaxed);
            moog_faults_.store(fb->faults, std::memory_order_relaxed);
            moog_last_answer_ns_.store(now_ns(), std::memory_order_relaxed);
          } else {
            moog_malformed_.fetch_add(1, std::memory_order_relaxed);
          }
        }
        io_->receive();
      });
    };
    asio::post(io.context, [this]() { io_->receive(); });
  }
  asio::post(io.context, [this]() { io_->poll(); });
  thread_ = std::thread([this]() { io_->context.run(); });
}

PlatformLink::~PlatformLink() {
  io_->context.stop();
  if (thread_.joinable()) thread_.join();
}

std::string LinkReport::to_json() const {
  nlohmann::json j{{"received", received},
                   {"valid", valid},
                   {"bad_size", bad_size},
                   {"bad_magic", bad_magic},
                   {"bad_version", bad_version},
                   {"bad_state", bad_state},
                   {"bad_crc", bad_crc},
                   {"slip_dropped", slip_dropped},
                   {"sequence_gaps", sequence_gaps},
                   {"lost", lost},
                   {"out_of_order", out_of_order},
                   {"late", late},
                   {"mean_rate_hz", mean_rate_hz},
                   {"max_interval_s", max_interval_s},
                   {"length_violations", length_violations},
                   {"speed_violations", speed_violations},
                   {"jumps", jumps},
                   {"last_state", last_state},
                   {"last_sequence", last_sequence},
                   {"last_lengths", last_lengths}};
  return j.dump();
}

void LinkChecker::check(std::span<const std::uint8_t> bytes, double arrival_s) {
  ++report_.received;
  DecodeError error;
  const std::optional<LinkRecord> r = decode(bytes, error);
  switch (error) {
    case DecodeError::size: ++report_.bad_size; return;
    case DecodeError::magic: ++report_.bad_magic; return;
    case DecodeError::version: ++report_.bad_version; return;
    case DecodeError::state: ++report_.bad_state; return;
    case DecodeError::crc: ++report_.bad_crc; return;
    case DecodeError::none: break;
  }
  ++report_.valid;
  const auto& g = limits_.geometry;
  const double tol = limits_.tolerance;
  bool length_bad = false, speed_bad = false;
  for (std::size_t i = 0; i < 6; ++i) {
    const double l = r->lengths[i], v = r->velocities[i];
    if (!(l >= g.min_length - tol && l <= g.max_length + tol)) length_bad = true;
    if (!(std::abs(v) <= g.max_speed + tol)) speed_bad = true;
  }
  report_.length_violations += length_bad;
  report_.speed_violations += speed_bad;
  if (last_) {
    const std::uint32_t expected = last_->sequence + 1;
    if (r->sequence == expected) {
    } else if (static_cast<std::int32_t>(r->sequence - expected) > 0) {
      ++report_.sequence_gaps;
      report_.lost += r->sequence - expected;
    } else {
      ++report_.out_of_order;
      return;  // a stale datagram: not a basis for the jump check
    }
    // A jump: a length change the actuator's speed limit cannot explain in the elapsed sim time.
    const double dt = r->time_s - last_->time_s;
    for (std::size_t i = 0; i < 6; ++i)
      if (std::abs(r->lengths[i] - last_->lengths[i]) > g.max_speed * std::max(dt, 0.0) + tol) {
        ++report_.jumps;
        break;
      }
    const double gap = arrival_s - last_arrival_;
    report_.max_interval_s = std::max(report_.max_interval_s, gap);
    if (gap > 2.0 * limits_.period_s) ++report_.late;
  } else {
    first_arrival_ = arrival_s;
  }
  last_arrival_ = arrival_s;
  if (report_.valid > 1 && last_arrival_ > first_arrival_)
    report_.mean_rate_hz = static_cast<double>(report_.valid - 1) / (last_arrival_ - first_arrival_);
  report_.last_state = r->state;
  report_.last_sequence = r->sequence;
  for (std::size_t i = 0; i < 6; ++i) report_.last_lengths[i] = r->lengths[i];
  last_ = r;
}

LinkReport run_platform_sim(const std::string& uri_text, const LinkCheckLimits& limits, double duration_s) {
  const LinkUri uri = parse_link_uri(uri_text);
  asio::io_context context;
  LinkChecker checker(limits);
  const auto start = Clock::now();
  const auto seconds = [&]() { return std::chrono::duration<double>(Clock::now() - start).count(); };
  boost::system::error_code ec;
  std::array<std::uint8_t, 2048> buffer{};
  std::optional<asio::ip::udp::socket> udp;
  std::optional<asio::serial_port> serial;
  SlipDecoder slip;
  std::function<void()> receive;
  if (uri.kind == LinkUri::Kind::udp) {
    const auto address = asio::ip::make_address(uri.host, ec);
    if (ec) throw InputError("--listen '" + uri_text + "': '" + uri.host + "' is not an IP address");
    udp.emplace(context);
    udp->open(asio::ip::udp::v4(), ec);
    if (!ec) udp->bind(asio::ip::udp::endpoint(address, uri.port), ec);
    if (ec) throw RuntimeFailure("platform-sim: cannot listen on " + uri_text + ": " + ec.message());
    receive = [&]() {
      udp->async_receive(asio::buffer(buffer), [&](const boost::system::error_code& e, std::size_t n) {
        if (e) return;
        checker.check(std::span<const std::uint8_t>(buffer.data(), n), seconds());
        receive();
      });
    };
  } else {
    serial.emplace(context);
    serial->open(uri.device, ec);
    if (!ec) serial->set_option(asio::serial_port::baud_rate(uri.baud), ec);
    if (ec) throw RuntimeFailure("platform-sim: cannot open " + uri.device + ": " + ec.message());
    receive = [&]() {
      serial->async_read_some(asio::buffer(buffer), [&](const boost::system::error_code& e, std::size_t n) {
        if (e) return;
        slip.feed(std::span<const std::uint8_t>(buffer.data(), n),
                  [&](std::span<const std::uint8_t> frame) { checker.check(frame, seconds()); });
        checker.count_slip_dropped(slip.dropped());
        receive();
      });
    };
  }
  receive();
  asio::steady_timer stop(context, std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(duration_s)));
  stop.async_wait([&](const boost::system::error_code&) { context.stop(); });
  context.run();
  return checker.report();
}

}  // namespace cabsim::motion
