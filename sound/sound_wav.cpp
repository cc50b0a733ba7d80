#include "sound/sound_wav.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <utility>

#include "sim/core/error.hpp"

namespace cabsim::sound {
namespace {

constexpr std::uint16_t kFormatPcm = 1;
constexpr std::uint16_t kFormatFloat = 3;
constexpr std::uint16_t kFormatExtensible = 0xFFFE;

std::uint32_t u32_at(const std::vector<unsigned char>& b, std::size_t at) {
  return static_cast<std::uint32_t>(b[at]) | static_cast<std::uint32_t>(b[at + 1]) << 8 |
         static_cast<std::uint32_t>(b[at + 2]) << 16 | static_cast<std::uint32_t>(b[at + 3]) << 24;
}
std::uint16_t u16_at(const std::vector<unsigned char>& b, std::size_t at) {
  return static_cast<std::uint16_t>(b[at] | b[at + 1] << 8);
}

void put_u16(std::vector<unsigned char>& out, std::uint16_t v) {
  out.push_back(static_cast<unsigned char>(v & 0xFF));
  out.push_back(static_cast<unsigned char>(v >> 8));
}
void put_u32(std::vector<unsigned char>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<unsigned char>((v >> (8 * i)) & 0xFF));
}
void put_tag(std::vector<unsigned char>& out, const char* tag) { out.insert(out.end(), tag, tag + 4); }

std::uint32_t speaker_mask(int channels) {
  switch (channels) {
    case 1: return 0x4;      // FC
    case 2: return 0x3;      // FL FR
    case 4: return 0x33;     // FL FR BL BR
    case 6: return 0x60F;    // FL FR FC LFE SL SR
    default: return 0;
  }
}

}  // namespace

std::int16_t to_pcm16(float sample) {
  const float c = std::clamp(sample, -1.0f, 1.0f);
  return static_cast<std::int16_t>(std::lrint(c * 32767.0f));
}

WavData read_wav(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, 0, "cannot open the sound file");
  const std::vector<unsigned char> b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto bad = [&](const std::string& what) { return InputError(path.string(), 0, 0, what); };
  if (b.size() < 12 || std::memcmp(b.data(), "RIFF", 4) != 0 || std::memcmp(b.data() + 8, "WAVE", 4) != 0)
    throw bad("not a RIFF/WAVE file");

  WavData out;
  std::uint16_t format = 0, bits = 0;
  bool have_fmt = false;
  std::size_t at = 12;
  while (at + 8 <= b.size()) {
    const std::uint32_t size = u32_at(b, at + 4);
    const std::size_t body = at + 8;
    const std::size_t available = std::min<std::size_t>(size, b.size() - body);  // a cut file: what is there
    if (std::memcmp(b.data() + at, "fmt ", 4) == 0) {
      if (available < 16) throw bad("the fmt chunk is too short");
      format = u16_at(b, body);
      out.channels = u16_at(b, body + 2);
      out.sample_rate = static_cast<int>(u32_at(b, body + 4));
      bits = u16_at(b, body + 14);
      if (format == kFormatExtensible) {
        if (available < 26) throw bad("the extensible fmt chunk is too short");
        format = u16_at(b, body + 24);  // the sub-format GUID starts with the plain format tag
      }
      have_fmt = true;
    } else if (std::memcmp(b.data() + at, "data", 4) == 0) {
      if (!have_fmt) throw bad("the data chunk comes before the fmt chunk");
      if (out.channels < 1 || out.sample_rate < 1) throw bad("no channels or no sample rate");
      if (format == kFormatPcm && bits == 16) {
        const std::size_t n = available / 2;
        out.samples.resize(n);
        for (std::size_t i = 0; i < n; ++i)
          out.samples[i] = static_cast<float>(static_cast<std::int16_t>(u16_at(b, body + 2 * i))) / 32768.0f;
      } else if (format == kFormatFloat && bits == 32) {
        const std::size_t n = available / 4;
        out.samples.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
          const std::uint32_t u = u32_at(b, body + 4 * i);
          float f;
          std::memcpy(&f, &u, 4);
          out.samples[i] = f;
        }
      } else {
        throw bad("only 16-bit PCM and 32-bit float WAV files are read (this one is format " +
                  std::to_string(format) + ", " + std::to_string(bits) + " bits)");
      }
      out.samples.resize(out.samples.size() - out.samples.size() % static_cast<std::size_t>(out.channels));
      return out;
    }
    at = body + size + (size & 1u);
  }
  throw bad("no data chunk");
}

