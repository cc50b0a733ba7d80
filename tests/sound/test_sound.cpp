// The sound component rendered through OpenAL Soft's loopback device to WAV files, and asserted
// from the samples read back: silence when paused, the engine's note rising with rpm, squeal
// only at high slip on a squealing surface, left/right (and front/back) following the sources,
// the same samples for the same session, and a file exactly as long as the session.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>

#include "sound/sound_vehicle.hpp"
#include "test_sound_util.hpp"
#include "sim/core/error.hpp"

using namespace cabsim;
using namespace cabsim::sound;
using namespace cabsim::sound::testing;

namespace {

std::string bytes_of(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST(Sound, WavWriterRoundTripsAndKeepsItsHeaderTrue) {
  const auto path = temp_wav("roundtrip");
  {
    WavWriter w(path, 48000, 2);
    const std::vector<float> block = {0.0f, 0.5f, -0.5f, 1.0f, 2.0f, -2.0f};
    w.append(block);
    const WavData partial = read_wav(path);  // readable before close
    EXPECT_EQ(partial.frames(), 3u);
    w.append(block);
  }
  const WavData d = read_wav(path);
  ASSERT_EQ(d.channels, 2);
  ASSERT_EQ(d.sample_rate, 48000);
  ASSERT_EQ(d.frames(), 6u);
  EXPECT_NEAR(d.samples[1], 0.5, 1e-4);
  EXPECT_NEAR(d.samples[2], -0.5, 1e-4);
  EXPECT_NEAR(d.samples[4], 32767.0 / 32768.0, 1e-6);  // clamped
  EXPECT_NEAR(d.samples[5], -32767.0 / 32768.0, 1e-6);
}

TEST(Sound, SilentWhilePausedAndBackAfter) {
  Rig rig;
  rig.engine(1200.0);
  rig.drive(15.0, 0);
  const auto wav = temp_wav("paused");
  auto sound = make_sound(rig, wav);
  rig.run(*sound, 0.5);
  rig.paused.set(1.0);
  rig.run(*sound, 0.5);
  rig.paused.set(0.0);
  rig.run(*sound, 0.5);
  sound->finish();
  const WavData d = read_wav(wav);
  EXPECT_GT(rms(channel(d, -1, 0.1, 0.5)), 0.01);
  // The first paused step fades out (OpenAL ramps the gain); after it, not one sample.
  EXPECT_EQ(peak(channel(d, -1, 0.52, 1.0)), 0.0);
  EXPECT_GT(rms(channel(d, -1, 1.05, 1.5)), 0.01);
}

TEST(Sound, AnEStoppedSessionKeepsItsSound) {
  Rig rig;
  rig.engine(1000.0);
  const auto wav = temp_wav("estop");
  auto sound = make_sound(rig, wav);
  rig.run(*sound, 0.3);
  rig.estop.set(1.0);  // the platform stops; the engine is still heard
  rig.run(*sound, 0.3);
  sound->finish();
  const WavData d = read_wav(wav);
  const double before = rms(channel(d, -1, 0.1, 0.3)), after = rms(channel(d, -1, 0.35, 0.6));
  EXPECT_GT(after, 0.01);
  EXPECT_NEAR(after / before, 1.0, 0.2);
}

TEST(Sound, EngineFundamentalRisesWithRpm) {
  double previous = 0.0;
  for (const double r : {900.0, 1300.0, 1800.0, 2300.0}) {
    Rig rig;
    rig.engine(r);
    const auto wav = temp_wav("rpm" + std::to_string(static_cast<int>(r)));
    auto sound = make_sound(rig, wav);
    rig.run(*sound, 0.8);
    sound->finish();
    const WavData d = read_wav(wav);
    const double f = fundamental_hz(channel(d, -1, 0.2, 0.8), d.sample_rate, 30.0, 400.0);
    const double firing = r / 60.0 * 4.0;  // V8, four-stroke
    std::printf("%.0f rpm: fundamental %.2f Hz (firing %.2f Hz)\n", r, f, firing);
    EXPECT_NEAR(f, firing, 0.05 * firing) << "at " << r << " rpm";
    EXPECT_GT(f, previous * 1.15) << "at " << r << " rpm";
    previous = f;
  }
}

TEST(Sound, SquealOnlyAtHighSlipOnAsphalt) {
  auto squeal_band = [](double slip, int surface) {
    Rig rig;
    rig.engine(1000.0);
    rig.drive(15.0, surface, slip, 0.0);
    const auto wav = temp_wav("squeal");
    auto sound = make_sound(rig, wav);
    rig.run(*sound, 0.6);
    sound->finish();
    const WavData d = read_wav(wav);
    return band_energy(channel(d, -1, 0.1, 0.6), d.sample_rate, 1200.0, 3200.0);
  };
  const double low = squeal_band(0.03, 0), high = squeal_band(0.6, 0);
  std::printf("squeal band energy, asphalt: slip 0.03 %.3g, slip 0.6 %.3g (x%.1f)\n", low, high, high / low);
  EXPECT_GT(high, 10.0 * low) << "low " << low << " high " << high;
  // On gravel (index 2) the tyre does not sing, whatever its slip.
  const double gravel_low = squeal_band(0.03, 2), gravel_high = squeal_band(0.6, 2);
  std::printf("squeal band energy, gravel: slip 0.03 %.3g, slip 0.6 %.3g\n", gravel_low, gravel_high);
  // (The wheel spinning faster makes the gravel's own rolling a little louder: that is allowed,
  // a tenth of the squeal's rise on asphalt is not.)
  EXPECT_LT(gravel_high - gravel_low, 0.1 * (high - low)) << "gravel low " << gravel_low << " high " << gravel_high;
}

TEST(Sound, NoSquealLevelOnLooseGround) {
  Rig rig;
  rig.drive(15.0, 2, 0.8, 0.3);  // gravel, sliding hard
  auto sound = make_sound(rig, temp_wav("gravel_level"));
  rig.run(*sound, 0.05);
  for (double s : sound->levels().squeal) EXPECT_EQ(s, 0.0);
  for (double r : sound->levels().rolling) EXPECT_GT(r, 0.0);
}

TEST(Sound, SquealFromCombinedSlipOfSlipAngle) {
  Rig rig;
  rig.drive(15.0, 0, 0.0, 0.4);  // cornering at the limit: no longitudinal slip
  auto sound = make_sound(rig, temp_wav("slip_angle"));
  rig.run(*sound, 0.05);
  for (double s : sound->levels().squeal) EXPECT_GT(s, 0.5);
  rig.drive(15.0, 0, 0.0, 0.02);
  rig.run(*sound, 0.05);
  for (double s : sound->levels().squeal) EXPECT_EQ(s, 0.0);
}

TEST(Sound, BalanceFollowsASourceMovedToOneSide) {
  auto left_right = [](double y) {
    Rig rig;
    rig.engine(1500.0);
    SoundVehicle v;
    v.engine = {v.head[0] + 0.5, v.head[1] + y, v.head[2]};
    v.exhaust = v.engine;
    const auto wav = temp_wav("balance");
    auto sound = make_sound(rig, wav, test_settings(), v);
    rig.run(*sound, 0.4);
    sound->finish();
    const WavData d = read_wav(wav);
    return std::pair{rms(channel(d, 0, 0.1, 0.4)), rms(channel(d, 1, 0.1, 0.4))};
  };
  const auto [l_left, r_left] = left_right(+2.0);   // y left
  const auto [l_right, r_right] = left_right(-2.0);
  const auto [l_mid, r_mid] = left_right(0.0);
  std::printf("engine L/R rms: left %.3f/%.3f, right %.3f/%.3f, middle %.3f/%.3f\n", l_left, r_left, l_right,
              r_right, l_mid, r_mid);
  EXPECT_GT(l_left, 3.0 * r_left);
  EXPECT_GT(r_right, 3.0 * l_right);
  EXPECT_NEAR(l_mid / r_mid, 1.0, 0.05);
}

TEST(Sound, SquealOfOneSidesWheelsIsHeardOnThatSide) {
  // Wheels 0 and 2 are on the left, 1 and 3 on the right (the driver sits on the left).
  auto left_right = [](int first_wheel) {
    Rig rig;
    rig.drive(15.0, 0, 0.0, 0.0);
    for (int w : {first_wheel, first_wheel + 2}) rig.wheel[static_cast<std::size_t>(w)].slip.set(0.6);
    const auto wav = temp_wav("wheels");
    auto sound = make_sound(rig, wav);
    rig.run(*sound, 0.5);
    sound->finish();
    const WavData d = read_wav(wav);
    return std::pair{band_energy(channel(d, 0, 0.1, 0.5), d.sample_rate, 1200.0, 3200.0),
                     band_energy(channel(d, 1, 0.1, 0.5), d.sample_rate, 1200.0, 3200.0)};
  };
  const auto [l_of_left, r_of_left] = left_right(0);
  const auto [l_of_right, r_of_right] = left_right(1);
  std::printf("squeal band L/R: left wheels %.2f, right wheels %.2f\n", l_of_left / r_of_left, l_of_right / r_of_right);
  EXPECT_GT(l_of_left, 2.0 * r_of_left);
  EXPECT_GT(r_of_right, 2.0 * l_of_right);
}

TEST(Sound, QuadLayoutPutsASourceBehindInTheRearSpeakers) {
  SoundSettings s = test_settings();
  s.layout = SpeakerLayout::quad;
  Rig rig;
  rig.engine(1500.0);
  SoundVehicle v;
  v.engine = {v.head[0] - 2.0, v.head[1], v.head[2]};  // behind the driver
  v.exhaust = v.engine;
  const auto wav = temp_wav("quad");
  auto sound = make_sound(rig, wav, s, v);
  EXPECT_EQ(sound->channels(), 4);
  rig.run(*sound, 0.4);
  sound->finish();
  const WavData d = read_wav(wav);
  ASSERT_EQ(d.channels, 4);
  const double front = rms(channel(d, 0, 0.1, 0.4)) + rms(channel(d, 1, 0.1, 0.4));
  const double back = rms(channel(d, 2, 0.1, 0.4)) + rms(channel(d, 3, 0.1, 0.4));
  EXPECT_GT(back, 3.0 * front);
}

TEST(Sound, SameSessionSameSamples) {
  auto session = [](const std::string& name) {
    Rig rig;
    const auto wav = temp_wav(name);
    auto sound = make_sound(rig, wav);
    Signal impulse = rig.impulse();
    rig.engine(900.0);
    rig.drive(3.0, 0);
    rig.run(*sound, 0.3);
    for (int i = 0; i < 30; ++i) {  // accelerating onto gravel, sliding, a knock
      rig.engine(900.0 + 50.0 * i, 0.8);
      rig.drive(3.0 + 0.5 * i, i < 15 ? 0 : 2, i > 20 ? 0.4 : 0.05);
      impulse.set(i == 25 ? 3000.0 : 0.0);
      rig.run(*sound, 0.03);
    }
    sound->finish();
    return bytes_of(wav);
  };
  const std::string a = session("det_a"), b = session("det_b");
  ASSERT_GT(a.size(), 44u + 48000u);
  EXPECT_TRUE(a == b);
}

TEST(Sound, FileIsAsLongAsTheSessionForAnyStep) {
  Rig rig;
  rig.engine(1000.0);
  const auto wav = temp_wav("length");
  auto sound = make_sound(rig, wav);
  rig.run(*sound, 1.6, 0.016);  // 0.016 s is 768 samples; the total is exact too
  sound->finish();
  EXPECT_EQ(sound->frames_written(), 76800u);
  EXPECT_EQ(read_wav(wav).frames(), 76800u);
}

TEST(Sound, StallAndImpactAreHeard) {
  Rig rig;
  Signal impulse = rig.impulse();
  rig.engine(800.0, 0.0);
  const auto wav = temp_wav("events");
  auto sound = make_sound(rig, wav);
  rig.run(*sound, 0.3);
  rig.engine_off();  // stalls: ignition still on
  rig.run(*sound, 1.0);
  EXPECT_EQ(sound->levels().stalls, 1);
  impulse.set(4000.0);
  rig.run(*sound, 0.01);
  impulse.set(0.0);
  rig.run(*sound, 0.5);
  EXPECT_EQ(sound->levels().impacts, 1);
  sound->finish();
  const WavData d = read_wav(wav);
  const double stall_rms = rms(channel(d, -1, 0.3, 0.8));
  const double silence = peak(channel(d, -1, 1.25, 1.3));  // after the stall, before the hit
  const double impact_rms = rms(channel(d, -1, 1.3, 1.5));
  EXPECT_GT(stall_rms, 0.01);
  EXPECT_EQ(silence, 0.0);
  EXPECT_GT(impact_rms, 0.01);
}

TEST(Sound, StarterPlaysOnlyWhileCranking) {
  Rig rig;
  rig.engine_off();
  auto sound = make_sound(rig, temp_wav("starter"));
  rig.buttons.set(2 | 4);  // ignition + starter
  rig.rpm.set(200.0);
  rig.run(*sound, 0.05);
  EXPECT_EQ(sound->levels().starter, 1.0);
  rig.engine(800.0, 0.0);  // caught
  rig.run(*sound, 0.05);
  EXPECT_EQ(sound->levels().starter, 0.0);
  EXPECT_EQ(sound->levels().stalls, 0);
}

TEST(Sound, WindAndRollingRiseWithSpeed) {
  auto loudness = [](double v) {
    Rig rig;
    rig.drive(v, 0);
    const auto wav = temp_wav("speed");
    auto sound = make_sound(rig, wav);
    rig.run(*sound, 0.5);
    sound->finish();
    const WavData d = read_wav(wav);
    return rms(channel(d, -1, 0.1, 0.5));
  };
  const double slow = loudness(3.0), mid = loudness(12.0), fast = loudness(30.0);
  EXPECT_GT(mid, 1.5 * slow);
  EXPECT_GT(fast, 1.5 * mid);
}

TEST(Sound, SettingsRefuseUnknownKeysByName) {
  try {
    parse_sound_settings(parse_toml_text("layout = \"quad\"\n[gain]\nengin = 1.0\n", "sound.toml"));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("engin"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("engine"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_sound_settings(parse_toml_text("layout = \"7.1\"\n", "sound.toml")), InputError);
  const SoundSettings s = parse_sound_settings(parse_toml_text("layout = \"5.1\"\n", "sound.toml"));
  EXPECT_EQ(channel_count(s.layout), 6);
}

TEST(Sound, ShippedBankAndSettingsLoad) {
  const SoundBankDef b = load_sound_bank(CABSIM_SOUNDS_DIR);
  EXPECT_GE(b.engine_loops.size(), 3u);
  for (const auto& name : shipped_surface_names()) EXPECT_EQ(b.surfaces.count(name), 1u) << name;
  for (const auto& l : b.engine_loops) {
    const WavData w = read_wav(l.file);
    EXPECT_EQ(w.channels, 1);
    EXPECT_GT(w.frames(), 0u);
  }
  EXPECT_NO_THROW(test_settings());
}

TEST(Sound, LiveOutputWithoutASoundCardIsSilentNotAnError) {
  Rig rig;
  rig.engine(1000.0);
  std::unique_ptr<SoundComponent> sound;
  ASSERT_NO_THROW(sound = std::make_unique<SoundComponent>(rig.table, test_settings(), CABSIM_SOUNDS_DIR,
                                                           SoundOutput::live(), SoundVehicle{}, shipped_surface_names()));
  EXPECT_FALSE(sound->note().empty());
  if (!sound->active()) {
    EXPECT_NE(sound->note().find("silent"), std::string::npos) << sound->note();
  }
  EXPECT_NO_THROW(rig.run(*sound, 0.05));
  EXPECT_EQ(sound->frames_written(), 0u);
}

TEST(Sound, EverythingAtOnceDoesNotClip) {
  Rig rig;
  Signal impulse = rig.impulse();
  rig.engine(2500.0, 1.0);
  rig.torque.set(800.0);
  rig.drive(40.0, 0, 0.8, 0.5);
  const auto wav = temp_wav("full_cry");
  auto sound = make_sound(rig, wav);
  rig.run(*sound, 0.2);
  impulse.set(1e5);
  rig.run(*sound, 0.01);
  impulse.set(0.0);
  rig.run(*sound, 0.5);
  sound->finish();
  const WavData d = read_wav(wav);
  const double p = peak(channel(d, 0, 0.0, 1.0));
  std::printf("peak of the left channel at full cry: %.3f\n", p);
  EXPECT_LT(p, 32767.0 / 32768.0);
  EXPECT_GT(p, 0.2);
}

TEST(Sound, SourcesSitWhereTheVehicleDefinitionPutsThem) {
  vehicle::VehicleDef def;
  def.chassis.mass_kg = 2400.0;
  def.chassis.driver_head_m = {0.2, 0.45, 0.75};
  def.axles.resize(2);
  def.axles[0].x_m = 1.7;
  def.axles[0].track_m = 1.8;
  def.axles[1].x_m = -1.7;
  def.axles[1].track_m = 1.8;
  def.engine.idle_rpm = 750.0;
  def.engine.full_load_torque_nm = {{0.0, 1500.0, 2500.0}, {300.0, 790.0, 550.0}};
  std::vector<vehicle::WheelPlace> places(4);
  for (std::size_t i = 0; i < 4; ++i) {
    places[i].centre_m = {i < 2 ? 1.7 : -1.7, i % 2 ? -0.9 : 0.9, -0.31};
    places[i].radius_m = 0.47;
  }
  const SoundVehicle v = sound_vehicle_from(def, places);
  ASSERT_EQ(v.wheels.size(), 4u);
  EXPECT_DOUBLE_EQ(v.wheels[2][2], -0.31) << "at the hub where the vehicle places it";
  EXPECT_DOUBLE_EQ(v.wheels[0][0], 1.7);   // front left
  EXPECT_DOUBLE_EQ(v.wheels[0][1], 0.9);
  EXPECT_DOUBLE_EQ(v.wheels[1][1], -0.9);  // front right
  EXPECT_DOUBLE_EQ(v.wheels[3][0], -1.7);  // rear right
  EXPECT_GT(v.engine[0], 1.0);             // ahead of the driver
  EXPECT_LT(v.exhaust[0], -1.7);           // behind the rear axle
  EXPECT_EQ(v.head, def.chassis.driver_head_m);
  EXPECT_DOUBLE_EQ(v.full_load_torque_nm, 790.0);
  EXPECT_DOUBLE_EQ(v.idle_rpm, 750.0);
  EXPECT_NEAR(v.static_wheel_load_n, 2400.0 * 9.81 / 4.0, 1e-9);
  ASSERT_EQ(v.wheel_radius_m.size(), 4u);
  for (double r : v.wheel_radius_m) EXPECT_DOUBLE_EQ(r, 0.47);
  EXPECT_DOUBLE_EQ(v.driveline[0], -1.7);  // the rear differential
  EXPECT_DOUBLE_EQ(v.shaft_per_wheel, def.transmission.final_drive_ratio * def.transmission.hub_ratio);
}

namespace {
// The strongest spectral line in [lo_hz, hi_hz]: one Hann-windowed FFT of 16384 samples
// (2.9 Hz bins at 48 kHz), refined by a parabola through the log magnitudes around the peak.
double spectral_peak_hz(const std::vector<double>& x, int rate, double lo_hz, double hi_hz) {
  constexpr std::size_t n = 16384;
  std::vector<std::complex<double>> a(n);
  for (std::size_t i = 0; i < n && i < x.size(); ++i)
    a[i] = x[i] * (0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * static_cast<double>(i) / (n - 1)));
  fft(a);
  const double bin = static_cast<double>(rate) / n;
  std::size_t best = 0;
  for (std::size_t k = static_cast<std::size_t>(lo_hz / bin); k <= static_cast<std::size_t>(hi_hz / bin); ++k)
    if (best == 0 || std::norm(a[k]) > std::norm(a[best])) best = k;
  const double l = std::log(std::norm(a[best - 1]) + 1e-30), c = std::log(std::norm(a[best]) + 1e-30),
               r = std::log(std::norm(a[best + 1]) + 1e-30);
  const double d = l - 2.0 * c + r;
  return (static_cast<double>(best) + (d != 0.0 ? 0.5 * (l - r) / d : 0.0)) * bin;
}

struct WhineRun {
  double expected_hz, peak_hz, band_energy, band_energy_silent;
};

// Driving at `speed` with the engine pulling `torque`; the rolling and wind noise off, so the
// band holds the whine and the engine. The same run with the whine's gain at 0 is the reference.
// peak_hz: the strongest line of what the whine added; band energies of the two mixes at the
// expected frequency +-3 %.
WhineRun whine_at(double speed, double torque) {
  SoundSettings s = test_settings();
  s.gains.rolling = 0.0;
  s.gains.wind = 0.0;
  const SoundVehicle v;
  const double expected = s.whine_teeth * (speed / 0.47) * v.shaft_per_wheel / (2.0 * std::numbers::pi);
  auto render = [&](const SoundSettings& settings, const std::string& name) {
    Rig rig;
    rig.engine(1400.0, 0.5);
    rig.torque.set(torque);
    rig.drive(speed, 0);
    const auto wav = temp_wav(name);
    auto sound = make_sound(rig, wav, settings, v);
    rig.run(*sound, 0.6);
    EXPECT_NEAR(sound->levels().whine_hz, expected, 1e-9);
    sound->finish();
    return channel(read_wav(wav), -1, 0.2, 0.6);
  };
  const auto x = render(s, "whine_" + std::to_string(static_cast<int>(speed)));
  SoundSettings quiet = s;
  quiet.gains.whine = 0.0;
  const auto y = render(quiet, "nowhine_" + std::to_string(static_cast<int>(speed)));
  // The mix is linear (no limiter, no dither): the difference of the two runs is what the whine
  // added. Its strongest line, searched over more than an octave, is the mesh frequency (the
  // engine's harmonics, louder than the whine in the mix, cancel out here).
  std::vector<double> added(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) added[i] = x[i] - y[i];
  return {expected, spectral_peak_hz(added, 48000, 0.5 * expected, 1.6 * expected),
          band_energy(x, 48000, 0.97 * expected, 1.03 * expected), band_energy(y, 48000, 0.97 * expected, 1.03 * expected)};
}
}  // namespace

TEST(Sound, GearWhineIsAToneAtTheMeshFrequencyThatMovesWithSpeed) {
  const WhineRun slow = whine_at(8.0, 700.0), fast = whine_at(16.0, 700.0);
  std::printf("gear whine: %.1f Hz expected, %.1f Hz found at 8 m/s; %.1f Hz expected, %.1f Hz found at 16 m/s\n",
              slow.expected_hz, slow.peak_hz, fast.expected_hz, fast.peak_hz);
  // teeth x propshaft rev/s: 13 x (8 / 0.47 rad/s x 5.91 / 2 pi) = 208 Hz
  EXPECT_NEAR(slow.expected_hz, 208.1, 0.5);
  EXPECT_NEAR(slow.peak_hz, slow.expected_hz, 0.01 * slow.expected_hz);
  EXPECT_NEAR(fast.peak_hz, fast.expected_hz, 0.01 * fast.expected_hz);
  EXPECT_NEAR(fast.peak_hz / slow.peak_hz, 2.0, 0.03);  // twice the speed, twice the pitch
  EXPECT_GT(slow.band_energy, 10.0 * slow.band_energy_silent);
  EXPECT_GT(fast.band_energy, 10.0 * fast.band_energy_silent);
}

TEST(Sound, GearWhineGrowsWithTorque) {
  const WhineRun coasting = whine_at(12.0, 0.0), pulling = whine_at(12.0, 800.0);
  EXPECT_GT(pulling.band_energy, 5.0 * coasting.band_energy);
  EXPECT_GT(coasting.band_energy, 2.0 * coasting.band_energy_silent);  // a coasting axle still sings, softly
}
