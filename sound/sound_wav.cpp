#include "sound/sound_wav.hpp"

#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "sim/core/error.hpp"

namespace cabsim::sound {

struct WavWriter::File {
  SNDFILE* handle = nullptr;
};

void WavWriter::Close::operator()(File* f) const {
  if (f->handle) sf_close(f->handle);
  delete f;
}

namespace {
// The speaker positions of a layout's channels, in OpenAL's order (the WAVE_FORMAT_EXTENSIBLE
// mask libsndfile writes from them).
std::vector<int> channel_map(int channels) {
  switch (channels) {
    case 4: return {SF_CHANNEL_MAP_LEFT, SF_CHANNEL_MAP_RIGHT, SF_CHANNEL_MAP_REAR_LEFT, SF_CHANNEL_MAP_REAR_RIGHT};
    case 6:
      return {SF_CHANNEL_MAP_LEFT, SF_CHANNEL_MAP_RIGHT, SF_CHANNEL_MAP_CENTER, SF_CHANNEL_MAP_LFE,
              SF_CHANNEL_MAP_SIDE_LEFT, SF_CHANNEL_MAP_SIDE_RIGHT};
    default: return {};
  }
}
}  // namespace

std::int16_t to_pcm16(float sample) {
  const float c = std::clamp(sample, -1.0f, 1.0f);
  return static_cast<std::int16_t>(std::lrint(c * 32767.0f));
}

WavData read_wav(const std::filesystem::path& path) {
  SF_INFO info{};
  SNDFILE* file = sf_open(path.c_str(), SFM_READ, &info);
  if (file == nullptr) throw InputError(path.string(), 0, 0, std::string("cannot read the sound file: ") + sf_strerror(nullptr));
  if ((info.format & SF_FORMAT_TYPEMASK) != SF_FORMAT_WAV && (info.format & SF_FORMAT_TYPEMASK) != SF_FORMAT_WAVEX) {
    sf_close(file);
    throw InputError(path.string(), 0, 0, "not a RIFF/WAVE file");
  }
  WavData out;
  out.sample_rate = info.samplerate;
  out.channels = info.channels;
  out.samples.resize(static_cast<std::size_t>(info.frames) * static_cast<std::size_t>(info.channels));
  // 16-bit PCM reads as sample / 32768 (libsndfile's normalisation), float as it is.
  const sf_count_t read = sf_readf_float(file, out.samples.data(), info.frames);
  sf_close(file);
  out.samples.resize(static_cast<std::size_t>(read) * static_cast<std::size_t>(info.channels));  // a cut file: what is there
  return out;
}

WavWriter::WavWriter() = default;

WavWriter::WavWriter(const std::filesystem::path& path, int sample_rate, int channels)
    : path_(path), channels_(channels) {
  if (channels < 1 || channels > 8 || sample_rate < 1) throw RuntimeFailure("WavWriter: bad format");
  SF_INFO info{};
  info.samplerate = sample_rate;
  info.channels = channels;
  info.format = (channels > 2 ? SF_FORMAT_WAVEX : SF_FORMAT_WAV) | SF_FORMAT_PCM_16;
  SNDFILE* handle = sf_open(path.c_str(), SFM_WRITE, &info);
  if (handle == nullptr) throw RuntimeFailure(path.string() + ": cannot write the sound file: " + sf_strerror(nullptr));
  file_.reset(new File{handle});
  std::vector<int> map = channel_map(channels);
  if (!map.empty()) sf_command(handle, SFC_SET_CHANNEL_MAP_INFO, map.data(), static_cast<int>(map.size() * sizeof(int)));
  // The sizes in the header rewritten after every block: a killed run leaves a readable file.
  sf_command(handle, SFC_SET_UPDATE_HEADER_AUTO, nullptr, SF_TRUE);
}

WavWriter::~WavWriter() = default;
WavWriter::WavWriter(WavWriter&& other) noexcept = default;
WavWriter& WavWriter::operator=(WavWriter&& other) noexcept = default;

// The samples are rounded here (to_pcm16), not by libsndfile, so the bytes do not depend on its
// float conversion.
void WavWriter::append(std::span<const float> samples) {
  if (!file_) throw RuntimeFailure("the sound file " + path_.string() + " is closed");
  scratch_.resize(samples.size());
  std::transform(samples.begin(), samples.end(), scratch_.begin(), to_pcm16);
  const auto frames = static_cast<sf_count_t>(samples.size() / static_cast<std::size_t>(channels_));
  if (sf_writef_short(file_->handle, scratch_.data(), frames) != frames)
    throw RuntimeFailure(path_.string() + ": cannot write the sound file: " + sf_strerror(file_->handle));
  frames_ += static_cast<std::uint64_t>(frames);
}

void WavWriter::close() {
  if (!file_) return;
  SNDFILE* handle = std::exchange(file_->handle, nullptr);
  file_.reset();
  if (sf_close(handle) != 0) throw RuntimeFailure(path_.string() + ": cannot write the sound file");
}

void write_wav(const std::filesystem::path& path, int sample_rate, int channels, std::span<const float> samples) {
  WavWriter w(path, sample_rate, channels);
  w.append(samples);
  w.close();
}

}  // namespace cabsim::sound