WavWriter::WavWriter(const std::filesystem::path& path, int sample_rate, int channels)
    : path_(path), channels_(channels) {
  if (channels < 1 || channels > 8 || sample_rate < 1) throw RuntimeFailure("WavWriter: bad format");
  file_ = std::fopen(path.string().c_str(), "wb");
  if (file_ == nullptr) throw RuntimeFailure("cannot write the sound file " + path.string());
  std::vector<unsigned char> h;
  const bool extensible = channels > 2;
  const std::uint16_t block_align = static_cast<std::uint16_t>(2 * channels);
  put_tag(h, "RIFF");
  put_u32(h, 0);  // patched
  put_tag(h, "WAVE");
  put_tag(h, "fmt ");
  put_u32(h, extensible ? 40 : 16);
  put_u16(h, extensible ? kFormatExtensible : kFormatPcm);
  put_u16(h, static_cast<std::uint16_t>(channels));
  put_u32(h, static_cast<std::uint32_t>(sample_rate));
  put_u32(h, static_cast<std::uint32_t>(sample_rate) * block_align);
  put_u16(h, block_align);
  put_u16(h, 16);
  if (extensible) {
    put_u16(h, 22);
    put_u16(h, 16);  // valid bits
    put_u32(h, speaker_mask(channels));
    // KSDATAFORMAT_SUBTYPE_PCM: 00000001-0000-0010-8000-00aa00389b71
    const unsigned char guid[16] = {0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x10, 0x00,
                                    0x80, 0x00, 0x00, 0xAA, 0x00, 0x38, 0x9B, 0x71};
    h.insert(h.end(), guid, guid + 16);
  }
  put_tag(h, "data");
  data_size_offset_ = static_cast<long>(h.size());
  put_u32(h, 0);  // patched
  if (std::fwrite(h.data(), 1, h.size(), file_) != h.size()) {
    std::fclose(file_);
    file_ = nullptr;
    throw RuntimeFailure("cannot write the sound file " + path.string());
  }
}

WavWriter::~WavWriter() {
  if (file_ != nullptr) {
    patch_sizes();
    std::fclose(file_);
  }
}

WavWriter::WavWriter(WavWriter&& other) noexcept { *this = std::move(other); }

WavWriter& WavWriter::operator=(WavWriter&& other) noexcept {
  if (this != &other) {
    if (file_ != nullptr) {
      patch_sizes();
      std::fclose(file_);
    }
    file_ = std::exchange(other.file_, nullptr);
    path_ = std::move(other.path_);
    channels_ = other.channels_;
    frames_ = other.frames_;
    data_size_offset_ = other.data_size_offset_;
  }
  return *this;
}

void WavWriter::append(std::span<const float> samples) {
  if (file_ == nullptr) throw RuntimeFailure("the sound file " + path_.string() + " is closed");
  scratch_.resize(samples.size() * 2);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto v = static_cast<std::uint16_t>(to_pcm16(samples[i]));
    scratch_[2 * i] = static_cast<unsigned char>(v & 0xFF);
    scratch_[2 * i + 1] = static_cast<unsigned char>(v >> 8);
  }
  if (std::fwrite(scratch_.data(), 1, scratch_.size(), file_) != scratch_.size())
    throw RuntimeFailure("cannot write the sound file " + path_.string() + " (disk full?)");
  frames_ += samples.size() / static_cast<std::size_t>(channels_);
  patch_sizes();
}

void WavWriter::patch_sizes() {
  const std::uint64_t data_bytes = frames_ * static_cast<std::uint64_t>(channels_) * 2;
  const std::uint32_t data = static_cast<std::uint32_t>(std::min<std::uint64_t>(data_bytes, 0xFFFFFFF0u));
  const std::uint32_t riff = data + static_cast<std::uint32_t>(data_size_offset_ + 4 - 8);
  std::vector<unsigned char> v;
  put_u32(v, riff);
  put_u32(v, data);
  std::fseek(file_, 4, SEEK_SET);
  std::fwrite(v.data(), 1, 4, file_);
  std::fseek(file_, data_size_offset_, SEEK_SET);
  std::fwrite(v.data() + 4, 1, 4, file_);
  std::fseek(file_, 0, SEEK_END);
}

void WavWriter::close() {
  if (file_ == nullptr) return;
  patch_sizes();
  const bool ok = std::fflush(file_) == 0;
  std::fclose(file_);
  file_ = nullptr;
  if (!ok) throw RuntimeFailure("cannot write the sound file " + path_.string());
}

void write_wav(const std::filesystem::path& path, int sample_rate, int channels, std::span<const float> samples) {
  WavWriter w(path, sample_rate, channels);
  w.append(samples);
  w.close();
}

}  // namespace cabsim::sound
