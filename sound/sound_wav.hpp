#pragma once
// WAV files through libsndfile: reading the project's sound content (any PCM or float WAV, any
// channel count, as float samples) and writing a session's sound as 16-bit PCM, appended block
// by block.
//
// The writer keeps the header's sizes true at every block it writes, so a run that is killed
// half way still leaves a file that sox and the tests read up to the last block. More than two
// channels are written as WAVE_FORMAT_EXTENSIBLE with the speaker mask of the layout (quad:
// FL FR BL BR; 5.1: FL FR FC LFE SL SR, OpenAL's order).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <vector>

namespace cabsim::sound {

struct WavData {
  int sample_rate = 0;
  int channels = 0;
  std::vector<float> samples;  // interleaved, -1..1
  std::size_t frames() const { return channels > 0 ? samples.size() / static_cast<std::size_t>(channels) : 0; }
};

// Throws InputError naming the file when it is missing or not a WAV file.
WavData read_wav(const std::filesystem::path& path);

// Float samples to 16-bit PCM: clamped to -1..1, rounded to nearest (no dither, so the same
// samples always give the same bytes).
std::int16_t to_pcm16(float sample);

class WavWriter {
public:
  WavWriter();
  // Creates (truncates) the file; throws RuntimeFailure when it cannot be written.
  WavWriter(const std::filesystem::path& path, int sample_rate, int channels);
  ~WavWriter();
  WavWriter(WavWriter&& other) noexcept;
  WavWriter& operator=(WavWriter&& other) noexcept;

  bool is_open() const { return file_ != nullptr; }
  // Appends interleaved frames (samples.size() a multiple of channels). Throws RuntimeFailure
  // naming the file when the write fails (a full disk).
  void append(std::span<const float> samples);
  // Writes the final sizes and closes; further appends are refused. Throws on a write error.
  void close();
  std::uint64_t frames_written() const { return frames_; }
  const std::filesystem::path& path() const { return path_; }

private:
  struct File;  // the open libsndfile handle
  struct Close {
    void operator()(File* f) const;
  };
  std::unique_ptr<File, Close> file_;
  std::filesystem::path path_;
  int channels_ = 0;
  std::uint64_t frames_ = 0;
  std::vector<std::int16_t> scratch_;
};

// Writes a whole mono or interleaved file at once (the content generator's use).
void write_wav(const std::filesystem::path& path, int sample_rate, int channels, std::span<const float> samples);

}  // namespace cabsim::sound
