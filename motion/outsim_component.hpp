#pragma once
// LFS OutSim output for motion-platform software that does its own washout (SimTools,
// FlyPT Mover and the like): each external step the vehicle's motion from the signal table goes
// out as one OutSim packet (PROTOCOLS-EXTERNAL.md) over UDP. Like the platform link, the
// simulation thread only hands the packet over (LatestMailbox, never waits); an io_context thread
// sends it, at most once per `period_s` (default: the external step).
//
// Reads: vehicle/x, y, z (m, world), vehicle/roll, pitch, yaw (rad), vehicle/vx, vy, vz (m/s,
// world), vehicle/fx, fy, fz (specific force at the CG, vehicle frame) and vehicle/p, q, r
// (rad/s, vehicle frame). The packet's acceleration is the CG's world acceleration
// a = R f + g (g = (0, 0, -9.81)): OutSim carries acceleration, not specific force, so gravity is
// taken out; its angular velocity is R (p, q, r). R = Rz(yaw) Ry(pitch) Rx(roll), as the vehicle
// publishes its attitude.
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "motion/moog.hpp"
#include "sim/core/game_manager.hpp"
#include "sim/core/mailbox.hpp"
#include "sim/core/signals.hpp"

namespace cabsim::motion {

// The OutSim state of the vehicle as the signal table has it now.
class OutSimReader {
public:
  explicit OutSimReader(const SignalTable& signals);  // InputError naming a missing signal
  OutSimState read(double time_s) const;

private:
  const SignalTable& signals_;
  std::array<SignalId, 15> id_{};  // x y z, roll pitch yaw, vx vy vz, fx fy fz, p q r
};

class OutSimComponent : public cabsim::Component {
public:
  // `uri`: udp:HOST:PORT (InputError otherwise or when HOST does not resolve; RuntimeFailure
  // when no socket opens). `id`: the optional trailing OutSim ID (68-byte packets).
  OutSimComponent(const SignalTable& signals, const std::string& uri, double period_s,
                  std::optional<std::int32_t> id = std::nullopt);
  ~OutSimComponent() override;
  OutSimComponent(const OutSimComponent&) = delete;
  OutSimComponent& operator=(const OutSimComponent&) = delete;

  void on_external_step(const StepContext& ctx) override;

  std::uint64_t sent() const { return sent_.load(std::memory_order_relaxed); }
  std::uint64_t send_errors() const { return errors_.load(std::memory_order_relaxed); }

private:
  struct Packet {
    std::array<std::uint8_t, 68> bytes{};
    std::size_t size = 0;
  };
  struct Io;
  OutSimReader reader_;
  std::optional<std::int32_t> id_;
  LatestMailbox<Packet> mailbox_;
  std::unique_ptr<Io> io_;
  std::thread thread_;
  std::atomic<std::uint64_t> sent_{0}, errors_{0};
};

}  // namespace cabsim::motion
