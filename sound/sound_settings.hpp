#pragma once
// What the sound needs besides the signals: the installation's settings (calibration/sound.toml:
// speaker layout, mix gains, thresholds), the sound bank (content/sounds/sounds.toml: which file
// plays what, and how each surface sounds) and where the sources sit on the vehicle.
#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "sim/core/config.hpp"

namespace cabsim::sound {

enum class SpeakerLayout { stereo, quad, surround51 };
int channel_count(SpeakerLayout layout);
const char* layout_name(SpeakerLayout layout);

struct SoundGains {
  double engine = 1.0;    // the engine bay, at the front
  double exhaust = 0.8;
  double starter = 0.6;
  double stall = 0.8;
  double squeal = 0.7;
  double rolling = 0.6;
  double wind = 0.5;
  double impact = 1.0;
  double whine = 0.35;
};

struct SoundSettings {
  SpeakerLayout layout = SpeakerLayout::stereo;
  int sample_rate = 48000;
  std::string device;          // live output: an OpenAL device name; "" the default device
  double master_gain = 0.5;
  SoundGains gains;
  // Tyre squeal: combined slip sqrt(kappa^2 + tan(alpha)^2) where it starts and where it is full.
  double squeal_slip_onset = 0.12;
  double squeal_slip_full = 0.35;
  double squeal_min_speed_mps = 1.0;   // below this sliding speed the tyre does not sing
  double rolling_full_speed_mps = 25.0;
  double wind_full_speed_mps = 40.0;
  double impact_min_ns = 50.0;         // an impulse below this is not heard
  double impact_full_ns = 5000.0;      // ... at and above this at full gain
  double impact_retrigger_s = 0.06;
  // Gear whine: the mesh of the final-drive pinion, at teeth x propshaft rev/s.
  int whine_teeth = 13;                // a 40:13 (3.08) axle's pinion
  double whine_fade_in_hz = 40.0;      // the tone fades in between this mesh frequency...
  double whine_full_hz = 150.0;        // ... and this
};

// Reads calibration/sound.toml; unknown keys are errors naming the nearest key.
SoundSettings parse_sound_settings(const TomlDocument& doc);
SoundSettings load_sound_settings(const std::filesystem::path& file);

// content/sounds/sounds.toml: the files (paths relative to it) and the surfaces' sound.
struct EngineLoopDef {
  double rpm = 0.0;
  std::filesystem::path file;
};
struct SurfaceSoundDef {
  std::string rolling;         // a [[rolling]] name, "" for none
  double rolling_gain = 1.0;
  double rolling_pitch = 1.0;
  double squeal = 0.0;         // 1 on a hard, grippy surface; 0 where tyres do not squeal
};
struct SoundBankDef {
  std::vector<EngineLoopDef> engine_loops;  // ascending rpm
  std::filesystem::path starter, stall, squeal, wind, impact;
  std::filesystem::path whine;  // a looped tone, pitched to the mesh frequency
  double whine_base_hz = 500.0; // the tone's frequency in its file
  std::vector<std::pair<std::string, std::filesystem::path>> rolling;  // name, file
  std::map<std::string, SurfaceSoundDef> surfaces;                      // by surface name
};
SoundBankDef parse_sound_bank(const TomlDocument& doc);
SoundBankDef load_sound_bank(const std::filesystem::path& sounds_dir);  // reads sounds_dir/sounds.toml

// Where the sources are, in the vehicle frame (ISO 8855: x forward, y left, z up, from the CG),
// and the few vehicle numbers the mix scales by.
struct SoundVehicle {
  std::array<double, 3> head = {0.2, 0.45, 0.75};     // the listener: the driver's head
  std::array<double, 3> engine = {1.9, 0.0, 0.2};
  std::array<double, 3> exhaust = {-2.2, -0.6, -0.4};
  std::array<double, 3> body = {0.9, 0.0, 0.9};       // wind and impacts: the windscreen
  std::array<double, 3> driveline = {-1.689, 0.0, -0.45};  // gear whine: the rear axle's differential
  std::vector<std::array<double, 3>> wheels = {
      {1.689, 0.91, -0.45}, {1.689, -0.91, -0.45}, {-1.689, 0.91, -0.45}, {-1.689, -0.91, -0.45}};
  std::vector<double> wheel_radius_m = {0.47, 0.47, 0.47, 0.47};  // each wheel's tyre, beside `wheels`
  double idle_rpm = 800.0;
  double full_load_torque_nm = 800.0;  // the engine's peak torque: load = torque / this
  double static_wheel_load_n = 6000.0;
  double shaft_per_wheel = 5.91;       // propshaft rev per wheel rev: final drive x hub ratio
};

}  // namespace cabsim::sound
