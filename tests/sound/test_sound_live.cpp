// The live output's speaker layout comes from calibration/sound.toml: prepare_live_sound() points
// OpenAL Soft at a configuration naming the layout before it starts. Here the "sound card" is OpenAL Soft's own
// wave-file backend (chosen by the user's ALSOFT_CONF, which the component keeps), so the test
// reads back what the live device played: four channels for a quad layout, and a source behind
// the listener in the rear pair.
//
// Its own program: OpenAL reads its configuration once per process, at the first OpenAL call,
// so no other sound test may run before it in the same process.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "test_sound_util.hpp"

using namespace cabsim;
using namespace cabsim::sound;
using namespace cabsim::sound::testing;

TEST(SoundLive, QuadLayoutFromTheSettingsReachesTheLiveDevice) {
  const auto played = temp_wav("live_played");
  const auto user_conf = std::filesystem::path(::testing::TempDir()) /
                         ("cabsim_sound_" + std::to_string(static_cast<long>(::getpid())) + "_user.conf");
  temp_files().paths.push_back(user_conf);
  std::ofstream(user_conf) << "[general]\ndrivers = wave\nchannels = stereo\n[wave]\nfile = " << played.string() << "\n";
  ::setenv("ALSOFT_CONF", user_conf.c_str(), 1);

  SoundSettings s = test_settings();
  s.layout = SpeakerLayout::quad;  // overrides the user's `channels = stereo`
  prepare_live_sound(s.layout);
  Rig rig;
  rig.engine(1500.0);
  SoundVehicle v;
  v.engine = {v.head[0] - 2.0, v.head[1], v.head[2]};  // behind the driver
  v.exhaust = v.engine;
  {
    SoundComponent sound(rig.table, s, CABSIM_SOUNDS_DIR, SoundOutput::live(), v, shipped_surface_names());
    ASSERT_TRUE(sound.active()) << sound.note();
    EXPECT_NE(sound.note().find("speaker layout quad"), std::string::npos) << sound.note();
    for (int k = 0; k < 50; ++k) {  // the wave backend plays in real time
      rig.run(sound, 0.01);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }  // closing the device finishes the file
  const WavData d = read_wav(played);
  ASSERT_EQ(d.channels, 4);
  const double seconds = static_cast<double>(d.frames()) / d.sample_rate;
  ASSERT_GT(seconds, 0.3);
  const double front = rms(channel(d, 0, 0.1, seconds)) + rms(channel(d, 1, 0.1, seconds));
  const double back = rms(channel(d, 2, 0.1, seconds)) + rms(channel(d, 3, 0.1, seconds));
  EXPECT_GT(back, 0.0);
  EXPECT_GT(back, 3.0 * front);
}
