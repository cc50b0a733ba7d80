#pragma once
// Helpers of the sound tests: a bare signal table driven by the test (the signals the vehicle
// and the session publish), a session of external steps rendered to a WAV file, and the
// measurements the tests assert from (RMS per channel, band energy by FFT, the fundamental by
// autocorrelation).
#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "sound/sound_component.hpp"
#include "sound/sound_wav.hpp"
#include "sim/core/signals.hpp"
#include "sim/terrain/surfaces.hpp"

namespace cabsim::sound::testing {

struct Rig {
  SignalTable table;
  Signal rpm, torque, running, throttle, buttons, speed, vx, vy, vz, paused, estop;
  struct WheelSignals {
    Signal omega, slip, slip_angle, fz, surface;
  };
  std::vector<WheelSignals> wheel;
  std::int64_t step = 0;
  double time_s = 0.0;

  explicit Rig(int wheels = 4) {
    rpm = table.add_real("engine/rpm", "rpm");
    torque = table.add_real("engine/torque_nm", "N m");
    running = table.add("engine/running", {.unit = "bool", .kind = SignalKind::boolean});
    throttle = table.add_real("input/throttle", "");
    buttons = table.add("input/buttons", {.unit = "bits", .kind = SignalKind::integer, .initial = 2});
    speed = table.add_real("vehicle/speed", "m/s");
    vx = table.add_real("vehicle/vx", "m/s");
    vy = table.add_real("vehicle/vy", "m/s");
    vz = table.add_real("vehicle/vz", "m/s");
    paused = table.add("session/paused", {.unit = "bool", .kind = SignalKind::boolean});
    estop = table.add("session/estop", {.unit = "bool", .kind = SignalKind::boolean});
    for (int i = 0; i < wheels; ++i) {
      const std::string w = "wheel/" + std::to_string(i) + "/";
      wheel.push_back({table.add_real(w + "omega", "rad/s"), table.add_real(w + "slip", ""),
                       table.add_real(w + "slip_angle", "rad"), table.add_real(w + "fz", "N"),
                       table.add(w + "surface", {.unit = "index", .kind = SignalKind::integer})});
    }
    impact = table.add("vehicle/impact_impulse_ns", {.unit = "N s", .min = 0.0});  // the vehicle's, in a session
  }

  Signal impulse() const { return impact; }
  Signal impact;

  // The engine idling-to-running at `r` rpm with this throttle.
  void engine(double r, double thr = 0.3) {
    running.set(1.0);
    rpm.set(r);
    throttle.set(thr);
    torque.set(200.0 + 400.0 * thr);
  }
  void engine_off() {
    running.set(0.0);
    rpm.set(0.0);
    throttle.set(0.0);
    torque.set(0.0);
  }
  // Rolling straight at v m/s on `surface`, every wheel loaded, with this slip.
  void drive(double v, int surface, double slip = 0.0, double slip_angle = 0.0) {
    speed.set(v);
    vx.set(v);
    for (auto& w : wheel) {
      w.omega.set(v / 0.47 * (1.0 + slip));
      w.slip.set(slip);
      w.slip_angle.set(slip_angle);
      w.fz.set(6000.0);
      w.surface.set(surface);
    }
  }

