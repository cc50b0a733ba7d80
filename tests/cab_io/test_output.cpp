// CabOutputComponent over a real UDP link: $CABOUT at 50 Hz with instruments and lamps from the
// signal table, steering torque limited, rate-limited and cut in the safe state, OutGauge bytes
// at PROTOCOLS-EXTERNAL's offsets, and the cab/* signals.
#include <gtest/gtest.h>

#include <utility>  // before Boost 1.74's asio, which uses std::exchange without including it
#include <boost/asio.hpp>

#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include "cab_io/cab_output_component.hpp"
#include "cab_io/outgauge.hpp"
#include "sim/core/driver_input.hpp"
#include "sim/core/game_manager.hpp"
#include "sim/vehicle/physics_world.hpp"
#include "sim/vehicle/vehicle.hpp"
#include "tests/support/flat_ground.hpp"
#include "tests/support/test_support.hpp"

using cabsim::test::wait_until;

using namespace cabsim;
using namespace cabsim::cab;
using namespace std::chrono_literals;

namespace {

// The cab's end: sends $CABIN so the simulator knows where to answer, collects $CABOUT frames.
struct Cab {
  explicit Cab(std::uint16_t port)
      : transport(parse_link_uri("udp:127.0.0.1:" + std::to_string(port)), TransportDef{UdpRole::connect},
                  [this](const char* d, std::size_t n) {
                    std::lock_guard lock(mutex);
                    assembler.feed(
                        d, n,
                        [&](std::string_view line) {
                          CabOutFrame f;
                          if (parse_cabout(line, f) == LineError::none) frames.push_back(f);
                        },
                        [](LineError) {});
                  }) {
    transport.start();
  }
  std::vector<CabOutFrame> take() {
    std::lock_guard lock(mutex);
    return std::exchange(frames, {});
  }
  std::size_t count() {
    std::lock_guard lock(mutex);
    return frames.size();
  }
  std::mutex mutex;
  LineAssembler assembler;
  std::vector<CabOutFrame> frames;
  LinkTransport transport;
};

// The signals the output reads, declared here as their owners (the vehicle, the session, the
// motion room) declare them in a session; set() writes them as those owners would.
struct Fixture {
  SignalTable table;
  std::map<std::string, Signal> owned;
  CabLink link{parse_link_uri("udp:127.0.0.1:0"), CabLinkDef{5.0, 0.5}};  // long timeout: no sleeping here
  Cab cab{link.local_port()};
  Fixture() {
    for (const char* name : {"vehicle/speed", "engine/rpm", "steering/wheel_torque_nm", "input/throttle", "input/brake",
                             "input/clutch"})
      owned[name] = table.add_real(name, "");
    for (const char* name : {"driveline/gear", "input/buttons", "motion/state"})
      owned[name] = table.add(name, {.kind = SignalKind::integer});
    for (const char* name : {"brakes/abs_active", "engine/oil_pressure_low", "engine/fault", "lamp/indicator_left",
                             "lamp/indicator_right", "session/safe_state"})
      owned[name] = table.add(name, {.kind = SignalKind::boolean});
    cab.transport.send(encode_cabin({1, 0, 0, 0, 0, 1, 0}) + "\r\n");
    wait_until([&] { return link.latest().link_ok; });
  }
  void set(const char* name, double v) { owned.at(name).set(v); }
};

float f32_at(const std::vector<std::uint8_t>& b, std::size_t at) {
  std::uint32_t u = 0;
  for (int i = 3; i >= 0; --i) u = (u << 8) | b[at + static_cast<std::size_t>(i)];
  return std::bit_cast<float>(u);
}
std::uint32_t u32_at(const std::vector<std::uint8_t>& b, std::size_t at) {
  return static_cast<std::uint32_t>(b[at]) | static_cast<std::uint32_t>(b[at + 1]) << 8 |
         static_cast<std::uint32_t>(b[at + 2]) << 16 | static_cast<std::uint32_t>(b[at + 3]) << 24;
}

}  // namespace

