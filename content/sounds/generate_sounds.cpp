// Synthesises the shipped sound bank (content/sounds/*.wav, mono 16-bit, 48 kHz): engine loops of
// a V8 diesel at set rpm, the starter, a stall, tyre squeal, rolling noise per surface, wind and a
// collision thump. Every sound is made here from a seeded generator, so the files can be shipped
// and remade bit for bit on the same build:
//   build-sound/generate_sounds content/sounds
//
// Loops are seamless by construction: an engine loop holds a whole number of engine cycles (and
// each firing pulse that runs past the end wraps to the start), tones hold whole numbers of
// periods, and filtered noise is filtered circularly (the filter is run over the loop twice and
// the second pass kept, so its state at the end is its state at the start).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include "sound/sound_wav.hpp"

namespace {

constexpr int kRate = 48000;
constexpr double kPi = std::numbers::pi;
using Buffer = std::vector<double>;

// splitmix64: the same numbers on every platform (std:: distributions are not specified to be).
struct Rng {
  std::uint64_t s;
  explicit Rng(std::uint64_t seed) : s(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }  // [0, 1)
  double signed_unit() { return 2.0 * uniform() - 1.0; }
};

Buffer white(std::size_t n, Rng& rng) {
  Buffer b(n);
  for (auto& x : b) x = rng.signed_unit();
  return b;
}

// RBJ biquad.
struct Biquad {
  double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
  double x1 = 0, x2 = 0, y1 = 0, y2 = 0;
  static Biquad make(double b0, double b1, double b2, double a0, double a1, double a2) {
    return {b0 / a0, b1 / a0, b2 / a0, a1 / a0, a2 / a0};
  }
  static Biquad lowpass(double f, double q) {
    const double w = 2 * kPi * f / kRate, c = std::cos(w), al = std::sin(w) / (2 * q);
    return make((1 - c) / 2, 1 - c, (1 - c) / 2, 1 + al, -2 * c, 1 - al);
  }
  static Biquad highpass(double f, double q) {
    const double w = 2 * kPi * f / kRate, c = std::cos(w), al = std::sin(w) / (2 * q);
    return make((1 + c) / 2, -(1 + c), (1 + c) / 2, 1 + al, -2 * c, 1 - al);
  }
  static Biquad bandpass(double f, double q) {  // 0 dB peak gain
    const double w = 2 * kPi * f / kRate, c = std::cos(w), al = std::sin(w) / (2 * q);
    return make(al, 0, -al, 1 + al, -2 * c, 1 - al);
  }
  double operator()(double x) {
    const double y = b0 * x + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
    x2 = x1;
    x1 = x;
    y2 = y1;
    y1 = y;
    return y;
  }
};

// Filters a loop circularly: the first pass only warms the state up.
Buffer loop_filter(const Buffer& in, std::vector<Biquad> chain) {
  Buffer out(in.size());
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t i = 0; i < in.size(); ++i) {
      double x = in[i];
      for (auto& f : chain) x = f(x);
      out[i] = x;
    }
  return out;
}

// Adds `pulse` (a function of seconds since its start, zero after `length` s) at sample `at`,
// wrapping around the loop's end.
void add_wrapped(Buffer& b, std::size_t at, double length_s, const std::function<double(double)>& pulse) {
  const auto n = static_cast<std::size_t>(length_s * kRate);
  for (std::size_t k = 0; k < n; ++k) b[(at + k) % b.size()] += pulse(static_cast<double>(k) / kRate);
}

double rms(const Buffer& b) {
  double s = 0;
  for (double x : b) s += x * x;
  return std::sqrt(s / static_cast<double>(b.size()));
}

void scale_to_rms(Buffer& b, double target, double peak_limit = 0.95) {
  const double r = rms(b);
  if (r <= 0) return;
  double k = target / r;
  double peak = 0;
  for (double x : b) peak = std::max(peak, std::fabs(x));
  if (peak * k > peak_limit) k = peak_limit / peak;
  for (auto& x : b) x *= k;
}

