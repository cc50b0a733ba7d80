// The classroom's other cabs heard: a remote vehicle's engine and tyres, placed around the
// driver's head and attenuated by distance, silent out of the world, only the nearest heard, and
// the same samples for the same signals.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "sim/core/remote_vehicles.hpp"
#include "test_sound_util.hpp"

using namespace cabsim;
using namespace cabsim::sound;
using namespace cabsim::sound::testing;

namespace {

// One other cab's signals, as the classroom's peer table declares them.
struct Peer {
  Signal x, y, z, roll, pitch, yaw, speed, in_world, stale, rpm, throttle;
  Peer(SignalTable& t, const std::string& prefix) {
    const std::string p = prefix + "/";
    x = t.add_real(p + "x", "m");
    y = t.add_real(p + "y", "m");
    z = t.add_real(p + "z", "m");
    roll = t.add_real(p + "roll", "rad");
    pitch = t.add_real(p + "pitch", "rad");
    yaw = t.add_real(p + "yaw", "rad");
    speed = t.add_real(p + "speed", "m/s");
    in_world = t.add(p + "in_world", {.unit = "bool", .kind = SignalKind::boolean});
    stale = t.add(p + "stale", {.unit = "bool", .kind = SignalKind::boolean});
    rpm = t.add_real(p + "engine_rpm", "rpm");
    throttle = t.add_real(p + "throttle", "");
  }
  // `ahead_m` in front of the driver's head, driving across (yaw 90 deg: no Doppler shift).
  void at(double ahead_m, const SoundVehicle& own) {
    x.set(own.head[0] + ahead_m);
    y.set(own.head[1]);
    z.set(own.head[2]);
    yaw.set(0.5 * std::numbers::pi);
    speed.set(8.0);
    in_world.set(1.0);
    rpm.set(1400.0);
    throttle.set(0.5);
  }
};

std::unique_ptr<SoundComponent> make_heard(Rig& rig, const std::filesystem::path& wav, const RemoteVehicles& remotes) {
  return std::make_unique<SoundComponent>(rig.table, test_settings(), CABSIM_SOUNDS_DIR, SoundOutput::wav_file(wav),
                                          SoundVehicle{}, shipped_surface_names(), &remotes);
}

// The own cab stands with its engine off (silent); the other one appears at 0.5 s 10 m ahead,
// is 80 m ahead from 1.5 s and leaves the world at 2.5 s.
std::filesystem::path render_near_far_gone(const std::string& name) {
  Rig rig;
  rig.engine_off();
  Peer peer(rig.table, "peer/cab2");
  RemoteVehicles remotes;
  const auto wav = temp_wav(name);
  auto sound = make_heard(rig, wav, remotes);
  rig.run(*sound, 0.5);
  peer.at(10.0, SoundVehicle{});
  remotes.add({.signal_prefix = "peer/cab2", .vehicle_kind = "truck_6x6", .wheels = 6, .known_kind = true});
  rig.run(*sound, 1.0);
  EXPECT_TRUE(sound->levels().remotes.at(0).heard);
  EXPECT_NEAR(sound->levels().remotes[0].distance_m, 10.0, 1e-9);
  EXPECT_NEAR(sound->levels().remotes[0].attenuation, 0.5, 1e-9);
  EXPECT_GT(sound->levels().remotes[0].engine, 0.5);
  EXPECT_GT(sound->levels().remotes[0].rolling, 0.0);
  peer.at(80.0, SoundVehicle{});
  rig.run(*sound, 1.0);
  EXPECT_NEAR(sound->levels().remotes[0].distance_m, 80.0, 1e-9);
  peer.in_world.set(0.0);
  rig.run(*sound, 0.5);
  EXPECT_FALSE(sound->levels().remotes[0].heard);
  sound->finish();
  return wav;
}

std::string bytes_of(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST(SoundPeers, ANearCabIsLouderThanAFarOneAndSilentOutOfTheWorld) {
  const WavData d = read_wav(render_near_far_gone("peer_near_far"));
  EXPECT_EQ(peak(channel(d, -1, 0.0, 0.5)), 0.0);  // before it appeared: the own cab is silent
  const double near = rms(channel(d, -1, 0.7, 1.5)), far = rms(channel(d, -1, 1.7, 2.5));
  std::printf("other cab at 10 m: rms %.4f, at 80 m: %.4f (x%.1f)\n", near, far, near / far);
  EXPECT_GT(far, 0.0005);  // faint, still heard
  EXPECT_GT(near, 4.0 * far);
  EXPECT_EQ(peak(channel(d, -1, 2.6, 3.0)), 0.0);  // out of the world: after the fade, not a sample
}

TEST(SoundPeers, TheSameSignalsRenderTheSameSamples) {
  const auto a = render_near_far_gone("peer_det_a"), b = render_near_far_gone("peer_det_b");
  const std::string bytes = bytes_of(a);
  EXPECT_GT(bytes.size(), 1000u);
  EXPECT_EQ(bytes, bytes_of(b));
}

TEST(SoundPeers, OnlyTheEightNearestAreHeard) {
  Rig rig;
  rig.engine_off();
  RemoteVehicles remotes;
  std::vector<std::unique_ptr<Peer>> peers;
  // Sixteen cabs, the farther ones first in the list: the nearest are picked by distance.
  for (int i = 0; i < 16; ++i) {
    const std::string prefix = "peer/cab" + std::to_string(i);
    peers.push_back(std::make_unique<Peer>(rig.table, prefix));
    peers.back()->at(10.0 * (16 - i), SoundVehicle{});
    remotes.add({.signal_prefix = prefix, .vehicle_kind = ""});
  }
  auto sound = make_heard(rig, temp_wav("peer_cap"), remotes);
  rig.run(*sound, 0.05);
  const auto& levels = sound->levels().remotes;
  ASSERT_EQ(levels.size(), 16u);
  for (std::size_t i = 0; i < 16; ++i) EXPECT_EQ(levels[i].heard, i >= 8) << "cab " << i;
  // The nearest leaves the world: the ninth nearest takes its voice.
  peers[15]->in_world.set(0.0);
  rig.run(*sound, 0.05);
  EXPECT_FALSE(levels[15].heard);
  EXPECT_TRUE(levels[7].heard);
}

TEST(SoundPeers, WithoutEngineSignalsOnlyTheTyresAreHeard) {
  Rig rig;
  rig.engine_off();
  const std::string p = "peer/old/";
  const Signal x = rig.table.add_real(p + "x", "m");
  rig.table.add_real(p + "speed", "m/s").set(10.0);
  rig.table.add(p + "stale", {.unit = "bool", .kind = SignalKind::boolean});  // no in_world: present while fresh
  x.set(20.0);
  RemoteVehicles remotes;
  remotes.add({.signal_prefix = "peer/old", .vehicle_kind = ""});
  auto sound = make_heard(rig, temp_wav("peer_old"), remotes);
  rig.run(*sound, 0.05);
  ASSERT_EQ(sound->levels().remotes.size(), 1u);
  EXPECT_TRUE(sound->levels().remotes[0].heard);
  EXPECT_EQ(sound->levels().remotes[0].engine, 0.0);
  EXPECT_GT(sound->levels().remotes[0].rolling, 0.0);
}
