// Washout + inverse kinematics + safety envelope per external step, engaged, on a varied input.
// Then the link: from publish() on the simulation thread to the datagram arriving on a loopback
// UDP socket (the motion part of the end-to-end figure).
// Prints one JSON line; not a ctest test.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>
#include <utility>
#include <vector>

#include <boost/asio.hpp>

#include "motion/cueing.hpp"
#include "motion/link.hpp"

using namespace cabsim::motion;

int main() {
  const double dt = 0.01;
  MotionSettings s;
  MotionCueing cue(s, dt);
  cue.envelope().engage();
  for (int k = 0; k < 100000 && !(cue.frame().state == PlatformState::engaged && cue.envelope().blend() >= 1.0); ++k)
    cue.step(0, {});
  const int batches = 2000, per_batch = 100;
  std::vector<double> us;
  us.reserve(batches);
  double checksum = 0;
  long k = 0;
  for (int b = 0; b < batches; ++b) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < per_batch; ++i, ++k) {
      const double t = static_cast<double>(k) * dt;
      WashoutInput in;
      in.specific_force = Vec3(3.0 * std::sin(0.7 * t), 2.0 * std::sin(1.3 * t), cabsim::standard_gravity_mps2 + std::sin(5.0 * t));
      in.angular_velocity = Vec3(0.2 * std::sin(2.1 * t), 0.1 * std::sin(1.7 * t), 0.3 * std::sin(0.4 * t));
      checksum += cue.step(t, in).lengths[0];
    }
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / per_batch);
  }
  std::vector<double> sorted = us;
  std::sort(sorted.begin(), sorted.end());
  double mean = 0;
  for (double v : us) mean += v;
  mean /= static_cast<double>(us.size());
  // Link latency on loopback, one datagram every 10 ms as in a session.
  namespace asio = boost::asio;
  asio::io_context ctx;
  asio::ip::udp::socket rx(ctx, asio::ip::udp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
  PlatformLink link("udp:127.0.0.1:" + std::to_string(rx.local_endpoint().port()), dt);
  std::vector<double> latency_ms;
  std::array<std::uint8_t, 256> buf{};
  for (int n = 0; n < 200; ++n) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const auto t0 = std::chrono::steady_clock::now();
    link.publish(cue.step(static_cast<double>(k++) * dt, {}));
    rx.receive(asio::buffer(buf));
    latency_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(latency_ms.begin(), latency_ms.end());
  double lat_mean = 0;
  for (double v : latency_ms) lat_mean += v;
  lat_mean /= static_cast<double>(latency_ms.size());
  std::printf("{\"washout_step_us\": %.3f, \"p99_batch_us\": %.3f, \"max_batch_us\": %.3f, \"steps\": %ld, "
              "\"checksum\": %.6f, \"link_latency_ms\": {\"mean\": %.3f, \"p99\": %.3f, \"max\": %.3f}}\n",
              mean, sorted[sorted.size() * 99 / 100], sorted.back(), k, checksum, lat_mean,
              latency_ms[latency_ms.size() * 99 / 100], latency_ms.back());
  return 0;
}
