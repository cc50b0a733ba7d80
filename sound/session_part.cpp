#include "sound/session_part.hpp"

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <system_error>
#include <vector>

#include <CLI/CLI.hpp>

#include "sim/core/paths.hpp"
#include "sim/session/session.hpp"
#include "sound/sound_component.hpp"
#include "sound/sound_vehicle.hpp"

namespace cabsim::sound {

namespace {
bool sound_device_present() {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists("/dev/snd", ec)) return true;
  if (std::getenv("PULSE_SERVER")) return true;
  const char* runtime = std::getenv("XDG_RUNTIME_DIR");
  return runtime && fs::exists(fs::path(runtime) / "pulse/native", ec);
}

class SoundPart final : public session::SessionPart {
public:
  void add_options(CLI::App& run, CLI::App& replay) override {
    run.add_option("--audio-out", audio_out_, "Render the session's sound to a WAV file");
    run.add_flag("--no-sound", no_sound_, "Do not play sound on the sound device (a real-time session plays it by default)");
    replay.add_option("--audio-out", audio_out_, "Render the session's sound to a WAV file");
  }

  // The live device's speaker layout, set while the process has no other thread yet.
  void prepare(session::SessionOptions&, const session::SessionRequest& request) override {
    if (plays_live(request) && sound_device_present())
      prepare_live_sound(load_sound_settings(resolve_content_path("calibration/sound.toml")).layout);
  }

  // A replay plays no sound on the device; it renders --audio-out alone.
  void attach(session::Session& s, const session::SessionRequest& request, session::SessionOffers&) override {
    if (audio_out_.empty() && !plays_live(request)) return;
    if (audio_out_.empty() && !sound_device_present()) {
      // Opening OpenAL's default device here would only fill the terminal with ALSA's complaints.
      std::cout << "cabsim: note: no sound device (no /dev/snd, no PulseAudio): the session is silent\n";
      return;
    }
    auto& sound = s.manager().add_component<SoundComponent>(
        s.signals(), load_sound_settings(resolve_content_path("calibration/sound.toml")),
        resolve_content_path("content/sounds"), audio_out_.empty() ? SoundOutput::live() : SoundOutput::wav_file(audio_out_),
        sound_vehicle_from(s.vehicle().def(), s.vehicle().layout()), s.terrain().surfaces().names(),
        &s.manager().remote_vehicles());
    if (audio_out_.empty() && sound.active()) std::cout << "cabsim: sound: " << sound.note() << "\n";
  }

private:
  bool plays_live(const session::SessionRequest& request) const {
    return audio_out_.empty() && !request.replay() && request.realtime && !no_sound_;
  }

  std::string audio_out_;
  bool no_sound_ = false;
};
}  // namespace

std::unique_ptr<session::SessionPart> make_session_part() { return std::make_unique<SoundPart>(); }

}  // namespace cabsim::sound
