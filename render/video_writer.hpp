#pragma once
// Video files from rendered frames, encoded with the system's libav (FFmpeg) libraries.
//
// The codec: H.264 (libx264) when this libavcodec has it, else MPEG-4 part 2 in .mp4 or FFV1
// (lossless) in .mkv. Frames carry their presentation time as a whole number of frame periods;
// the caller derives it from simulation time, so the video plays at the simulation's time scale
// however slowly the frames were rendered. No libav types in this header.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

namespace cabsim::render {

// A positive duration as an exact fraction of seconds.
struct Seconds {
  std::int64_t num = 1, den = 25;
  double value() const { return static_cast<double>(num) / static_cast<double>(den); }
};
// The exact fraction for a duration that is a whole number of microseconds (the clock's ticks
// are); throws InputError for other values or ones out of 1 us .. 1 h.
Seconds seconds_fraction(double s, const std::string& what);

class VideoWriter {
public:
  // `file` ends in .mp4 or .mkv; width and height even (4:2:0 chroma). Throws InputError for a bad
  // name or size, RuntimeFailure when no encoder opens or the file cannot be written.
  VideoWriter(const std::filesystem::path& file, int width, int height, Seconds frame_period);
  ~VideoWriter();  // finishes the file (errors are swallowed here: call finish() to see them)
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // One frame, RGB rows top first, width*height*3 bytes, shown from pts * frame_period seconds.
  // pts must increase; a frame whose pts is not above the last one's is refused (InputError).
  void write(const std::uint8_t* rgb, std::int64_t pts);
  // Flushes the encoder and writes the trailer; later writes are refused. Idempotent.
  void finish();

  std::int64_t frames_written() const;
  std::string codec_name() const;  // "libx264", "mpeg4" or "ffv1"

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cabsim::render
