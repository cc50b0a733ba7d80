// End-to-end latency (issue 6's figure, goal: one external step + 2 ms): from a $CABIN line
// leaving the cab's socket to the first motion datagram whose pose carries its effect, both over
// UDP loopback, through the real program: `cabsim run --cab-input udp:... --motion udp:...` runs
// as a subprocess in real time, this program is the cab (a line every 10 ms, as a cab sends) and
// the motion computer (a socket listening for the 96-byte datagrams).
//
// Each repetition: with the vehicle standing, braked, and the platform engaged and quiet, one
// line steps the brake off and the throttle full (sent at once, off the 10 ms cadence, so the
// line lands anywhere within a step). The clock starts when that line is handed to the socket.
// It stops at the first datagram after it whose pose leaves the smooth path of the datagrams
// before: the residual of the quadratic through the previous three poses (at their simulation
// times) exceeds 5 x the largest residual of the half second before (and 1e-7 m or rad). A step
// in the vehicle's acceleration is a kink in the washout's output, which the extrapolation
// cannot follow; the standing vehicle and the washed-out platform follow it to float precision
// ("quiet": the repetition waits, up to 6 s, for that half second to stay under 2e-6).
// Then the throttle goes off and the brake on, the vehicle stops, the washout settles, and the
// next repetition starts.
//
// Cross-check: after the run, the session's log says at which step the throttle was first
// applied (input/throttle > 0); the detected datagram's simulation time should be that very step
// (lag 0): the effect is in the datagram the applying step produced. Printed as step_lag counts.
//
// Usage: bench_end_to_end [CABSIM_BINARY] [REPETITIONS]   (run from anywhere; it uses the source
// tree's content; CABSIM_BENCH_VERBOSE=1 prints each repetition). Prints JSON with median, p99,
// max and min in ms, the step-lag counts and the machine's load average (the figure is only as
// good as the machine is idle: the session loop and the link's sender are ordinary threads,
// paced by the clock, not real-time scheduled).
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <utility>  // Boost 1.74 Asio uses std::exchange without including it (C++20)
#include <vector>

#include <boost/asio.hpp>

#include "cab_io/cab_protocol.hpp"
#include "motion/link_protocol.hpp"

namespace asio = boost::asio;
using Clock = std::chrono::steady_clock;
using namespace cabsim;

