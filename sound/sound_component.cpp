#include "sound/sound_component.hpp"

#include <AL/al.h>
#include <AL/alc.h>
#include <AL/alext.h>

#include <unistd.h>

#include <algorithm>
#include <stdexcept>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <numbers>
#include <optional>
#include <sstream>

#include "sound/sound_wav.hpp"
#include "sim/core/error.hpp"
#include "sim/core/remote_vehicles.hpp"

namespace cabsim::sound {
namespace {

double clamp01(double x) { return std::clamp(x, 0.0, 1.0); }
double smoothstep(double lo, double hi, double x) {
  const double t = clamp01((x - lo) / (hi - lo));
  return t * t * (3.0 - 2.0 * t);
}

// One input signal, resolved as the sound starts: every one is declared by the vehicle or the
// session, so a name nobody declares is an error naming it (never a silent zero).
struct Input {
  const double* slot = nullptr;
  double get() const { return *slot; }
};

Input input(const SignalTable& t, const std::string& name) { return {t.slot(t.resolve(name))}; }

// A signal that may be absent (a remote vehicle's, the own pose in a bare table): absent reads 0.
constexpr double kAbsent = 0.0;
Input optional_input(const SignalTable& t, const std::string& name) {
  const auto id = t.find(name);
  return {id ? t.slot(*id) : &kAbsent};
}

// The engine loops' equal-power crossfade at `rpm`: the two loops around it, each pitched to it.
struct LoopMix {
  std::size_t lo = 0, hi = 0;
  double x = 0.0;
  double weight(std::size_t i) const {
    if (i == lo) return lo == hi ? 1.0 : std::cos(0.5 * std::numbers::pi * x);
    if (i == hi) return std::sin(0.5 * std::numbers::pi * x);
    return 0.0;
  }
};
LoopMix loop_mix(const std::vector<EngineLoopDef>& loops, double r) {
  const std::size_t n = loops.size();
  LoopMix m;
  if (r >= loops[n - 1].rpm) {
    m.lo = m.hi = n - 1;
  } else if (r > loops[0].rpm) {
    while (m.lo + 1 < n && loops[m.lo + 1].rpm <= r) ++m.lo;
    m.hi = m.lo + 1;
    m.x = (r - loops[m.lo].rpm) / (loops[m.hi].rpm - loops[m.lo].rpm);
  }
  return m;
}
float loop_pitch(const EngineLoopDef& loop, double r) { return static_cast<float>(std::clamp(r / loop.rpm, 0.25, 3.0)); }

// A source and the last values given to it, so a step only talks to OpenAL about what changed.
struct Source {
  ALuint id = 0;
  float gain = -1.0f;
  float pitch = -1.0f;
  void set(float g, float p) {
    if (g != gain) {
      alSourcef(id, AL_GAIN, g);
      gain = g;
    }
    if (g > 0.0f && p != pitch) {  // a silent source keeps its pitch: nothing to hear
      alSourcef(id, AL_PITCH, p);
      pitch = p;
    }
  }
};

// Vehicle frame (x forward, y left, z up) to OpenAL's listener frame (x right, y up, -z ahead).
std::array<float, 3> to_al(const std::array<double, 3>& p, const std::array<double, 3>& head) {
  const double x = p[0] - head[0], y = p[1] - head[1], z = p[2] - head[2];
  return {static_cast<float>(-y), static_cast<float>(z), static_cast<float>(-x)};
}

// A world vector in the own vehicle's frame: R^T w, with R = Rz(yaw) Ry(pitch) Rx(roll).
std::array<double, 3> world_to_body(const std::array<double, 3>& w, double roll, double pitch, double yaw) {
  const double cy = std::cos(yaw), sy = std::sin(yaw), cp = std::cos(pitch), sp = std::sin(pitch);
  const double cr = std::cos(roll), sr = std::sin(roll);
  const double x1 = cy * w[0] + sy * w[1], y1 = -sy * w[0] + cy * w[1], z1 = w[2];
  const double x2 = cp * x1 - sp * z1, z2 = sp * x1 + cp * z1;
  return {x2, cr * y1 + sr * z2, -sr * y1 + cr * z2};
}

// The other cabs: OpenAL's inverse distance, clamped below the reference distance (as loud as
// the own engine within it) and beyond the far one; rolloff 1: 10 m is half, 100 m a twentieth.
constexpr std::size_t kRemoteVoices = 8;  // the nearest this many are heard
constexpr float kRemoteReferenceM = 5.0f;
constexpr float kRemoteRolloff = 1.0f;
constexpr float kRemoteFarM = 400.0f;
double remote_attenuation(double distance_m) {
  const double d = std::clamp(distance_m, double{kRemoteReferenceM}, double{kRemoteFarM});
  return kRemoteReferenceM / (kRemoteReferenceM + kRemoteRolloff * (d - kRemoteReferenceM));
}

// OpenAL Soft 1.19 reads its configuration files once, at the process's first OpenAL call;
// whoever makes that call first (a loopback or a live device) sets this.
std::atomic<bool> g_openal_started{false};

const char* alsoft_channels(SpeakerLayout layout) {
  switch (layout) {
    case SpeakerLayout::quad: return "quad";
    case SpeakerLayout::surround51: return "surround51";  // FL FR FC LFE SL SR
    case SpeakerLayout::stereo: break;
  }
  return "stereo";
}

// ALSOFT_CONF names a file that holds the user's own ALSOFT_CONF file (so its other keys stay)
// and then `[general] channels = ...` (later keys win), from prepare_live_sound() to the end of
// the process: set before other threads start (setenv beside a thread's getenv is undefined),
// and left set, because putting it back later would be a setenv while they run. The file is
// removed at exit. The system's and the user's usual files (/etc/openal/alsoft.conf,
// ~/.alsoftrc) are still read before it, so only `channels` is overridden. Rejected: writing
// ~/.alsoftrc (the user's own file, and the change would outlive the session).
class AlsoftLayoutConfig {
public:
  explicit AlsoftLayoutConfig(SpeakerLayout layout) : layout_(layout) {
    std::optional<std::string> previous;
    if (const char* old = std::getenv("ALSOFT_CONF")) previous = std::string(old);
    file_ = std::filesystem::temp_directory_path() /
            ("cabsim-alsoft-" + std::to_string(static_cast<long>(::getpid())) + ".conf");
    std::ofstream out(file_);
    if (previous) {
      std::ifstream user(*previous);
      std::ostringstream text;  // through a string: an empty file must not fail `out`
      if (user) text << user.rdbuf();
      out << text.str() << "\n";
    }
    out << "# written by cabsim for this session (calibration/sound.toml: layout)\n[general]\nchannels = "
        << alsoft_channels(layout) << "\n";
    if (!out) return;  // cannot write: OpenAL keeps its own configuration's layout
    ::setenv("ALSOFT_CONF", file_.string().c_str(), 1);
    written_ = true;
  }
  ~AlsoftLayoutConfig() {
    std::error_code ec;
    std::filesystem::remove(file_, ec);
  }
  AlsoftLayoutConfig(const AlsoftLayoutConfig&) = delete;
  AlsoftLayoutConfig& operator=(const AlsoftLayoutConfig&) = delete;
  // Whether a live device opened now plays `layout`.
  bool plays(SpeakerLayout layout) const { return written_ && layout == layout_; }

private:
  SpeakerLayout layout_;
  std::filesystem::path file_;
  bool written_ = false;
};

std::optional<AlsoftLayoutConfig>& layout_config() {
  static std::optional<AlsoftLayoutConfig> config;  // destroyed at exit: the file goes
  return config;
}

// The own vehicle's sources (a few dozen) and the other cabs' voices (each the engine loops and a
// rolling noise), with room to spare.
constexpr ALCint kMonoSources = 256;

constexpr std::uint16_t kIgnitionBit = 1u << 1;
constexpr std::uint16_t kStarterBit = 1u << 2;

}  // namespace

struct SoundComponent::Impl {
  SoundSettings settings;
  SoundVehicle vehicle;
  SoundBankDef bank;
  SoundOutput output;
  std::string note;
  bool active = false;

