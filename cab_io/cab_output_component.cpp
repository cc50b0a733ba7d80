#include "cab_io/cab_output_component.hpp"

#include <algorithm>
#include <cmath>

#include <utility>  // Boost 1.74's asio/awaitable.hpp uses std::exchange without including it
#include <boost/asio.hpp>

#include "cab_io/cab_protocol.hpp"
#include "cab_io/outgauge.hpp"
#include "sim/core/driver_input.hpp"
#include "sim/core/error.hpp"

namespace cabsim::cab {

namespace asio = boost::asio;

// A datagram socket used synchronously from the simulation thread: a UDP send does not wait for
// the peer, and a datagram that cannot go is dropped like any other lost datagram.
struct CabOutputComponent::OutGaugeSocket {
  explicit OutGaugeSocket(const LinkUri& uri) : socket(io) {
    if (uri.kind != LinkUri::Kind::udp) throw InputError("OutGauge URI '" + uri.text + "': must be udp:HOST:PORT");
    try {
      asio::ip::udp::resolver resolver(io);
      target = *resolver.resolve(asio::ip::udp::v4(), uri.host, std::to_string(uri.port)).begin();
      socket.open(asio::ip::udp::v4());
      socket.non_blocking(true);
    } catch (const boost::system::system_error& e) {
      throw InputError("OutGauge URI '" + uri.text + "': " + e.code().message());
    }
  }
  void send(const std::array<std::uint8_t, kOutGaugeSize>& packet) {
    boost::system::error_code ignored;
    socket.send_to(asio::buffer(packet), target, 0, ignored);
  }
  asio::io_context io;
  asio::ip::udp::socket socket;
  asio::ip::udp::endpoint target;
};

namespace {

bool bit(double buttons, CabButton b) {
  return (static_cast<std::uint32_t>(buttons) & static_cast<std::uint32_t>(b)) != 0;
}

}  // namespace

CabOutputComponent::CabOutputComponent(SignalTable& signals, CabLink& link, CabOutputDef def)
    : signals_(signals), link_(link), def_(def) {
  in_.speed = signals.resolve("vehicle/speed");
  in_.rpm = signals.resolve("engine/rpm");
  in_.gear = signals.resolve("driveline/gear");
  in_.torque = signals.resolve("steering/wheel_torque_nm");
  in_.abs = signals.resolve("brakes/abs_active");
  in_.oil_low = signals.resolve("engine/oil_pressure_low");
  in_.fault = signals.resolve("engine/fault");
  in_.buttons = signals.resolve("input/buttons");
  in_.indicator_left = signals.resolve("lamp/indicator_left");
  in_.indicator_right = signals.resolve("lamp/indicator_right");
  in_.safe_state = signals.resolve("session/safe_state");
  in_.throttle = signals.resolve("input/throttle");
  in_.brake = signals.resolve("input/brake");
  in_.clutch = signals.resolve("input/clutch");

  link_ok_ = signals.add("cab/link_ok", {.unit = "bool", .kind = SignalKind::boolean,
                                         .description = "a valid $CABIN line within the link timeout"});
  lines_ok_ = signals.add("cab/lines_ok", {.kind = SignalKind::integer, .description = "valid $CABIN lines"});
  lines_bad_ = signals.add("cab/lines_bad", {.kind = SignalKind::integer, .description = "dropped $CABIN lines"});
  seq_gaps_ = signals.add("cab/seq_gaps", {.kind = SignalKind::integer, .description = "$CABIN sequence gaps"});
  if (def_.outgauge) outgauge_ = std::make_unique<OutGaugeSocket>(*def_.outgauge);
}

CabOutputComponent::~CabOutputComponent() = default;

double CabOutputComponent::next_torque(double dt_s, bool must_be_zero) {
  if (must_be_zero) return 0.0;
  double wanted = read(in_.torque);
  if (!std::isfinite(wanted)) wanted = 0.0;
  wanted = std::clamp(wanted, -def_.max_torque_nm, def_.max_torque_nm);
  const double step = def_.torque_rate_nm_per_s * dt_s;
  return std::clamp(wanted, torque_nm_ - step, torque_nm_ + step);
}

void CabOutputComponent::on_external_step(const StepContext& ctx) {
  const CabLinkSnapshot& link = link_.latest();
  link_ok_.set(link.link_ok ? 1.0 : 0.0);
  lines_ok_.set(static_cast<double>(link.stats.lines_ok));
  lines_bad_.set(static_cast<double>(link.stats.lines_bad));
  seq_gaps_.set(static_cast<double>(link.stats.seq_gaps));

  const bool zero = read(in_.safe_state) != 0.0 || bit(read(in_.buttons), CabButton::emergency_stop) || !link.link_ok;
  torque_nm_ = next_torque(ctx.dt_s, zero);

  if (!started_) {
    next_send_s_ = ctx.time_s;  // the first step sends
    in_.motion_state = signals_.find("motion/state");
    started_ = true;
  }
  if (ctx.time_s + 1e-9 < next_send_s_) return;
  // On a fixed grid of send times, so 10 ms steps give exactly every other step; after a pause
  // longer than a period the grid restarts instead of sending a burst.
  next_send_s_ += def_.send_period_s;
  if (next_send_s_ <= ctx.time_s) next_send_s_ = ctx.time_s + def_.send_period_s;
  send_cabout();
  if (outgauge_) send_outgauge(ctx);
}

void CabOutputComponent::send_cabout() {
  const double buttons = read(in_.buttons);
  std::uint8_t lamps = 0;
  auto lamp = [&](bool on, CabLamp l) {
    if (on) lamps = static_cast<std::uint8_t>(lamps | static_cast<std::uint8_t>(l));
  };
  lamp(read(in_.indicator_left) != 0.0, CabLamp::indicator_left);  // flashing, as the vehicle's relay drives it
  lamp(read(in_.indicator_right) != 0.0, CabLamp::indicator_right);
  lamp(bit(buttons, CabButton::handbrake), CabLamp::handbrake);
  lamp(read(in_.abs) != 0.0, CabLamp::abs_active);
  lamp(read(in_.oil_low) != 0.0, CabLamp::oil_pressure_low);
  lamp(read(in_.fault) != 0.0, CabLamp::engine_fault);
  lamp(in_.motion_state && read(*in_.motion_state) == 2.0, CabLamp::motion_engaged);  // CBMP state 2: engaged

  auto whole = [](double v, double lo, double hi) {
    return std::isfinite(v) ? static_cast<int>(std::lround(std::clamp(v, lo, hi))) : 0;
  };
  CabOutFrame f;
  f.seq = seq_++;
  f.speed_kmh_x10 = whole(std::abs(read(in_.speed)) * 3.6 * 10.0, 0.0, 99999.0);  // a speedometer shows magnitude
  f.rpm = whole(read(in_.rpm), 0.0, 99999.0);
  f.gear = whole(read(in_.gear), kGearMin, kGearMax);
  f.lamps = lamps;
  f.steer_torque_mnm = whole(torque_nm_ * 1000.0, -999999.0, 999999.0);
  link_.send_line(encode_cabout(f));
  ++lines_sent_;
}

void CabOutputComponent::send_outgauge(const StepContext& ctx) {
  namespace L = outgauge_light;
  const double buttons = read(in_.buttons);
  OutGaugeData d;
  d.time_ms = static_cast<std::uint32_t>(std::llround(ctx.time_s * 1000.0));
  d.gear = std::isfinite(read(in_.gear)) ? static_cast<int>(std::clamp(read(in_.gear), -1.0, 9.0)) : 0;
  d.speed_mps = static_cast<float>(std::abs(read(in_.speed)));
  d.rpm = static_cast<float>(read(in_.rpm));
  d.dash_lights = L::handbrake | L::signal_left | L::signal_right | L::signal_any | L::oil_warning | L::abs |
                  L::engine_damage | L::dipped_beam;
  auto light = [&](bool on, std::uint32_t l) {
    if (on) d.show_lights |= l;
  };
  light(bit(buttons, CabButton::handbrake), L::handbrake);
  light(read(in_.indicator_left) != 0.0, L::signal_left);
  light(read(in_.indicator_right) != 0.0, L::signal_right);
  light(read(in_.indicator_left) != 0.0 || read(in_.indicator_right) != 0.0, L::signal_any);
  light(read(in_.oil_low) != 0.0, L::oil_warning);
  light(read(in_.abs) != 0.0, L::abs);
  light(read(in_.fault) != 0.0, L::engine_damage);
  light(bit(buttons, CabButton::headlights), L::dipped_beam);
  d.throttle = static_cast<float>(read(in_.throttle));
  d.brake = static_cast<float>(read(in_.brake));
  d.clutch = static_cast<float>(read(in_.clutch));
  outgauge_->send(encode_outgauge(d));
}

}  // namespace cabsim::cab