namespace {

struct Datagram {
  Clock::time_point arrival;
  motion::LinkRecord record;
};

// The cab: a line every 10 ms with the current inputs; `send_now` puts one out at once.
class Cab {
public:
  Cab(asio::io_context& ctx, std::uint16_t cabsim_port)
      : socket_(ctx, asio::ip::udp::endpoint(asio::ip::make_address("127.0.0.1"), 0)),
        target_(asio::ip::make_address("127.0.0.1"), cabsim_port) {
    frame_.gear = 1;  // the automatic in drive
    frame_.brake = cab::kPedalRawMax;
    frame_.buttons = 1u << 1;  // ignition
    thread_ = std::thread([this] {
      while (!stop_) {
        send_now();
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        drain();
      }
    });
  }
  ~Cab() {
    stop_ = true;
    thread_.join();
  }
  // New pedals, sent at once; returns when the line was handed to the socket.
  Clock::time_point step_pedals(int throttle, int brake) {
    std::lock_guard<std::mutex> lock(mutex_);
    frame_.throttle = throttle;
    frame_.brake = brake;
    return send_locked();
  }
  void send_now() {
    std::lock_guard<std::mutex> lock(mutex_);
    send_locked();
  }

private:
  Clock::time_point send_locked() {
    frame_.seq = seq_++;
    const std::string line = cab::encode_cabin(frame_) + "\r\n";
    const auto t = Clock::now();
    boost::system::error_code ec;
    socket_.send_to(asio::buffer(line), target_, 0, ec);
    return t;
  }
  void drain() {  // $CABOUT lines come back: read and forget them
    std::lock_guard<std::mutex> lock(mutex_);
    std::array<char, 512> buf{};
    boost::system::error_code ec;
    while (socket_.available(ec) > 0) socket_.receive(asio::buffer(buf), 0, ec);
  }
  asio::ip::udp::socket socket_;
  asio::ip::udp::endpoint target_;
  std::mutex mutex_;
  cab::CabInFrame frame_;
  std::uint16_t seq_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// The motion computer: every datagram, with its arrival time.
class Platform {
public:
  explicit Platform(asio::io_context& ctx) : socket_(ctx, asio::ip::udp::endpoint(asio::ip::make_address("127.0.0.1"), 0)) {
    thread_ = std::thread([this] {
      std::array<std::uint8_t, 256> buf{};
      while (!stop_) {
        boost::system::error_code ec;
        if (socket_.available(ec) == 0) {
          std::this_thread::sleep_for(std::chrono::microseconds(50));
          continue;
        }
        const std::size_t n = socket_.receive(asio::buffer(buf), 0, ec);
        const auto t = Clock::now();
        motion::DecodeError err;
        if (auto r = motion::decode(std::span<const std::uint8_t>(buf.data(), n), err)) {
          std::lock_guard<std::mutex> lock(mutex_);
          got_.push_back({t, *r});
        }
      }
    });
  }
  ~Platform() {
    stop_ = true;
    thread_.join();
  }
  std::uint16_t port() const { return socket_.local_endpoint().port(); }
  std::vector<Datagram> since(std::size_t from) {
    std::lock_guard<std::mutex> lock(mutex_);
    return {got_.begin() + static_cast<std::ptrdiff_t>(std::min(from, got_.size())), got_.end()};
  }
  std::size_t count() {
    std::lock_guard<std::mutex> lock(mutex_);
    return got_.size();
  }

private:
  asio::ip::udp::socket socket_;
  std::mutex mutex_;
  std::vector<Datagram> got_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// How far datagram k's pose is from the quadratic through the three before it, each at its own
// simulation time (a datagram the sender skipped, when two steps came within one send period,
// leaves an uneven spacing that this follows).
double residual(const std::vector<Datagram>& d, std::size_t k) {
  const double t = d[k].record.time_s;
  const double ts[3] = {d[k - 3].record.time_s, d[k - 2].record.time_s, d[k - 1].record.time_s};
  double weight[3];
  for (int j = 0; j < 3; ++j) {  // Lagrange basis at t
    weight[j] = 1.0;
    for (int m = 0; m < 3; ++m)
      if (m != j) weight[j] *= (t - ts[m]) / (ts[j] - ts[m]);
  }
  double worst = 0;
  for (std::size_t i = 0; i < 6; ++i) {
    double p = 0;
    for (std::size_t j = 0; j < 3; ++j) p += weight[j] * d[k - 3 + j].record.pose[i];
    worst = std::max(worst, std::abs(static_cast<double>(d[k].record.pose[i]) - p));
  }
  return worst;
}

// The largest residual over the datagrams of the last `n`.
double quiet_level(Platform& platform, std::size_t n) {
  const std::size_t have = platform.count();
  const auto recent = platform.since(have >= n ? have - n : 0);
  double worst = 0;
  for (std::size_t k = 3; k < recent.size(); ++k) worst = std::max(worst, residual(recent, k));
  return recent.size() < n ? 1.0 : worst;
}

double load_average() {
  std::ifstream in("/proc/loadavg");
  double one = -1;
  in >> one;
  return one;
}

std::uint16_t free_udp_port(asio::io_context& ctx) {
  asio::ip::udp::socket s(ctx, asio::ip::udp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
  return s.local_endpoint().port();
}

void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

// Simulation times at which input/throttle first went above zero after being zero.
std::vector<double> throttle_onsets(const std::filesystem::path& log) {
  std::ifstream in(log);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) header.push_back(c);
  const auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t tc = col("t"), thr = col("input/throttle");
  std::vector<double> out;
  bool was_on = false;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) f.push_back(c);
    if (thr >= f.size() || tc >= f.size()) continue;
    const bool on = std::stod(f[thr]) > 0.0;
    if (on && !was_on) out.push_back(std::stod(f[tc]));
    was_on = on;
  }
  return out;
}

struct Result {
  double latency_ms;
  double sim_time_s;  // of the detected datagram
};

}  // namespace

