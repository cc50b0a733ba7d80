#include "motion/outsim_component.hpp"

#include <chrono>
#include <cmath>
#include <functional>
#include <utility>  // Boost 1.74 Asio uses std::exchange without including it (C++20)

#include <Eigen/Geometry>
#include <boost/asio.hpp>

#include "motion/link_protocol.hpp"
#include "sim/core/constants.hpp"
#include "sim/core/error.hpp"

namespace cabsim::motion {

namespace asio = boost::asio;
using Clock = std::chrono::steady_clock;

OutSimReader::OutSimReader(const SignalTable& signals) : signals_(signals) {
  static const std::array<const char*, 15> names{"vehicle/x",  "vehicle/y",     "vehicle/z",   "vehicle/roll", "vehicle/pitch",
                                                 "vehicle/yaw", "vehicle/vx",   "vehicle/vy",  "vehicle/vz",   "vehicle/fx",
                                                 "vehicle/fy",  "vehicle/fz",   "vehicle/p",   "vehicle/q",    "vehicle/r"};
  for (std::size_t i = 0; i < names.size(); ++i) id_[i] = signals.resolve(names[i]);
}

OutSimState OutSimReader::read(double time_s) const {
  const auto v = [&](std::size_t i) { return signals_.value(id_[i]); };
  OutSimState s;
  s.time_s = time_s;
  s.position_world = Vec3(v(0), v(1), v(2));
  s.roll = v(3);
  s.pitch = v(4);
  s.yaw = v(5);
  s.velocity_world = Vec3(v(6), v(7), v(8));
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(s.yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(s.pitch, Vec3::UnitY()) *
                             Eigen::AngleAxisd(s.roll, Vec3::UnitX()))
                                .toRotationMatrix();
  s.acceleration_world = R * Vec3(v(9), v(10), v(11)) - Vec3(0, 0, gravity_mps2);
  s.angular_velocity_world = R * Vec3(v(12), v(13), v(14));
  return s;
}

struct OutSimComponent::Io {
  asio::io_context context;
  asio::executor_work_guard<asio::io_context::executor_type> work{context.get_executor()};
  asio::ip::udp::socket socket{context};
  asio::ip::udp::endpoint target;
  asio::steady_timer timer{context};
  Clock::duration period{};
  Clock::time_point last_send{};
  Packet packet;
  bool busy = false;
  std::function<void()> poll;
};

OutSimComponent::OutSimComponent(const SignalTable& signals, const std::string& uri_text, double period_s,
                                 std::optional<std::int32_t> id)
    : reader_(signals), id_(id), io_(std::make_unique<Io>()) {
  const LinkUri uri = parse_link_uri(uri_text);
  if (uri.kind != LinkUri::Kind::udp) throw InputError("--outsim '" + uri_text + "': OutSim goes over UDP only (udp:HOST:PORT)");
  if (!(period_s > 0.0 && period_s <= 1.0)) throw InputError("OutSim period: allowed range (0, 1] s");
  Io& io = *io_;
  // 5 % slack: a frame that comes a little early is not held back a whole period.
  io.period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period_s * 0.95));
  boost::system::error_code ec;
  asio::ip::udp::resolver resolver(io.context);
  const auto found = resolver.resolve(asio::ip::udp::v4(), uri.host, std::to_string(uri.port), ec);
  if (ec || found.empty()) throw InputError("--outsim '" + uri_text + "': cannot resolve '" + uri.host + "': " + ec.message());
  io.target = *found.begin();
  io.socket.open(asio::ip::udp::v4(), ec);
  if (ec) throw RuntimeFailure("OutSim: cannot open a UDP socket: " + ec.message());
  io.poll = [this]() {
    Io& s = *io_;
    if (!s.busy && Clock::now() - s.last_send >= s.period && mailbox_.take(s.packet)) {
      s.last_send = Clock::now();
      s.busy = true;
      s.socket.async_send_to(asio::buffer(s.packet.bytes.data(), s.packet.size), s.target,
                             [this](const boost::system::error_code& e, std::size_t) {
                               io_->busy = false;
                               if (e) errors_.fetch_add(1, std::memory_order_relaxed);
                               else sent_.fetch_add(1, std::memory_order_relaxed);
                             });
    }
    s.timer.expires_after(std::chrono::milliseconds(1));
    s.timer.async_wait([this](const boost::system::error_code& e) {
      if (!e) io_->poll();
    });
  };
  asio::post(io.context, [this]() { io_->poll(); });
  thread_ = std::thread([this]() { io_->context.run(); });
}

OutSimComponent::~OutSimComponent() {
  io_->context.stop();
  if (thread_.joinable()) thread_.join();
}

void OutSimComponent::on_external_step(const StepContext& ctx) {
  Packet p;
  p.bytes = outsim_encode(reader_.read(ctx.time_s), id_, p.size);
  mailbox_.publish(p);
}

}  // namespace cabsim::motion