  ALCdevice* device = nullptr;
  ALCcontext* context = nullptr;
  ALCboolean(ALC_APIENTRY* set_thread_context)(ALCcontext*) = nullptr;
  LPALCRENDERSAMPLESSOFT render_samples = nullptr;
  LPALDEFERUPDATESSOFT defer_updates = nullptr;
  LPALPROCESSUPDATESSOFT process_updates = nullptr;
  int channels = 2;
  WavWriter writer;
  std::vector<float> block;
  std::uint64_t frames_done = 0;
  double t0 = 0.0;
  bool started = false;

  std::vector<ALuint> buffers;
  std::vector<ALuint> all_sources;
  std::vector<Source> engine, exhaust;
  Source starter, stall, wind, whine;
  std::array<Source, 2> impact;
  int next_impact = 0;
  struct Wheel {
    Source squeal;
    std::vector<Source> rolling;  // one per rolling sound of the bank
    Input omega, slip, slip_angle, fz, surface;
  };
  std::vector<Wheel> wheels;
  struct SurfaceMix {
    int rolling = -1;
    double rolling_gain = 0.0, rolling_pitch = 1.0, squeal = 0.0;
  };
  std::vector<SurfaceMix> surfaces;

  Input rpm, torque, running, throttle, buttons, speed, vx, vy, vz, paused, impulse;
  Input own_x, own_y, own_z, own_roll, own_pitch, own_yaw;

  // The other cabs (remote_vehicles.hpp), their signals found as each appears; the nearest
  // kRemoteVoices in the world each hold a voice (made as first needed, kept while it is near).
  const SignalTable* table = nullptr;
  const RemoteVehicles* remote_list = nullptr;
  struct Remote {
    Input x, y, z, yaw, pitch, speed, present, rpm, throttle;
    bool present_is_stale = false;  // no PREFIX/in_world: present while not stale
    int voice = -1;
  };
  std::vector<Remote> remotes;
  struct Voice {
    std::vector<Source> engine;  // the engine loops
    Source rolling;
    int remote = -1;
    std::array<float, 3> position{}, velocity{};
  };
  std::vector<Voice> voices;
  std::vector<ALuint> engine_buffers;
  ALuint remote_rolling_buffer = 0;
  double remote_rolling_gain = 0.0, remote_rolling_pitch = 1.0;
  std::vector<std::pair<double, std::size_t>> nearest;  // kept: no allocation per step