// An engine loop at `rpm`: 1.2 s, a whole number of cycles at each of the bank's rpm.
// V8 four-stroke diesel: 4 firings per revolution... per two revolutions 8, so the firing
// frequency is rpm / 60 * 4.
Buffer engine_loop(double rpm, std::uint64_t seed) {
  const std::size_t n = 57600;
  const double firing_hz = rpm / 60.0 * 4.0;
  const double period = kRate / firing_hz;  // samples; whole for 800, 1200, 1600, 2000, 2400 rpm
  const auto firings = static_cast<std::size_t>(std::llround(static_cast<double>(n) / period));
  Rng rng(seed);
  double cylinder_gain[8];
  for (double& g : cylinder_gain) g = 1.0 + 0.06 * rng.signed_unit();
  Buffer b(n, 0.0);
  // Mechanical bed: low rumble and a faint clatter band, circular.
  const Buffer rumble = loop_filter(white(n, rng), {Biquad::lowpass(220, 0.7), Biquad::highpass(30, 0.7)});
  const Buffer clatter_bed = loop_filter(white(n, rng), {Biquad::bandpass(2400, 1.2)});
  for (std::size_t i = 0; i < n; ++i) b[i] = 0.10 * rumble[i] + 0.03 * clatter_bed[i];
  const double tau = std::min(0.0028, 0.22 * period / kRate);  // an exhaust pulse dies within its firing
  for (std::size_t k = 0; k < firings; ++k) {
    const double a = cylinder_gain[k % 8] * (1.0 + 0.02 * rng.signed_unit());
    const auto at = static_cast<std::size_t>(std::llround(static_cast<double>(k) * period));
    add_wrapped(b, at, 6 * tau, [&](double t) {
      const double env = std::exp(-t / tau);
      return a * env * (std::sin(2 * kPi * 110.0 * t) + 0.6 * std::sin(2 * kPi * 330.0 * t + 0.5));
    });
    // The diesel knock: a short bright burst at each combustion.
    Buffer burst(static_cast<std::size_t>(0.004 * kRate));
    for (auto& x : burst) x = rng.signed_unit();
    Biquad f = Biquad::bandpass(3000 + 400 * rng.signed_unit(), 2.0);
    for (std::size_t i = 0; i < burst.size(); ++i)
      b[(at + i) % n] += 0.35 * a * f(burst[i]) * std::exp(-static_cast<double>(i) / (0.0008 * kRate));
  }
  scale_to_rms(b, 0.22);
  return b;
}

// Starter: motor whine (150 Hz and its gear mesh) under the load of compressions at 225 rpm
// cranking (15 per second), 1 s loop.
Buffer starter(Rng& rng) {
  const std::size_t n = kRate;
  Buffer b(n);
  const Buffer hiss = loop_filter(white(n, rng), {Biquad::bandpass(1800, 1.0)});
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / kRate;
    const double load = 0.5 + 0.5 * std::cos(2 * kPi * 15.0 * t);  // compression strokes
    const double whine = std::sin(2 * kPi * 150.0 * t) + 0.5 * std::sin(2 * kPi * 900.0 * t - 0.2 * load) +
                         0.3 * std::sin(2 * kPi * 1350.0 * t);
    b[i] = (0.6 + 0.4 * load) * whine * 0.5 + 0.15 * hiss[i] + 0.3 * load * load * std::sin(2 * kPi * 45.0 * t);
  }
  scale_to_rms(b, 0.2);
  return b;
}

// Stall: the last few firings slowing down, then the block rocking on its mounts. One-shot.
Buffer stall(Rng& rng) {
  const std::size_t n = static_cast<std::size_t>(0.9 * kRate);
  Buffer b(n, 0.0);
  double t_fire = 0.0, rpm = 600.0;
  while (rpm > 120.0 && t_fire < 0.6) {
    const auto at = static_cast<std::size_t>(t_fire * kRate);
    const double a = rpm / 600.0 * (0.8 + 0.4 * rng.uniform());
    for (std::size_t k = 0; k < static_cast<std::size_t>(0.02 * kRate) && at + k < n; ++k) {
      const double t = static_cast<double>(k) / kRate;
      b[at + k] += a * std::exp(-t / 0.004) * std::sin(2 * kPi * 95.0 * t);
    }
    t_fire += 60.0 / rpm / 4.0;
    rpm *= 0.86;
  }
  const auto shake_at = static_cast<std::size_t>(t_fire * kRate);
  for (std::size_t k = 0; shake_at + k < n; ++k) {
    const double t = static_cast<double>(k) / kRate;
    b[shake_at + k] += 0.9 * std::exp(-t / 0.09) * std::sin(2 * kPi * 22.0 * t) +
                       0.3 * std::exp(-t / 0.03) * std::sin(2 * kPi * 61.0 * t);
  }
  const std::size_t fade = static_cast<std::size_t>(0.01 * kRate);
  for (std::size_t k = 0; k < fade; ++k) b[n - 1 - k] *= static_cast<double>(k) / static_cast<double>(fade);
  scale_to_rms(b, 0.2);
  return b;
}