int main(int argc, char** argv) {
  const std::string binary = argc > 1 ? argv[1] : CABSIM_BINARY;
  const int repetitions = argc > 2 ? std::max(5, std::atoi(argv[2])) : 40;
  const double settle_s = 1.5;  // the washout settling between repetitions
  const double duration_s = 30.0 + repetitions * (settle_s + 6.0);  // ended by SIGTERM when done
  asio::io_context ctx;
  Platform platform(ctx);
  const std::uint16_t cab_port = free_udp_port(ctx);
  const auto dir = std::filesystem::temp_directory_path() / ("cabsim_e2e_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);

  const std::string cab_uri = "udp:127.0.0.1:" + std::to_string(cab_port);
  const std::string motion_uri = "udp:127.0.0.1:" + std::to_string(platform.port());
  const std::vector<std::string> args{binary, "run", "--headless", "--duration", std::to_string(duration_s),
                                      "--cab-input", cab_uri, "--motion", motion_uri, "--log", (dir / "log.csv").string(),
                                      "--record", (dir / "session.cbrec").string(), "--summary", (dir / "summary.json").string()};
  const pid_t child = ::fork();
  if (child == 0) {
    if (::chdir(CABSIM_SOURCE_DIR) != 0) _exit(127);
    if (std::freopen("/dev/null", "w", stdout) == nullptr) _exit(127);
    std::vector<char*> argv_c;
    for (const auto& a : args) argv_c.push_back(const_cast<char*>(a.c_str()));
    argv_c.push_back(nullptr);
    ::execv(argv_c[0], argv_c.data());
    _exit(127);
  }
  sleep_s(0.3);  // cabsim binds its cab port while the session loads
  Cab cab(ctx, cab_port);

  // Wait for the platform to be engaged (state 2) and the washout quiet.
  const auto start = Clock::now();
  while (true) {
    const auto d = platform.since(platform.count() > 0 ? platform.count() - 1 : 0);
    if (!d.empty() && d.back().record.state == 2) break;
    int status = 0;
    if (::waitpid(child, &status, WNOHANG) == child || Clock::now() - start > std::chrono::seconds(120)) {
      std::cerr << "bench_end_to_end: the platform never engaged (is " << binary << " built with motion and cab_io?)\n";
      return 1;
    }
    sleep_s(0.05);
  }
  sleep_s(2.0);

  std::vector<Result> results;
  int not_detected = 0;
  int not_quiet = 0;
  for (int rep = 0; rep < repetitions; ++rep) {
    // Settled: the last half second follows its own extrapolation to 2e-6 (m or rad), or give
    // up waiting after 6 s and measure against whatever the baseline is.
    sleep_s(settle_s);
    for (int wait = 0; wait < 45 && quiet_level(platform, 50) > 2e-6; ++wait) sleep_s(0.1);
    const double baseline = quiet_level(platform, 50);
    if (baseline > 2e-6) ++not_quiet;
    const double threshold = std::max(5.0 * baseline, 1e-7);
    // Land the line at a different point within the step each time.
    sleep_s(0.001 * (rep % 10));
    const std::size_t mark = platform.count();
    const auto sent = cab.step_pedals(cab::kPedalRawMax, 0);
    sleep_s(0.3);
    cab.step_pedals(0, cab::kPedalRawMax);
    const auto tail = platform.since(mark >= 3 ? mark - 3 : 0);
    std::optional<Result> found;
    for (std::size_t k = 3; k < tail.size() && !found; ++k)
      if (tail[k].arrival > sent && residual(tail, k) > threshold)
        found = Result{std::chrono::duration<double, std::milli>(tail[k].arrival - sent).count(), tail[k].record.time_s};
    if (found) results.push_back(*found);
    else ++not_detected;
    if (std::getenv("CABSIM_BENCH_VERBOSE"))
      std::fprintf(stderr, "rep %d: baseline %.3g threshold %.3g latency %.2f ms at sim t %.3f\n", rep, baseline, threshold,
                   found ? found->latency_ms : -1.0, found ? found->sim_time_s : -1.0);
    sleep_s(0.6);  // stopping
  }
  ::kill(child, SIGTERM);
  int status = 0;
  ::waitpid(child, &status, 0);

  // The cross-check against the session's own log.
  const std::vector<double> onsets = throttle_onsets(dir / "log.csv");
  if (std::getenv("CABSIM_BENCH_VERBOSE"))
    for (double t : onsets) std::fprintf(stderr, "throttle applied at sim t %.3f\n", t);
  int lag0 = 0, lag1 = 0, lag_other = 0;
  for (const Result& r : results) {
    double diff = 1e9;  // to the nearest onset, s
    for (double t : onsets)
      if (std::abs(r.sim_time_s - t) < std::abs(diff)) diff = r.sim_time_s - t;
    const long lag = std::lround(diff / 0.01);
    (lag == 0 ? lag0 : lag == 1 ? lag1 : lag_other)++;
  }
  std::filesystem::remove_all(dir);

  if (results.empty()) {
    std::cerr << "bench_end_to_end: no effect detected\n";
    return 1;
  }
  std::vector<double> ms;
  for (const Result& r : results) ms.push_back(r.latency_ms);
  std::sort(ms.begin(), ms.end());
  const auto pct = [&](double p) { return ms[std::min(ms.size() - 1, static_cast<std::size_t>(p * static_cast<double>(ms.size())))]; };
  std::printf(
      "{\"end_to_end_ms\": {\"samples\": %zu, \"not_detected\": %d, \"median\": %.2f, \"p99\": %.2f, \"max\": %.2f, "
      "\"min\": %.2f}, \"goal_ms\": 12.0, \"step_lag\": {\"0\": %d, \"1\": %d, \"other\": %d}, \"throttle_onsets_in_log\": "
      "%zu, \"not_quiet_before\": %d, \"load_average_1min\": %.2f}\n",
      ms.size(), not_detected, pct(0.5), pct(0.99), ms.back(), ms.front(), lag0, lag1, lag_other, onsets.size(), not_quiet,
      load_average());
  return 0;
}
