// Benchmark, not a test: the cost of the sound per external step, on a session that keeps every
// source busy (engine sweeping, four wheels changing surface and slip, wind, impacts).
// Prints JSON: sound_update_us (signals -> OpenAL sources: the figure with the 50 us goal),
// sound_render_us (mixing dt of samples in the loopback device and appending them to the WAV),
// both the mean over the steps, and the p99 of the update. A second argument N adds N other
// cabs (the classroom's remote vehicles) circling at 10 to 150 m, engines sweeping.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <vector>

#include "sound/sound_component.hpp"
#include "sim/core/remote_vehicles.hpp"
#include "sim/core/signals.hpp"
#include "sim/terrain/surfaces.hpp"

using namespace cabsim;
using namespace cabsim::sound;

int main(int argc, char** argv) {
  const int steps = argc > 1 ? std::max(100, std::atoi(argv[1])) : 3000;
  SignalTable t;
  Signal rpm = t.add_real("engine/rpm", "rpm"), torque = t.add_real("engine/torque_nm", "N m");
  Signal running = t.add("engine/running", {.kind = SignalKind::boolean, .initial = 1});
  Signal throttle = t.add_real("input/throttle", ""), speed = t.add_real("vehicle/speed", "m/s");
  Signal vx = t.add_real("vehicle/vx", "m/s");
  t.add_real("vehicle/vy", "m/s");
  t.add_real("vehicle/vz", "m/s");
  t.add("session/paused", {.kind = SignalKind::boolean});
  t.add("input/buttons", {.kind = SignalKind::integer, .initial = 2});  // the ignition on
  Signal impulse = t.add("vehicle/impact_impulse_ns", {.unit = "N s", .min = 0.0});
  struct W { Signal omega, slip, alpha, fz, surface; };
  std::vector<W> wheels;
  for (int i = 0; i < 4; ++i) {
    const std::string w = "wheel/" + std::to_string(i) + "/";
    wheels.push_back({t.add_real(w + "omega", "rad/s"), t.add_real(w + "slip", ""), t.add_real(w + "slip_angle", "rad"),
                      t.add_real(w + "fz", "N"), t.add(w + "surface", {.kind = SignalKind::integer})});
  }
  const int n_remotes = argc > 2 ? std::max(0, std::atoi(argv[2])) : 0;
  struct Peer { Signal x, y, yaw, speed, rpm, throttle; };
  std::vector<Peer> peers;
  RemoteVehicles remotes;
  for (int i = 0; i < n_remotes; ++i) {
    const std::string p = "peer/cab" + std::to_string(i) + "/";
    peers.push_back({t.add_real(p + "x", "m"), t.add_real(p + "y", "m"), t.add_real(p + "yaw", "rad"),
                     t.add_real(p + "speed", "m/s"), t.add_real(p + "engine_rpm", "rpm"), t.add_real(p + "throttle", "")});
    t.add(p + "in_world", {.kind = SignalKind::boolean, .initial = 1});
    remotes.add({.signal_prefix = "peer/cab" + std::to_string(i), .vehicle_kind = ""});
  }
  const auto wav = std::filesystem::temp_directory_path() / "cabsim_bench_sound.wav";
  SoundComponent sound(t, load_sound_settings(CABSIM_SOUND_SETTINGS), CABSIM_SOUNDS_DIR, SoundOutput::wav_file(wav), {},
                       terrain::SurfaceTable::load_file(CABSIM_SOUNDS_DIR "/../surfaces.toml").names(), &remotes);
  std::vector<double> update_us, render_us;
  using clock = std::chrono::steady_clock;
  const double dt = 0.01;
  for (int k = 1; k <= steps; ++k) {
    const double time = k * dt;
    const double phase = std::fmod(time, 10.0) / 10.0;
    rpm.set(800.0 + 1700.0 * phase);
    throttle.set(phase);
    torque.set(300.0 + 400.0 * phase);
    running.set(1.0);
    speed.set(30.0 * phase);
    vx.set(30.0 * phase);
    impulse.set(k % 150 == 0 ? 2000.0 : 0.0);
    for (int i = 0; i < 4; ++i) {
      wheels[i].omega.set(30.0 * phase / 0.47);
      wheels[i].slip.set(0.3 * std::fabs(std::sin(time + i)));
      wheels[i].alpha.set(0.1 * std::sin(0.7 * time));
      wheels[i].fz.set(6000.0 + 1000.0 * std::sin(time * 3.0 + i));
      wheels[i].surface.set(static_cast<int>(time / 2.0 + i) % 8);
    }
    for (int i = 0; i < n_remotes; ++i) {  // circling, each at its own radius: the nearest change
      const double radius = 10.0 + 140.0 * std::fabs(std::sin(0.1 * time + i)), angle = 0.2 * time + i;
      peers[i].x.set(radius * std::cos(angle));
      peers[i].y.set(radius * std::sin(angle));
      peers[i].yaw.set(angle + 1.5707963);
      peers[i].speed.set(0.2 * radius);
      peers[i].rpm.set(900.0 + 1500.0 * std::fmod(phase + 0.1 * i, 1.0));
      peers[i].throttle.set(std::fmod(phase + 0.1 * i, 1.0));
    }
    const StepContext ctx{k, time, dt};
    const auto a = clock::now();
    sound.update(ctx);
    const auto b = clock::now();
    sound.render(ctx);
    const auto c = clock::now();
    update_us.push_back(std::chrono::duration<double, std::micro>(b - a).count());
    render_us.push_back(std::chrono::duration<double, std::micro>(c - b).count());
  }
  sound.finish();
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
  };
  std::vector<double> sorted = update_us;
  std::sort(sorted.begin(), sorted.end());
  const double p99 = sorted[static_cast<std::size_t>(0.99 * static_cast<double>(sorted.size() - 1))];
  std::cout << "{\"steps\": " << steps << ", \"remotes\": " << n_remotes << ", \"sound_update_us\": " << mean(update_us)
            << ", \"sound_update_p99_us\": " << p99 << ", \"sound_render_us\": " << mean(render_us)
            << ", \"realtime_factor\": " << (dt * 1e6) / (mean(update_us) + mean(render_us)) << "}\n";
  std::filesystem::remove(wav);
  return 0;
}