  bool prev_running = false;
  bool first_step = true;
  double last_impact_s = -1e9;
  float listener_gain = -1.0f;
  SoundLevels levels;

  void make_current() const {
    if (set_thread_context != nullptr) set_thread_context(context);
    else alcMakeContextCurrent(context);
  }

  ALuint load_buffer(const std::filesystem::path& file) {
    const WavData w = read_wav(file);
    if (w.channels != 1) throw InputError(file.string(), 0, 0, "a sound placed in space must be mono");
    if (w.frames() == 0) throw InputError(file.string(), 0, 0, "the sound file holds no samples");
    std::vector<std::int16_t> pcm(w.samples.size());
    for (std::size_t i = 0; i < pcm.size(); ++i)
      pcm[i] = static_cast<std::int16_t>(std::clamp(std::lrint(w.samples[i] * 32768.0f), -32768L, 32767L));
    ALuint b = 0;
    alGenBuffers(1, &b);
    alBufferData(b, AL_FORMAT_MONO16, pcm.data(), static_cast<ALsizei>(pcm.size() * 2), w.sample_rate);
    if (alGetError() != AL_NO_ERROR) throw RuntimeFailure("OpenAL refused the sound " + file.string());
    buffers.push_back(b);
    return b;
  }

  ALint buffer_frames(ALuint b) const {
    ALint bytes = 0;
    alGetBufferi(b, AL_SIZE, &bytes);
    return bytes / 2;
  }

  Source make_source(ALuint buffer, const std::array<double, 3>& where, bool loop, ALint offset = 0) {
    Source s;
    alGenSources(1, &s.id);
    if (alGetError() != AL_NO_ERROR) throw RuntimeFailure("OpenAL has no more sources");
    all_sources.push_back(s.id);
    alSourcei(s.id, AL_BUFFER, static_cast<ALint>(buffer));
    alSourcei(s.id, AL_SOURCE_RELATIVE, AL_TRUE);
    alSourcei(s.id, AL_LOOPING, loop ? AL_TRUE : AL_FALSE);
    alSourcef(s.id, AL_MAX_GAIN, 16.0f);
    alSourcef(s.id, AL_ROLLOFF_FACTOR, 0.0f);  // on the own vehicle: no distance attenuation
    const auto p = to_al(where, vehicle.head);
    alSource3f(s.id, AL_POSITION, p[0], p[1], p[2]);
    alSourcef(s.id, AL_GAIN, 0.0f);
    s.gain = 0.0f;
    if (loop && offset > 0) alSourcei(s.id, AL_SAMPLE_OFFSET, offset);
    return s;
  }