TEST(CabOutput, SendsInstrumentsAndLampsAtFiftyHertz) {
  Fixture fx;
  CabOutputComponent out(fx.table, fx.link);
  ASSERT_TRUE(fx.link.latest().link_ok);
  fx.set("vehicle/speed", -12.5);  // reversing: the speedometer shows 45.0 km/h
  fx.set("engine/rpm", 2199.6);
  fx.set("driveline/gear", -1);
  fx.set("brakes/abs_active", 1);
  fx.set("motion/state", 2);
  fx.set("input/buttons", static_cast<double>(static_cast<unsigned>(CabButton::indicator_left) |
                                              static_cast<unsigned>(CabButton::handbrake)));
  fx.set("lamp/indicator_left", 1);  // lit by the vehicle's flasher at this moment
  for (int i = 0; i < 10; ++i) out.on_external_step({i, 0.01 * (i + 1), 0.01});
  EXPECT_EQ(out.lines_sent(), 5u) << "100 ms of 10 ms steps at 50 Hz";
  ASSERT_TRUE(wait_until([&] { return fx.cab.count() == 5; }));
  const auto frames = fx.cab.take();
  for (std::size_t i = 0; i < frames.size(); ++i) EXPECT_EQ(frames[i].seq, i);
  const CabOutFrame& f = frames.back();
  EXPECT_EQ(f.speed_kmh_x10, 450);
  EXPECT_EQ(f.rpm, 2200);
  EXPECT_EQ(f.gear, -1);
  EXPECT_EQ(f.lamps, static_cast<unsigned>(CabLamp::indicator_left) | static_cast<unsigned>(CabLamp::handbrake) |
                         static_cast<unsigned>(CabLamp::abs_active) | static_cast<unsigned>(CabLamp::motion_engaged));
  EXPECT_EQ(fx.table.value(fx.table.resolve("cab/link_ok")), 1.0);
  EXPECT_EQ(fx.table.value(fx.table.resolve("cab/lines_ok")), 1.0);
  EXPECT_EQ(fx.table.value(fx.table.resolve("cab/lines_bad")), 0.0);

  // In the flasher's dark half the switch is still on, the lamp off: the cab's lamp flashes.
  fx.set("lamp/indicator_left", 0);
  for (int i = 10; i < 12; ++i) out.on_external_step({i, 0.01 * (i + 1), 0.01});
  ASSERT_TRUE(wait_until([&] { return fx.cab.count() == 1; }));
  EXPECT_EQ(fx.cab.take().back().lamps, static_cast<unsigned>(CabLamp::handbrake) |
                                            static_cast<unsigned>(CabLamp::abs_active) |
                                            static_cast<unsigned>(CabLamp::motion_engaged));
}

TEST(CabOutput, SteeringTorqueIsLimitedRateLimitedAndCutInTheSafeState) {
  Fixture fx;
  CabOutputComponent out(fx.table, fx.link, CabOutputDef{0.02, 8.0, 80.0, std::nullopt});
  fx.set("steering/wheel_torque_nm", 20.0);
  std::vector<double> torque;
  for (int i = 0; i < 12; ++i) {
    out.on_external_step({i, 0.01 * (i + 1), 0.01});
    torque.push_back(out.torque_nm());
  }
  EXPECT_NEAR(torque[0], 0.8, 1e-12) << "80 N*m/s for 10 ms";
  EXPECT_NEAR(torque[4], 4.0, 1e-12);
  EXPECT_NEAR(torque[11], 8.0, 1e-12) << "held at the motor's limit";

  fx.set("session/safe_state", 1);
  out.on_external_step({12, 0.13, 0.01});
  EXPECT_EQ(out.torque_nm(), 0.0) << "cut at once, not ramped";
  fx.set("session/safe_state", 0);
  fx.set("input/buttons", static_cast<double>(static_cast<unsigned>(CabButton::emergency_stop)));
  out.on_external_step({13, 0.14, 0.01});
  EXPECT_EQ(out.torque_nm(), 0.0) << "e-stop";
  fx.set("input/buttons", 0);
  fx.set("steering/wheel_torque_nm", std::nan(""));
  out.on_external_step({14, 0.15, 0.01});
  EXPECT_EQ(out.torque_nm(), 0.0) << "a NaN torque is no torque";
  fx.set("steering/wheel_torque_nm", -3.0);
  out.on_external_step({15, 0.17, 0.01});  // on the 50 Hz grid (0.01, 0.03, ...): this one is sent
  EXPECT_NEAR(out.torque_nm(), -0.8, 1e-12) << "back from zero at the rate limit";

  ASSERT_TRUE(wait_until([&] { return fx.cab.count() >= 9; }));
  const auto frames = fx.cab.take();
  EXPECT_EQ(frames.back().steer_torque_mnm, -800);
}