// Tyre squeal: a tone near 1.4 kHz and its octave, wavering, over a band of noise. 1.5 s loop.
Buffer squeal(Rng& rng) {
  const std::size_t n = 72000;
  const Buffer band = loop_filter(white(n, rng), {Biquad::bandpass(1700, 2.5), Biquad::bandpass(1700, 2.5)});
  Buffer b(n);
  double phase = 0.0;
  const double f0 = 1400.0;  // 2100 periods in the loop; the vibrato integrates to zero over it
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / kRate;
    const double f = f0 * (1.0 + 0.025 * std::sin(2 * kPi * 6.0 * t) + 0.015 * std::sin(2 * kPi * 2.0 * t + 1.0));
    phase += 2 * kPi * f / kRate;
    const double am = 0.8 + 0.2 * std::sin(2 * kPi * 4.0 * t);
    b[i] = am * (std::sin(phase) + 0.35 * std::sin(2 * phase + 0.3)) + 1.2 * band[i];
  }
  scale_to_rms(b, 0.22);
  return b;
}

// Rolling noise, 1.5 s loops.
Buffer rolling_asphalt(Rng& rng) {
  const std::size_t n = 72000;
  const Buffer low = loop_filter(white(n, rng), {Biquad::lowpass(350, 0.7), Biquad::highpass(40, 0.7)});
  const Buffer tread = loop_filter(white(n, rng), {Biquad::bandpass(900, 1.5)});
  Buffer b(n);
  for (std::size_t i = 0; i < n; ++i) b[i] = low[i] + 0.25 * tread[i];
  scale_to_rms(b, 0.2);
  return b;
}

Buffer rolling_wet(Rng& rng) {
  Buffer b = rolling_asphalt(rng);
  const Buffer spray = loop_filter(white(b.size(), rng), {Biquad::highpass(2500, 0.7), Biquad::lowpass(7000, 0.7)});
  for (std::size_t i = 0; i < b.size(); ++i) b[i] = 0.6 * b[i] + 0.5 * spray[i];
  scale_to_rms(b, 0.2);
  return b;
}

// Crackles: many short bright bursts at random times, over a rumble.
Buffer crackles(Rng& rng, double rate_hz, double band_hz, double rumble_hz, double rumble_gain) {
  const std::size_t n = 72000;
  Buffer b = loop_filter(white(n, rng), {Biquad::lowpass(rumble_hz, 0.7), Biquad::highpass(40, 0.7)});
  for (auto& x : b) x *= rumble_gain;
  const auto count = static_cast<std::size_t>(rate_hz * static_cast<double>(n) / kRate);
  for (std::size_t c = 0; c < count; ++c) {
    const auto at = static_cast<std::size_t>(rng.uniform() * static_cast<double>(n));
    const double a = 0.3 + 0.7 * rng.uniform() * rng.uniform();
    Biquad f = Biquad::bandpass(band_hz * (0.7 + 0.6 * rng.uniform()), 3.0);
    const std::size_t len = static_cast<std::size_t>(0.006 * kRate);
    for (std::size_t k = 0; k < len; ++k)
      b[(at + k) % n] += a * f(rng.signed_unit()) * std::exp(-static_cast<double>(k) / (0.0012 * kRate)) * 3.0;
  }
  scale_to_rms(b, 0.2);
  return b;
}

Buffer rolling_grass(Rng& rng) {
  const std::size_t n = 72000;
  const Buffer swish = loop_filter(white(n, rng), {Biquad::bandpass(2200, 0.8)});
  const Buffer low = loop_filter(white(n, rng), {Biquad::lowpass(200, 0.7)});
  Buffer b(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / kRate;
    const double brush = 0.6 + 0.4 * std::sin(2 * kPi * 3.0 * t) * std::sin(2 * kPi * 4.0 * t + 0.7);
    b[i] = brush * swish[i] + 0.5 * low[i];
  }
  scale_to_rms(b, 0.2);
  return b;
}

// Mud: squelch (low lowpassed noise) and bubbles: short tones gliding down, at random times.
Buffer rolling_mud(Rng& rng) {
  const std::size_t n = 72000;
  Buffer b = loop_filter(white(n, rng), {Biquad::lowpass(300, 1.2), Biquad::highpass(50, 0.7)});
  const std::size_t blobs = 30;
  for (std::size_t c = 0; c < blobs; ++c) {
    const auto at = static_cast<std::size_t>(rng.uniform() * static_cast<double>(n));
    const double f_start = 180.0 + 120.0 * rng.uniform(), a = 0.4 + 0.6 * rng.uniform();
    const double len_s = 0.05 + 0.05 * rng.uniform();
    double phase = 0.0;
    for (std::size_t k = 0; k < static_cast<std::size_t>(len_s * kRate); ++k) {
      const double t = static_cast<double>(k) / kRate;
      phase += 2 * kPi * f_start * (1.0 - 0.5 * t / len_s) / kRate;
      b[(at + k) % n] += a * std::sin(phase) * std::sin(kPi * t / len_s);
    }
  }
  scale_to_rms(b, 0.2);
  return b;
}