  void open(const SignalTable& table, const std::filesystem::path& sounds_dir,
            const std::vector<std::string>& surface_names) {
    bank = load_sound_bank(sounds_dir);
    channels = channel_count(settings.layout);
    if (output.kind == SoundOutput::Kind::wav_file) {
      g_openal_started = true;
      if (alcIsExtensionPresent(nullptr, "ALC_SOFT_loopback") != ALC_TRUE)
        throw RuntimeFailure("this OpenAL has no ALC_SOFT_loopback: cannot render sound to a file");
      auto open_loopback =
          reinterpret_cast<LPALCLOOPBACKOPENDEVICESOFT>(alcGetProcAddress(nullptr, "alcLoopbackOpenDeviceSOFT"));
      render_samples = reinterpret_cast<LPALCRENDERSAMPLESSOFT>(alcGetProcAddress(nullptr, "alcRenderSamplesSOFT"));
      auto supported = reinterpret_cast<LPALCISRENDERFORMATSUPPORTEDSOFT>(
          alcGetProcAddress(nullptr, "alcIsRenderFormatSupportedSOFT"));
      device = open_loopback(nullptr);
      if (device == nullptr) throw RuntimeFailure("cannot open OpenAL's loopback device");
      const ALCint channel_enum = settings.layout == SpeakerLayout::quad         ? ALC_QUAD_SOFT
                                  : settings.layout == SpeakerLayout::surround51 ? ALC_5POINT1_SOFT
                                                                                 : ALC_STEREO_SOFT;
      if (supported(device, settings.sample_rate, channel_enum, ALC_FLOAT_SOFT) != ALC_TRUE)
        throw RuntimeFailure(std::string("OpenAL cannot render ") + layout_name(settings.layout) + " float at " +
                             std::to_string(settings.sample_rate) + " Hz");
      // Float output (no dither), no HRTF and no limiter: nothing in the chain depends on the
      // user's OpenAL configuration or on a random seed.
      const ALCint attrs[] = {ALC_FREQUENCY, settings.sample_rate, ALC_FORMAT_CHANNELS_SOFT, channel_enum,
                              ALC_FORMAT_TYPE_SOFT, ALC_FLOAT_SOFT, ALC_HRTF_SOFT, ALC_FALSE,
                              ALC_OUTPUT_LIMITER_SOFT, ALC_FALSE, ALC_MONO_SOURCES, kMonoSources, ALC_STEREO_SOURCES, 4, 0};
      context = alcCreateContext(device, attrs);
      if (context == nullptr) throw RuntimeFailure("cannot create the OpenAL loopback context");
      writer = WavWriter(output.wav, settings.sample_rate, channels);
      note = "rendering " + std::string(layout_name(settings.layout)) + " to " + output.wav.string();
    } else {
      std::string layout_note = std::string("speaker layout ") + layout_name(settings.layout);
      g_openal_started = true;
      if (!layout_config() || !layout_config()->plays(settings.layout))
        layout_note = "speaker layout from OpenAL's own configuration (prepare_live_sound was not called before it was read)";
      device = alcOpenDevice(settings.device.empty() ? nullptr : settings.device.c_str());
      if (device == nullptr) {
        note = "no sound device" + (settings.device.empty() ? std::string() : " '" + settings.device + "'") +
               ": the session is silent";
        return;
      }
      const ALCint attrs[] = {ALC_MONO_SOURCES, kMonoSources, ALC_STEREO_SOURCES, 4, 0};
      context = alcCreateContext(device, attrs);
      if (context == nullptr) {
        alcCloseDevice(device);
        device = nullptr;
        note = "the sound device would not start: the session is silent";
        return;
      }
      const char* name = alcGetString(device, ALC_DEVICE_SPECIFIER);
      note = std::string("playing on ") + (name ? name : "the default device") + " (" + layout_note + ")";
    }
    if (alcIsExtensionPresent(device, "ALC_EXT_thread_local_context") == ALC_TRUE)
      set_thread_context = reinterpret_cast<ALCboolean(ALC_APIENTRY*)(ALCcontext*)>(
          alcGetProcAddress(device, "alcSetThreadContext"));
    make_current();
    if (alIsExtensionPresent("AL_SOFT_deferred_updates") == AL_TRUE) {
      defer_updates = reinterpret_cast<LPALDEFERUPDATESSOFT>(alGetProcAddress("alDeferUpdatesSOFT"));
      process_updates = reinterpret_cast<LPALPROCESSUPDATESSOFT>(alGetProcAddress("alProcessUpdatesSOFT"));
    }
    alGetError();
    // The own vehicle's sources are within a few metres and move with the listener: rolloff 0 and
    // no velocity (direction only); the other cabs' are attenuated and shifted by their motion.
    alDistanceModel(AL_INVERSE_DISTANCE_CLAMPED);
    alDopplerFactor(1.0f);
    alListenerf(AL_GAIN, 0.0f);
    listener_gain = 0.0f;

    // Buffers and sources.
    std::vector<ALuint> loops;
    for (const auto& l : bank.engine_loops) loops.push_back(load_buffer(l.file));
    engine_buffers = loops;
    for (std::size_t i = 0; i < loops.size(); ++i) {
      engine.push_back(make_source(loops[i], vehicle.engine, true));
      exhaust.push_back(make_source(loops[i], vehicle.exhaust, true, buffer_frames(loops[i]) / 2));
    }
    const ALuint starter_b = load_buffer(bank.starter), stall_b = load_buffer(bank.stall);
    const ALuint squeal_b = load_buffer(bank.squeal), wind_b = load_buffer(bank.wind);
    const ALuint impact_b = load_buffer(bank.impact);
    std::vector<ALuint> rolling_b;
    for (const auto& r : bank.rolling) rolling_b.push_back(load_buffer(r.second));
    starter = make_source(starter_b, vehicle.engine, true);
    stall = make_source(stall_b, vehicle.engine, false);
    wind = make_source(wind_b, vehicle.body, true);
    whine = make_source(load_buffer(bank.whine), vehicle.driveline, true);
    for (auto& s : impact) s = make_source(impact_b, vehicle.body, false);
    const std::size_t n_wheels = vehicle.wheels.size();
    if (vehicle.wheel_radius_m.size() != n_wheels)
      throw std::logic_error("SoundVehicle: " + std::to_string(n_wheels) + " wheels but " +
                             std::to_string(vehicle.wheel_radius_m.size()) + " tyre radii");
    for (std::size_t w = 0; w < n_wheels; ++w) {
      Wheel wh;
      const std::string base = "wheel/" + std::to_string(w) + "/";
      wh.omega = input(table, base + "omega");
      wh.slip = input(table, base + "slip");
      wh.slip_angle = input(table, base + "slip_angle");
      wh.fz = input(table, base + "fz");
      wh.surface = input(table, base + "surface");
      // Staggered start points, so that four wheels on one surface are four sounds, not one.
      const ALint squeal_len = buffer_frames(squeal_b);
      wh.squeal = make_source(squeal_b, vehicle.wheels[w], true,
                              static_cast<ALint>((static_cast<std::int64_t>(squeal_len) * static_cast<std::int64_t>(w)) /
                                                 static_cast<std::int64_t>(n_wheels)));
      for (std::size_t r = 0; r < rolling_b.size(); ++r) {
        const std::int64_t len = buffer_frames(rolling_b[r]);
        wh.rolling.push_back(make_source(rolling_b[r], vehicle.wheels[w], true,
                                         static_cast<ALint>((len * static_cast<std::int64_t>(2 * w + 1)) /
                                                            static_cast<std::int64_t>(2 * n_wheels))));
      }
      wheels.push_back(std::move(wh));
    }
    for (const auto& name : surface_names) {
      SurfaceMix m;
      if (const auto it = bank.surfaces.find(name); it != bank.surfaces.end()) {
        for (std::size_t r = 0; r < bank.rolling.size(); ++r)
          if (bank.rolling[r].first == it->second.rolling) m.rolling = static_cast<int>(r);
        m.rolling_gain = it->second.rolling_gain;
        m.rolling_pitch = it->second.rolling_pitch;
        m.squeal = it->second.squeal;
      }
      surfaces.push_back(m);
    }
    // The other cabs roll on the first surface's sound (the road's), or the bank's first.
    if (!rolling_b.empty()) {
      remote_rolling_buffer = rolling_b[0];
      remote_rolling_gain = 1.0;
      if (!surfaces.empty() && surfaces[0].rolling >= 0) {
        remote_rolling_buffer = rolling_b[static_cast<std::size_t>(surfaces[0].rolling)];
        remote_rolling_gain = surfaces[0].rolling_gain;
        remote_rolling_pitch = surfaces[0].rolling_pitch;
      }
    }
    // Every loop starts together, silent; a step only sets gains and pitches.
    std::vector<ALuint> loop_sources;
    for (const ALuint id : all_sources) {
      ALint looping = AL_FALSE;
      alGetSourcei(id, AL_LOOPING, &looping);
      if (looping == AL_TRUE) loop_sources.push_back(id);
    }
    alSourcePlayv(static_cast<ALsizei>(loop_sources.size()), loop_sources.data());
    if (alGetError() != AL_NO_ERROR) throw RuntimeFailure("OpenAL could not start the sound sources");

    rpm = input(table, "engine/rpm");
    torque = input(table, "engine/torque_nm");
    running = input(table, "engine/running");
    throttle = input(table, "input/throttle");
    buttons = input(table, "input/buttons");
    speed = input(table, "vehicle/speed");
    vx = input(table, "vehicle/vx");
    vy = input(table, "vehicle/vy");
    vz = input(table, "vehicle/vz");
    paused = input(table, "session/paused");
    impulse = input(table, "vehicle/impact_impulse_ns");
    own_x = optional_input(table, "vehicle/x");
    own_y = optional_input(table, "vehicle/y");
    own_z = optional_input(table, "vehicle/z");
    own_roll = optional_input(table, "vehicle/roll");
    own_pitch = optional_input(table, "vehicle/pitch");
    own_yaw = optional_input(table, "vehicle/yaw");
    this->table = &table;
    levels.squeal.assign(n_wheels, 0.0);
    levels.rolling.assign(n_wheels, 0.0);
    active = true;
  }