TEST(CabOutput, OutGaugeDatagramHasTheDocumentedLayout) {
  namespace asio = boost::asio;
  asio::io_context io;
  asio::ip::udp::socket dash(io, asio::ip::udp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
  Fixture fx;
  CabOutputDef def;
  def.outgauge = parse_link_uri("udp:127.0.0.1:" + std::to_string(dash.local_endpoint().port()));
  CabOutputComponent out(fx.table, fx.link, def);
  fx.set("vehicle/speed", 20.0);
  fx.set("engine/rpm", 3000.0);
  fx.set("driveline/gear", 3);
  fx.set("engine/oil_pressure_low", 1);
  fx.set("input/buttons", static_cast<double>(static_cast<unsigned>(CabButton::indicator_right)));
  fx.set("lamp/indicator_right", 1);
  out.on_external_step({0, 1.25, 0.01});

  std::vector<std::uint8_t> b(200);
  asio::ip::udp::endpoint from;
  dash.non_blocking(true);
  std::size_t n = 0;
  ASSERT_TRUE(wait_until([&] {
    boost::system::error_code ec;
    n = dash.receive_from(asio::buffer(b), from, 0, ec);
    return !ec;
  }));
  ASSERT_EQ(n, 92u);
  EXPECT_EQ(u32_at(b, 0), 1250u);                             // time_ms
  EXPECT_EQ(std::memcmp(&b[4], "CABS", 4), 0);                // car
  EXPECT_EQ(b[8] | b[9] << 8, kOutGaugeMetric | kOutGaugeBar); // flags
  EXPECT_EQ(b[10], 4);                                        // gear 3 -> LFS 4 (0 R, 1 N, 2 first)
  EXPECT_FLOAT_EQ(f32_at(b, 12), 20.0f);                      // speed m/s
  EXPECT_FLOAT_EQ(f32_at(b, 16), 3000.0f);                    // rpm
  const std::uint32_t show = u32_at(b, 44);  // after dash_lights at 40
  EXPECT_EQ(show, outgauge_light::signal_right | outgauge_light::signal_any | outgauge_light::oil_warning);
  EXPECT_EQ(u32_at(b, 40) & show, show) << "every light shown is an available one";
  EXPECT_EQ(b[91], 0);                                        // display2 terminated
}

// The engine's warning lamps as the cab sees them in $CABOUT, lit by the engine model itself:
// engine/oil_pressure_low from the oil pressure the engine speed gives (key on), engine/fault
// from fault/engine_failure and a stall. Nothing here sets a lamp's signal.
namespace {

constexpr unsigned kOil = static_cast<unsigned>(CabLamp::oil_pressure_low);
constexpr unsigned kFault = static_cast<unsigned>(CabLamp::engine_fault);

// A parked 4x4 whose cab link answers a test cab on loopback UDP; the last $CABOUT lamps seen.
struct ParkedVehicle {
  std::unique_ptr<terrain::Terrain> ground = test::flat_ground("asphalt_dry", 41, 10.0);
  GameManager gm;
  vehicle::Vehicle* car = nullptr;
  CabLink link{parse_link_uri("udp:127.0.0.1:0"), CabLinkDef{5.0, 0.5}};
  Cab cab{link.local_port()};

  ParkedVehicle() {
    cab.transport.send(encode_cabin({1, 0, 0, 0, 0, 1, 0}) + "\r\n");
    wait_until([&] { return link.latest().link_ok; });
    SignalTable& s = gm.signals();
    terrain::declare_surface_signals(s, ground->surfaces());
    s.add("session/safe_state", {.unit = "bool", .kind = SignalKind::boolean});  // the session's
    auto& physics = gm.add_game_actor<vehicle::PhysicsWorld>(*ground);
    const auto def = vehicle::load_vehicle_def(read_toml_file(resolve_content_path("content/vehicles/light_utility_4x4.toml")));
    car = &gm.add_game_actor<vehicle::Vehicle>(def, physics, s, vehicle::StartPose{});
    gm.add_component<CabOutputComponent>(s, link);
  }

  // Drives for `seconds` with these buttons held, then returns the lamps of the last frame sent.
  unsigned lamps_after(double seconds, unsigned buttons) {
    DriverInput in;
    in.buttons = static_cast<std::uint16_t>(buttons);
    in.brake = 0.3;
    cab.take();
    for (int k = 0; k < static_cast<int>(seconds / 0.01); ++k) {
      car->set_input(in);
      gm.step_external();
    }
    const std::size_t sent = static_cast<std::size_t>(seconds / 0.02);
    EXPECT_TRUE(wait_until([&] { return cab.count() >= sent; }));
    const std::vector<CabOutFrame> frames = cab.take();
    return frames.empty() ? 0xffu : frames.back().lamps;
  }
  double value(const char* name) { return gm.signals().value(gm.signals().resolve(name)); }
};

}  // namespace

TEST(CabEngineLamps, TheOilLampFollowsTheEnginesOilPressure) {
  ParkedVehicle v;
  const unsigned key = static_cast<unsigned>(CabButton::ignition);
  const unsigned starter = static_cast<unsigned>(CabButton::starter);
  EXPECT_EQ(v.lamps_after(1.0, key) & (kOil | kFault), 0u) << "idling: pressure up, no fault";
  EXPECT_GT(v.value("engine/oil_pressure_pa"), 1.0e5);
  EXPECT_EQ(v.lamps_after(3.0, 0) & kOil, 0u) << "key off: the lamp has no power";
  EXPECT_EQ(v.value("engine/running"), 0.0);
  EXPECT_EQ(v.lamps_after(0.5, key) & kOil, kOil) << "key on, engine stopped: no oil pressure";
  EXPECT_LT(v.value("engine/oil_pressure_pa"), 0.5e5);
  v.lamps_after(1.5, key | starter);  // cranked until it fires
  EXPECT_EQ(v.value("engine/running"), 1.0);
  EXPECT_EQ(v.lamps_after(1.0, key) & kOil, 0u) << "running again: the lamp goes out";
}

TEST(CabEngineLamps, TheFaultLampFollowsTheEngineFailureFault) {
  ParkedVehicle v;
  const unsigned key = static_cast<unsigned>(CabButton::ignition);
  EXPECT_EQ(v.lamps_after(0.5, key) & kFault, 0u);
  SignalTable& s = v.gm.signals();
  ASSERT_EQ(s.try_set(s.resolve("fault/engine_failure"), 1.0), "");
  EXPECT_EQ(v.lamps_after(3.0, key) & (kFault | kOil), kFault | kOil) << "the engine died: fault and no oil pressure";
  ASSERT_EQ(s.try_set(s.resolve("fault/engine_failure"), 0.0), "");
  EXPECT_EQ(v.lamps_after(0.5, key) & (kFault | kOil), kOil) << "fault cleared; the stopped engine still has no pressure";
}
