#pragma once
// The session's sound: OpenAL Soft sources placed on the vehicle around the listener at the
// driver's head, updated from the signal table once per external step.
//
//   engine   several loops recorded at set rpm, the two nearest crossfaded (equal power) and each
//            pitched by rpm / its rpm; gain by load (torque and throttle); played from the engine
//            bay and, louder with load, from the exhaust. Below running: the engine runs down.
//   starter  a loop while the starter is held with the ignition on and the engine not running.
//   stall    a one-shot when the engine stops with the ignition still on.
//   tyres    per wheel: squeal from combined slip on surfaces that squeal (asphalt), scaled by
//            load and sliding speed; rolling noise of the wheel's surface by wheel speed.
//   whine    the final-drive pinion's gear mesh: a tone at teeth x propshaft rev/s (the mean
//            wheel speed through hub and final drive; teeth from sound.toml), from the rear
//            differential, gain with engine torque, faded in over the lowest mesh frequencies.
//   wind     by airspeed (|vehicle/vx, vy, vz|: still air).
//   impact   a one-shot by `vehicle/impact_impulse_ns` (the collision impulse of the step).
//   others   the classroom's other cabs (the RemoteVehicles list given, read on the simulation
//            thread: new entries picked up each step): each heard from its PREFIX/x, y, z around
//            the driver's head (the own pose), an engine (the same loops, by PREFIX/engine_rpm,
//            gain by throttle) and a rolling noise (the road's, by speed), attenuated by OpenAL's
//            inverse distance clamped (reference 5 m, rolloff 1: 100 m is a twentieth) and
//            Doppler-shifted by its velocity relative to ours. Silent while not in_world (without
//            in_world: while stale). Only the 8 nearest are heard (a voice each, kept while it
//            stays among them), so a classroom of 16 does not exhaust OpenAL's sources.
//
// Outputs: a WAV file through ALC_SOFT_loopback — each external step renders exactly the samples
// of its dt (rounded on the running total, so any dt keeps the file's length true) and appends
// them: deterministic (same signals, same samples) and as fast as the mixer runs; or the live
// device (OpenAL's default or a named one), where no device means no sound and one note on stderr,
// never an error. The live device plays sound.toml's speaker layout when prepare_live_sound()
// named it before the process's first use of the sound library (see there). Paused
// (session/paused) is silent; an e-stopped session keeps its sound.
//
// The own vehicle's input signals must be declared (an undeclared one is an error naming it); the
// own pose (vehicle/x..yaw) and a remote vehicle's signals may be absent and read as 0.
// The signals are resolved once, at construction; each step reads them through their slots.
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "sound/sound_settings.hpp"
#include "sim/core/game_manager.hpp"
#include "sim/core/remote_vehicles.hpp"
#include "sim/core/signals.hpp"

namespace cabsim::sound {

struct SoundOutput {
  enum class Kind { wav_file, live_device };
  Kind kind = Kind::live_device;
  std::filesystem::path wav;
  static SoundOutput wav_file(std::filesystem::path path) { return {Kind::wav_file, std::move(path)}; }
  static SoundOutput live() { return {Kind::live_device, {}}; }
};

// What one step asked of the mixer, for tests and the console: the targets before smoothing.
struct SoundLevels {
  double engine = 0.0, exhaust = 0.0, starter = 0.0, wind = 0.0;
  double whine = 0.0, whine_hz = 0.0;  // level, and the mesh frequency it is pitched to
  std::vector<double> squeal;   // per wheel
  std::vector<double> rolling;  // per wheel
  struct Remote {               // per remote vehicle, in the order they appeared
    double engine = 0.0, rolling = 0.0;  // levels before distance attenuation
    double distance_m = 0.0;             // from the driver's head
    double attenuation = 1.0;            // OpenAL's inverse distance clamped at that distance
    bool heard = false;                  // in the world and among the nearest: has a voice
  };
  std::vector<Remote> remotes;
  bool paused = false;
  int impacts = 0;              // one-shots triggered so far
  int stalls = 0;
};

// The live device's speaker layout is the sound library's configuration, which it reads once,
// at its first use in the process, from the environment and its files; this sets it (the user's
// own configuration kept, its layout overridden). It changes the environment: call it before the
// process starts other threads, and before any SoundComponent is made. A live device opened
// without it plays the layout of the user's configuration (its note says so).
void prepare_live_sound(SpeakerLayout layout);

class SoundComponent final : public Component {
public:
  // Loads the sound bank from sounds_dir (sounds.toml and its WAVs) and opens the output.
  // Throws InputError for a bad bank or settings, RuntimeFailure when the WAV file or the loopback
  // device cannot be made. A missing live device is not an error (see active()).
  SoundComponent(const SignalTable& signals, const SoundSettings& settings, const std::filesystem::path& sounds_dir,
                 const SoundOutput& output, const SoundVehicle& vehicle,
                 const std::vector<std::string>& surface_names, const RemoteVehicles* remotes = nullptr);
  ~SoundComponent() override;

  void on_external_step(const StepContext& ctx) override;

  // The parameter update alone (signals -> OpenAL sources), without rendering: what the bench
  // times. on_external_step() = update() + render.
  void update(const StepContext& ctx);
  // Renders and appends the samples up to ctx.time_s (loopback only).
  void render(const StepContext& ctx);
  // Writes the WAV file's final header and closes it (also done by the destructor).
  void finish();

  bool active() const;                 // false: a live output with no device, nothing plays
  const std::string& note() const;     // why it is inactive, or which device plays
  int channels() const;
  int sample_rate() const;
  std::uint64_t frames_written() const;
  const SoundLevels& levels() const;

  struct Impl;

private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace cabsim::sound