  void update(const StepContext& ctx) {
    if (!active) return;
    make_current();
    if (defer_updates != nullptr) defer_updates();
    const bool is_paused = paused.get() > 0.5;
    const bool is_running = running.get() > 0.5;
    const auto bits = static_cast<std::uint16_t>(std::lrint(std::clamp(buttons.get(), 0.0, 65535.0)));
    const bool ignition = (bits & kIgnitionBit) != 0;
    levels.paused = is_paused;
    const float want_listener = is_paused ? 0.0f : static_cast<float>(settings.master_gain);
    if (want_listener != listener_gain) {
      alListenerf(AL_GAIN, want_listener);
      listener_gain = want_listener;
    }
    if (first_step) prev_running = is_running;
    first_step = false;
    if (is_paused) {  // silent, and nothing is triggered; the engine's state is followed
      prev_running = is_running;
      if (process_updates != nullptr) process_updates();
      return;
    }
    const SoundGains& g = settings.gains;

    // Engine: the two loops around the rpm, equal-power crossfade, each pitched to the rpm.
    const double r = std::max(0.0, rpm.get());
    const double idle = vehicle.idle_rpm;
    double load = 0.0, engine_level = 0.0, exhaust_level = 0.0;
    if (is_running) {
      load = clamp01(0.6 * clamp01(throttle.get()) + 0.4 * std::max(0.0, torque.get()) / vehicle.full_load_torque_nm);
      engine_level = 0.55 + 0.45 * load;
      exhaust_level = 0.25 + 0.75 * load;
    } else if (r > 30.0) {  // cranking or running down
      const double spin = clamp01(r / idle);
      engine_level = 0.7 * spin;
      exhaust_level = 0.3 * spin;
    }
    const auto& loops = bank.engine_loops;
    const LoopMix mix = loop_mix(loops, r);
    for (std::size_t i = 0; i < loops.size(); ++i) {
      const double w = mix.weight(i);
      const float pitch = loop_pitch(loops[i], r);
      engine[i].set(static_cast<float>(g.engine * engine_level * w), pitch);
      exhaust[i].set(static_cast<float>(g.exhaust * exhaust_level * w), pitch);
    }
    levels.engine = engine_level;
    levels.exhaust = exhaust_level;

    // Starter and stall.
    const bool cranking = ignition && (bits & kStarterBit) != 0 && !is_running;
    levels.starter = cranking ? 1.0 : 0.0;
    starter.set(static_cast<float>(cranking ? g.starter : 0.0),
                static_cast<float>(0.85 + 0.3 * clamp01(r / (0.5 * idle))));
    if (prev_running && !is_running && ignition) {
      alSourcef(stall.id, AL_GAIN, static_cast<float>(g.stall));
      alSourceRewind(stall.id);
      alSourcePlay(stall.id);
      ++levels.stalls;
    }
    prev_running = is_running;

    // Tyres.
    const double v = std::fabs(speed.get());
    for (std::size_t w = 0; w < wheels.size(); ++w) {
      Wheel& wh = wheels[w];
      const int s = static_cast<int>(std::lrint(wh.surface.get()));
      const SurfaceMix m = s >= 0 && s < static_cast<int>(surfaces.size()) ? surfaces[static_cast<std::size_t>(s)]
                                                                          : SurfaceMix{};
      const double fz = wh.fz.get();
      const double contact = fz > 50.0 ? 1.0 : 0.0;
      const double load_f = std::clamp(fz / vehicle.static_wheel_load_n, 0.0, 1.5);
      const double wheel_v = std::max(v, std::fabs(wh.omega.get()) * vehicle.wheel_radius_m[w]);
      const double alpha = std::clamp(wh.slip_angle.get(), -1.3, 1.3);
      const double combined = std::hypot(wh.slip.get(), std::tan(alpha));
      const double sing = smoothstep(settings.squeal_slip_onset, settings.squeal_slip_full, combined);
      const double slide = smoothstep(0.5 * settings.squeal_min_speed_mps, 2.0 * settings.squeal_min_speed_mps + 0.5,
                                      wheel_v);
      const double squeal = m.squeal * sing * std::sqrt(load_f) * slide * contact;
      wh.squeal.set(static_cast<float>(g.squeal * squeal),
                    static_cast<float>(0.92 + 0.2 * smoothstep(settings.squeal_slip_onset, 2.0 * settings.squeal_slip_full,
                                                               combined)));
      const double vr = std::min(wheel_v / settings.rolling_full_speed_mps, 1.2);
      const double rolling = m.rolling >= 0 ? m.rolling_gain * contact * std::pow(vr, 0.8) * std::sqrt(load_f) : 0.0;
      const float rolling_pitch = static_cast<float>(m.rolling_pitch * (0.7 + 0.5 * vr));
      for (std::size_t k = 0; k < wh.rolling.size(); ++k)
        wh.rolling[k].set(static_cast<int>(k) == m.rolling ? static_cast<float>(g.rolling * rolling) : 0.0f,
                          rolling_pitch);
      levels.squeal[w] = squeal;
      levels.rolling[w] = rolling;
    }

    update_whine();

    // Wind by airspeed.
    const double air = std::sqrt(vx.get() * vx.get() + vy.get() * vy.get() + vz.get() * vz.get());
    const double a = std::min(air / settings.wind_full_speed_mps, 1.5);
    levels.wind = a * a;
    wind.set(static_cast<float>(g.wind * a * a), static_cast<float>(0.6 + 0.6 * a));

    // Impacts.
    const double j = impulse.get();
    if (j >= settings.impact_min_ns && ctx.time_s - last_impact_s >= settings.impact_retrigger_s) {
      const double k = clamp01((j - settings.impact_min_ns) / (settings.impact_full_ns - settings.impact_min_ns));
      Source& s = impact[static_cast<std::size_t>(next_impact)];
      next_impact = 1 - next_impact;
      alSourcef(s.id, AL_GAIN, static_cast<float>(g.impact * (0.2 + 0.8 * k)));
      alSourcef(s.id, AL_PITCH, static_cast<float>(1.15 - 0.3 * k));  // a harder hit is a deeper thump
      alSourceRewind(s.id);
      alSourcePlay(s.id);
      last_impact_s = ctx.time_s;
      ++levels.impacts;
    }
    update_remotes();
    if (process_updates != nullptr) process_updates();
  }