  void run(SoundComponent& c, double seconds, double dt = 0.01) {
    const auto steps = static_cast<std::int64_t>(std::llround(seconds / dt));
    for (std::int64_t i = 0; i < steps; ++i) {
      ++step;
      time_s = static_cast<double>(step) * dt;
      c.on_external_step(StepContext{step, time_s, dt});
    }
  }
};

inline SoundSettings test_settings() { return load_sound_settings(CABSIM_SOUND_SETTINGS); }

// The files a test process made, removed when it exits.
struct TempFiles {
  std::vector<std::filesystem::path> paths;
  ~TempFiles() {
    std::error_code ec;
    for (const auto& p : paths) std::filesystem::remove(p, ec);
  }
};
inline TempFiles& temp_files() {
  static TempFiles files;
  return files;
}

inline std::filesystem::path temp_wav(const std::string& name) {
  // The process id keeps builds that run these tests at the same time apart.
  auto path = std::filesystem::path(::testing::TempDir()) /
              ("cabsim_sound_" + std::to_string(static_cast<long>(::getpid())) + "_" + name + ".wav");
  temp_files().paths.push_back(path);
  return path;
}

// The surface names of the shipped table (content/surfaces.toml), in wheel/N/surface's order.
inline std::vector<std::string> shipped_surface_names() {
  return terrain::SurfaceTable::load_file(CABSIM_SOUNDS_DIR "/../surfaces.toml").names();
}

inline std::unique_ptr<SoundComponent> make_sound(Rig& rig, const std::filesystem::path& wav,
                                                  const SoundSettings& settings = test_settings(),
                                                  const SoundVehicle& vehicle = {}) {
  return std::make_unique<SoundComponent>(rig.table, settings, CABSIM_SOUNDS_DIR, SoundOutput::wav_file(wav), vehicle,
                                          shipped_surface_names());
}

// Channel `ch` of frames [from_s, to_s) of a file; ch = -1: the sum of all channels.
inline std::vector<double> channel(const WavData& w, int ch, double from_s, double to_s) {
  const auto from = static_cast<std::size_t>(std::llround(from_s * w.sample_rate));
  const auto to = std::min(w.frames(), static_cast<std::size_t>(std::llround(to_s * w.sample_rate)));
  std::vector<double> out;
  for (std::size_t f = from; f < to; ++f) {
    double x = 0.0;
    for (int c = 0; c < w.channels; ++c)
      if (ch < 0 || c == ch) x += w.samples[f * static_cast<std::size_t>(w.channels) + static_cast<std::size_t>(c)];
    out.push_back(x);
  }
  return out;
}

inline double rms(const std::vector<double>& x) {
  double s = 0.0;
  for (double v : x) s += v * v;
  return x.empty() ? 0.0 : std::sqrt(s / static_cast<double>(x.size()));
}

inline double peak(const std::vector<double>& x) {
  double p = 0.0;
  for (double v : x) p = std::max(p, std::fabs(v));
  return p;
}

inline void fft(std::vector<std::complex<double>>& a) {
  const std::size_t n = a.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const double ang = -2.0 * std::numbers::pi / static_cast<double>(len);
    const std::complex<double> wl(std::cos(ang), std::sin(ang));
    for (std::size_t i = 0; i < n; i += len) {
      std::complex<double> w(1.0);
      for (std::size_t k = 0; k < len / 2; ++k) {
        const auto u = a[i + k], v = a[i + k + len / 2] * w;
        a[i + k] = u + v;
        a[i + k + len / 2] = u - v;
        w *= wl;
      }
    }
  }
}

// Mean power in [lo_hz, hi_hz] per sample, Hann-windowed frames of 4096.
inline double band_energy(const std::vector<double>& x, int rate, double lo_hz, double hi_hz) {
  constexpr std::size_t n = 4096;
  double total = 0.0;
  int frames = 0;
  for (std::size_t at = 0; at + n <= x.size(); at += n / 2) {
    std::vector<std::complex<double>> a(n);
    for (std::size_t i = 0; i < n; ++i)
      a[i] = x[at + i] * (0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * static_cast<double>(i) / (n - 1)));
    fft(a);
    for (std::size_t k = 1; k < n / 2; ++k) {
      const double f = static_cast<double>(k) * rate / static_cast<double>(n);
      if (f >= lo_hz && f <= hi_hz) total += std::norm(a[k]);
    }
    ++frames;
  }
  return frames > 0 ? total / frames / static_cast<double>(n) : 0.0;
}

// The fundamental by normalised autocorrelation: the shortest lag whose peak comes within 10 % of
// the best one in [min_hz, max_hz] (the best alone may be a multiple of the period), refined by a
// parabola through the peak.
inline double fundamental_hz(const std::vector<double>& x, int rate, double min_hz, double max_hz) {
  const auto lag_lo = static_cast<std::size_t>(rate / max_hz);
  const auto lag_hi = static_cast<std::size_t>(rate / min_hz) + 1;
  const std::size_t n = x.size() - lag_hi - 1;
  std::vector<double> r(lag_hi + 2, 0.0);
  for (std::size_t lag = lag_lo - 1; lag <= lag_hi + 1; ++lag) {
    double xy = 0.0, xx = 0.0, yy = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      xy += x[i] * x[i + lag];
      xx += x[i] * x[i];
      yy += x[i + lag] * x[i + lag];
    }
    r[lag] = xy / std::sqrt(xx * yy + 1e-30);
  }
  double best = -1.0;
  for (std::size_t lag = lag_lo; lag <= lag_hi; ++lag) best = std::max(best, r[lag]);
  for (std::size_t lag = lag_lo; lag <= lag_hi; ++lag) {
    if (r[lag] >= 0.9 * best && r[lag] >= r[lag - 1] && r[lag] >= r[lag + 1]) {
      const double a = r[lag - 1], b = r[lag], c = r[lag + 1];
      const double d = a - 2.0 * b + c;
      const double shift = d != 0.0 ? 0.5 * (a - c) / d : 0.0;
      return rate / (static_cast<double>(lag) + shift);
    }
  }
  return 0.0;
}

}  // namespace cabsim::sound::testing