// Wind: broadband noise in gusts (whole cycles in the 2 s loop) and a faint whistle.
Buffer wind(Rng& rng) {
  const std::size_t n = 96000;
  const Buffer rush = loop_filter(white(n, rng), {Biquad::highpass(150, 0.7), Biquad::lowpass(2500, 0.7)});
  Buffer b(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / kRate;
    const double gust = 0.75 + 0.15 * std::sin(2 * kPi * 0.5 * t) + 0.1 * std::sin(2 * kPi * 1.5 * t + 2.0);
    b[i] = gust * rush[i] + 0.04 * gust * std::sin(2 * kPi * 900.0 * t + 0.3 * std::sin(2 * kPi * 1.0 * t));
  }
  scale_to_rms(b, 0.2);
  return b;
}

// Impact: a deep thump gliding down and the body's clang of inharmonic partials. One-shot.
Buffer impact(Rng& rng) {
  const std::size_t n = static_cast<std::size_t>(0.7 * kRate);
  Buffer b(n);
  const double partials[] = {340, 811, 1370, 2150};
  double phase = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / kRate;
    phase += 2 * kPi * (45.0 + 40.0 * std::exp(-t / 0.05)) / kRate;
    double x = std::exp(-t / 0.12) * std::sin(phase);
    for (std::size_t p = 0; p < 4; ++p)
      x += 0.18 / static_cast<double>(p + 1) * std::exp(-t / (0.25 / static_cast<double>(p + 1))) *
           std::sin(2 * kPi * partials[p] * t);
    x += 0.6 * std::exp(-t / 0.008) * rng.signed_unit();
    b[i] = x;
  }
  const std::size_t fade = static_cast<std::size_t>(0.02 * kRate);
  for (std::size_t k = 0; k < fade; ++k) b[n - 1 - k] *= static_cast<double>(k) / static_cast<double>(fade);
  scale_to_rms(b, 0.18);
  return b;
}

// Gear whine: the mesh tone at 500 Hz with its second and third harmonics (the tooth profile's
// error repeats each tooth) and a slow beat (shaft run-out); 1 s holds whole periods of each.
// No noise: the whine is a tone; the rolling noise already carries the broadband part.
Buffer gear_whine() {
  const std::size_t n = kRate;
  Buffer b(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / kRate;
    const double beat = 1.0 + 0.15 * std::sin(2 * kPi * 6.0 * t);
    b[i] = beat * (std::sin(2 * kPi * 500.0 * t) + 0.25 * std::sin(2 * kPi * 1000.0 * t + 0.4) +
                   0.08 * std::sin(2 * kPi * 1500.0 * t + 1.1));
  }
  scale_to_rms(b, 0.2);
  return b;
}

void save(const std::filesystem::path& dir, const std::string& name, const Buffer& b) {
  std::vector<float> f(b.size());
  for (std::size_t i = 0; i < b.size(); ++i) f[i] = static_cast<float>(b[i]);
  cabsim::sound::write_wav(dir / name, kRate, 1, f);
  std::cout << name << "  " << static_cast<double>(b.size()) / kRate << " s  rms " << rms(b) << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: generate_sounds OUTPUT_DIR\n";
    return 2;
  }
  try {
    const std::filesystem::path dir = argv[1];
    std::filesystem::create_directories(dir);
    const int loop_rpm[] = {800, 1200, 1600, 2000, 2400};
    for (int rpm : loop_rpm) {
      char name[32];
      std::snprintf(name, sizeof name, "engine_%04d.wav", rpm);
      save(dir, name, engine_loop(rpm, 1000u + static_cast<std::uint64_t>(rpm)));
    }
    Rng rng(20240901u);
    save(dir, "starter.wav", starter(rng));
    save(dir, "stall.wav", stall(rng));
    save(dir, "squeal.wav", squeal(rng));
    save(dir, "rolling_asphalt.wav", rolling_asphalt(rng));
    save(dir, "rolling_wet.wav", rolling_wet(rng));
    save(dir, "rolling_gravel.wav", crackles(rng, 500.0, 2600.0, 300.0, 0.8));
    save(dir, "rolling_grass.wav", rolling_grass(rng));
    save(dir, "rolling_mud.wav", rolling_mud(rng));
    save(dir, "wind.wav", wind(rng));
    save(dir, "impact.wav", impact(rng));
    save(dir, "gear_whine.wav", gear_whine());
  } catch (const std::exception& e) {
    std::cerr << "generate_sounds: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