  // The remote vehicles that appeared since the last step: their signals, found once.
  void pick_up_remotes() {
    for (std::size_t i = remotes.size(); i < remote_list->size(); ++i) {
      const std::string p = (*remote_list)[i].signal_prefix + "/";
      Remote r;
      r.x = optional_input(*table, p + "x");
      r.y = optional_input(*table, p + "y");
      r.z = optional_input(*table, p + "z");
      r.yaw = optional_input(*table, p + "yaw");
      r.pitch = optional_input(*table, p + "pitch");
      r.speed = optional_input(*table, p + "speed");
      r.rpm = optional_input(*table, p + "engine_rpm");
      r.throttle = optional_input(*table, p + "throttle");
      r.present_is_stale = !table->find(p + "in_world");
      r.present = optional_input(*table, p + (r.present_is_stale ? "stale" : "in_world"));
      remotes.push_back(r);
    }
    levels.remotes.resize(remotes.size());
  }

  // A voice for a remote vehicle: the engine loops and a rolling noise, started silent.
  Voice make_voice() {
    Voice v;
    std::vector<ALuint> ids;
    for (const ALuint b : engine_buffers) v.engine.push_back(make_source(b, vehicle.head, true));
    for (const Source& s : v.engine) ids.push_back(s.id);
    if (remote_rolling_buffer != 0) {
      v.rolling = make_source(remote_rolling_buffer, vehicle.head, true);
      ids.push_back(v.rolling.id);
    }
    for (const ALuint id : ids) {
      alSourcef(id, AL_ROLLOFF_FACTOR, kRemoteRolloff);
      alSourcef(id, AL_REFERENCE_DISTANCE, kRemoteReferenceM);
      alSourcef(id, AL_MAX_DISTANCE, kRemoteFarM);
    }
    alSourcePlayv(static_cast<ALsizei>(ids.size()), ids.data());
    return v;
  }

  void silence(Voice& v) {
    for (Source& s : v.engine) s.set(0.0f, s.pitch);
    v.rolling.set(0.0f, v.rolling.pitch);
  }

  // The other cabs: the nearest kRemoteVoices in the world heard, each at its place around the
  // driver's head (its centre: engine and tyres together), with its velocity relative to ours.
  void update_remotes() {
    if (remote_list == nullptr) return;
    pick_up_remotes();
    const double roll = own_roll.get(), pitch = own_pitch.get(), yaw = own_yaw.get();
    const std::array<double, 3> own = {own_x.get(), own_y.get(), own_z.get()};
    const std::array<double, 3> own_v = {vx.get(), vy.get(), vz.get()};
    nearest.clear();
    for (std::size_t i = 0; i < remotes.size(); ++i) {
      const Remote& r = remotes[i];
      const auto d = world_to_body({r.x.get() - own[0], r.y.get() - own[1], r.z.get() - own[2]}, roll, pitch, yaw);
      const double distance = std::hypot(d[0] - vehicle.head[0], d[1] - vehicle.head[1], d[2] - vehicle.head[2]);
      levels.remotes[i] = {.distance_m = distance, .attenuation = remote_attenuation(distance)};
      const bool present = r.present_is_stale ? r.present.get() < 0.5 : r.present.get() > 0.5;
      if (present) nearest.emplace_back(distance, i);
    }
    std::sort(nearest.begin(), nearest.end());  // by distance, then by order of appearance
    if (nearest.size() > kRemoteVoices) nearest.resize(kRemoteVoices);
    for (std::size_t v = 0; v < voices.size(); ++v) {  // a voice whose vehicle went away or far
      Voice& voice = voices[v];
      if (voice.remote < 0) continue;
      const auto keep = std::find_if(nearest.begin(), nearest.end(), [&](const auto& n) {
        return n.second == static_cast<std::size_t>(voice.remote);
      });
      if (keep != nearest.end()) continue;
      silence(voice);
      remotes[static_cast<std::size_t>(voice.remote)].voice = -1;
      voice.remote = -1;
    }
    for (const auto& n : nearest) {
      Remote& r = remotes[n.second];
      if (r.voice < 0) r.voice = free_voice();
      if (r.voice < 0) continue;
      voices[static_cast<std::size_t>(r.voice)].remote = static_cast<int>(n.second);
      place_remote(r, voices[static_cast<std::size_t>(r.voice)], levels.remotes[n.second], own, own_v, roll, pitch, yaw);
    }
  }

  int free_voice() {
    for (std::size_t v = 0; v < voices.size(); ++v)
      if (voices[v].remote < 0) return static_cast<int>(v);
    try {
      voices.push_back(make_voice());
    } catch (const RuntimeFailure&) {  // OpenAL has no more sources: this one stays unheard
      return -1;
    }
    return static_cast<int>(voices.size() - 1);
  }

  void place_remote(const Remote& r, Voice& voice, SoundLevels::Remote& level, const std::array<double, 3>& own,
                    const std::array<double, 3>& own_v, double roll, double pitch, double yaw) {
    const auto d = world_to_body({r.x.get() - own[0], r.y.get() - own[1], r.z.get() - own[2]}, roll, pitch, yaw);
    const auto p = to_al(d, vehicle.head);
    if (p != voice.position) {
      for (const Source& s : voice.engine) alSource3f(s.id, AL_POSITION, p[0], p[1], p[2]);
      alSource3f(voice.rolling.id, AL_POSITION, p[0], p[1], p[2]);
      voice.position = p;
    }
    const double v = r.speed.get(), cp = std::cos(r.pitch.get());
    const std::array<double, 3> rel = {v * std::cos(r.yaw.get()) * cp - own_v[0], v * std::sin(r.yaw.get()) * cp - own_v[1],
                                       -v * std::sin(r.pitch.get()) - own_v[2]};
    const auto u = to_al(world_to_body(rel, roll, pitch, yaw), {0.0, 0.0, 0.0});
    if (u != voice.velocity) {
      for (const Source& s : voice.engine) alSource3f(s.id, AL_VELOCITY, u[0], u[1], u[2]);
      alSource3f(voice.rolling.id, AL_VELOCITY, u[0], u[1], u[2]);
      voice.velocity = u;
    }
    // Its engine as the own one runs: the loops crossfaded and pitched by its rpm, gain by throttle.
    const double rev = std::max(0.0, r.rpm.get());
    const auto& loops = bank.engine_loops;
    const double engine_level = rev > 30.0 ? (0.55 + 0.45 * clamp01(r.throttle.get())) * clamp01(rev / loops[0].rpm) : 0.0;
    const LoopMix mix = loop_mix(loops, rev);
    for (std::size_t i = 0; i < loops.size(); ++i)
      voice.engine[i].set(static_cast<float>(settings.gains.engine * engine_level * mix.weight(i)), loop_pitch(loops[i], rev));
    const double vr = std::min(std::fabs(v) / settings.rolling_full_speed_mps, 1.2);
    const double rolling = remote_rolling_gain * std::pow(vr, 0.8);
    voice.rolling.set(static_cast<float>(settings.gains.rolling * rolling),
                      static_cast<float>(remote_rolling_pitch * (0.7 + 0.5 * vr)));
    level.engine = engine_level;
    level.rolling = rolling;
    level.heard = true;
  }

  // Gear whine: the pinion meshes teeth times each propshaft revolution; the propshaft turns
  // with the mean wheel speed through the hub and final drive.
  void update_whine() {
    double omega = 0.0;
    for (const Wheel& wh : wheels) omega += std::fabs(wh.omega.get());
    if (!wheels.empty()) omega /= static_cast<double>(wheels.size());
    const double mesh_hz = settings.whine_teeth * omega * vehicle.shaft_per_wheel / (2.0 * std::numbers::pi);
    const double load = clamp01(std::fabs(torque.get()) / vehicle.full_load_torque_nm);
    const double level = (0.2 + 0.8 * load) * smoothstep(settings.whine_fade_in_hz, settings.whine_full_hz, mesh_hz);
    whine.set(static_cast<float>(settings.gains.whine * level),
              static_cast<float>(std::clamp(mesh_hz / bank.whine_base_hz, 0.01, 8.0)));
    levels.whine = level;
    levels.whine_hz = mesh_hz;
  }

  void render(const StepContext& ctx) {
    if (!active || render_samples == nullptr || !writer.is_open()) return;
    if (!started) {
      t0 = ctx.time_s - ctx.dt_s;
      started = true;
    }
    const auto target = static_cast<std::int64_t>(std::llround((ctx.time_s - t0) * settings.sample_rate));
    std::int64_t frames_left = target - static_cast<std::int64_t>(frames_done);
    make_current();
    constexpr std::int64_t kChunk = 4096;
    while (frames_left > 0) {
      const std::int64_t frames = std::min(frames_left, kChunk);
      block.resize(static_cast<std::size_t>(frames * channels));
      render_samples(device, block.data(), static_cast<ALCsizei>(frames));
      writer.append(block);
      frames_done += static_cast<std::uint64_t>(frames);
      frames_left -= frames;
    }
  }

  void close() {
    if (context != nullptr) {
      make_current();
      if (!all_sources.empty()) {
        alSourceStopv(static_cast<ALsizei>(all_sources.size()), all_sources.data());
        alDeleteSources(static_cast<ALsizei>(all_sources.size()), all_sources.data());
      }
      if (!buffers.empty()) alDeleteBuffers(static_cast<ALsizei>(buffers.size()), buffers.data());
      if (set_thread_context != nullptr) set_thread_context(nullptr);
      if (alcGetCurrentContext() == context) alcMakeContextCurrent(nullptr);
      alcDestroyContext(context);
      context = nullptr;
    }
    if (device != nullptr) {
      alcCloseDevice(device);
      device = nullptr;
    }
    active = false;
  }
};

void prepare_live_sound(SpeakerLayout layout) {
  if (g_openal_started.exchange(true)) return;  // read already: too late to change it
  layout_config().emplace(layout);
}

SoundComponent::SoundComponent(const SignalTable& signals, const SoundSettings& settings,
                               const std::filesystem::path& sounds_dir, const SoundOutput& output,
                               const SoundVehicle& vehicle, const std::vector<std::string>& surface_names,
                               const RemoteVehicles* remotes)
    : impl_(std::make_unique<Impl>()) {
  impl_->remote_list = remotes;
  impl_->settings = settings;
  impl_->vehicle = vehicle;
  impl_->output = output;
  try {
    impl_->open(signals, sounds_dir, surface_names);
  } catch (...) {
    impl_->close();
    throw;
  }
  if (!impl_->active) std::cerr << "cabsim: note: " << impl_->note << "\n";
}

SoundComponent::~SoundComponent() {
  try {
    finish();
  } catch (const std::exception& e) {
    std::cerr << "cabsim: " << e.what() << "\n";
  }
  impl_->close();
}

void SoundComponent::on_external_step(const StepContext& ctx) {
  impl_->update(ctx);
  impl_->render(ctx);
}

void SoundComponent::update(const StepContext& ctx) { impl_->update(ctx); }
void SoundComponent::render(const StepContext& ctx) { impl_->render(ctx); }
void SoundComponent::finish() {
  if (impl_->writer.is_open()) impl_->writer.close();
}
bool SoundComponent::active() const { return impl_->active; }
const std::string& SoundComponent::note() const { return impl_->note; }
int SoundComponent::channels() const { return impl_->channels; }
int SoundComponent::sample_rate() const { return impl_->settings.sample_rate; }
std::uint64_t SoundComponent::frames_written() const { return impl_->frames_done; }
const SoundLevels& SoundComponent::levels() const { return impl_->levels; }

}  // namespace cabsim::sound
