#include "render/video_writer.hpp"

#include <cmath>
#include <numeric>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/error.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include "sim/core/error.hpp"

namespace cabsim::render {

namespace {

std::string av_error(int code) {
  char text[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, text, sizeof text);
  return text;
}

// Hardware encoders (v4l2m2m, vaapi) are listed for H.264 too but need a device; only software.
const AVCodec* pick_encoder(bool matroska) {
  if (const AVCodec* c = avcodec_find_encoder_by_name("libx264")) return c;
  const AVCodec* h264 = avcodec_find_encoder(AV_CODEC_ID_H264);
  if (h264 && !(h264->capabilities & AV_CODEC_CAP_HARDWARE)) return h264;
  return avcodec_find_encoder(matroska ? AV_CODEC_ID_FFV1 : AV_CODEC_ID_MPEG4);
}

}  // namespace

Seconds seconds_fraction(double s, const std::string& what) {
  const double us = s * 1e6;
  if (!std::isfinite(s) || s < 1e-6 || s > 3600.0 || std::abs(us - std::round(us)) > 1e-4)
    throw InputError(what + " " + std::to_string(s) + " s is not a whole number of microseconds in 1 us .. 1 h");
  const std::int64_t n = std::llround(us), g = std::gcd(n, std::int64_t{1000000});
  return Seconds{n / g, 1000000 / g};
}

struct VideoWriter::Impl {
  std::string file;
  int width = 0, height = 0;
  AVFormatContext* format = nullptr;
  AVCodecContext* codec = nullptr;
  AVStream* stream = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  SwsContext* sws = nullptr;
  std::int64_t frames = 0, last_pts = -1;
  bool header_written = false, finished = false;

  ~Impl() {
    sws_freeContext(sws);
    av_packet_free(&packet);
    av_frame_free(&frame);
    avcodec_free_context(&codec);
    if (format) {
      if (!(format->oformat->flags & AVFMT_NOFILE)) avio_closep(&format->pb);
      avformat_free_context(format);
    }
  }

  void check(int rc, const std::string& what) const {
    if (rc < 0) throw RuntimeFailure("video " + file + ": " + what + ": " + av_error(rc));
  }

  // Sends one frame (or null to flush) and writes every packet the encoder gives back.
  void encode(AVFrame* f) {
    check(avcodec_send_frame(codec, f), "encoding a frame");
    for (;;) {
      const int rc = avcodec_receive_packet(codec, packet);
      if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) return;
      check(rc, "encoding a frame");
      av_packet_rescale_ts(packet, codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      check(av_interleaved_write_frame(format, packet), "writing a packet");
    }
  }

  void open_codec(const AVCodec* encoder, Seconds period) {
    codec = avcodec_alloc_context3(encoder);
    if (!codec) throw RuntimeFailure("video " + file + ": out of memory");
    codec->width = width;
    codec->height = height;
    // One tick of the time base is one frame period: pts count frames of simulation time.
    codec->time_base = AVRational{static_cast<int>(period.num), static_cast<int>(period.den)};
    codec->framerate = AVRational{static_cast<int>(period.den), static_cast<int>(period.num)};
    codec->pix_fmt = encoder->id == AV_CODEC_ID_FFV1 ? AV_PIX_FMT_YUV444P : AV_PIX_FMT_YUV420P;
    codec->colorspace = AVCOL_SPC_SMPTE170M;  // what swscale's RGB -> YUV uses by default
    codec->color_range = AVCOL_RANGE_MPEG;
    codec->gop_size = 50;
    if (encoder->id == AV_CODEC_ID_H264) {
      av_opt_set(codec->priv_data, "preset", "veryfast", 0);
      av_opt_set(codec->priv_data, "crf", "20", 0);
    } else if (encoder->id == AV_CODEC_ID_MPEG4) {
      codec->flags |= AV_CODEC_FLAG_QSCALE;
      codec->global_quality = FF_QP2LAMBDA * 3;
    }
    if (format->oformat->flags & AVFMT_GLOBALHEADER) codec->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    check(avcodec_open2(codec, encoder, nullptr), std::string("opening the ") + encoder->name + " encoder");
  }
};

VideoWriter::VideoWriter(const std::filesystem::path& file, int width, int height, Seconds period)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.file = file.string();
  const std::string ext = file.extension().string();
  if (ext != ".mp4" && ext != ".mkv")
    throw InputError("video file " + m.file + ": unknown container '" + ext + "'; allowed .mp4 or .mkv");
  if (width < 16 || height < 16 || width % 2 || height % 2)
    throw InputError("video " + m.file + ": size " + std::to_string(width) + "x" + std::to_string(height) +
                     " must be even and at least 16 each way");
  if (period.num < 1 || period.den < 1 || period.num > INT32_MAX || period.den > INT32_MAX)
    throw InputError("video " + m.file + ": frame period out of range");
  m.width = width;
  m.height = height;
  av_log_set_level(AV_LOG_ERROR);  // the encoder's statistics would flood the session's output
  m.check(avformat_alloc_output_context2(&m.format, nullptr, ext == ".mkv" ? "matroska" : "mp4", m.file.c_str()),
          "choosing the container");
  const AVCodec* encoder = pick_encoder(ext == ".mkv");
  if (!encoder) throw RuntimeFailure("video " + m.file + ": this libavcodec has no H.264, MPEG-4 or FFV1 encoder");
  m.open_codec(encoder, period);
  m.stream = avformat_new_stream(m.format, nullptr);
  if (!m.stream) throw RuntimeFailure("video " + m.file + ": cannot add a stream");
  m.stream->time_base = m.codec->time_base;
  m.stream->avg_frame_rate = m.codec->framerate;
  m.stream->r_frame_rate = m.codec->framerate;
  m.check(avcodec_parameters_from_context(m.stream->codecpar, m.codec), "copying the codec parameters");
  if (!(m.format->oformat->flags & AVFMT_NOFILE)) m.check(avio_open(&m.format->pb, m.file.c_str(), AVIO_FLAG_WRITE), "opening the file");
  m.check(avformat_write_header(m.format, nullptr), "writing the header");
  m.header_written = true;

  m.frame = av_frame_alloc();
  m.packet = av_packet_alloc();
  if (!m.frame || !m.packet) throw RuntimeFailure("video " + m.file + ": out of memory");
  m.frame->format = m.codec->pix_fmt;
  m.frame->width = width;
  m.frame->height = height;
  m.check(av_frame_get_buffer(m.frame, 0), "allocating a frame");
  m.sws = sws_getContext(width, height, AV_PIX_FMT_RGB24, width, height, m.codec->pix_fmt, SWS_BILINEAR, nullptr,
                         nullptr, nullptr);
  if (!m.sws) throw RuntimeFailure("video " + m.file + ": no RGB to YUV converter");
}

VideoWriter::~VideoWriter() {
  try {
    finish();
  } catch (const std::exception&) {
    // A destructor must not throw; finish() reports the same error to a caller who asks.
  }
}

void VideoWriter::write(const std::uint8_t* rgb, std::int64_t pts) {
  Impl& m = *impl_;
  if (m.finished) throw InputError("video " + m.file + ": frame written after the file was finished");
  if (pts <= m.last_pts)
    throw InputError("video " + m.file + ": frame time " + std::to_string(pts) + " is not after the last (" +
                     std::to_string(m.last_pts) + ")");
  m.check(av_frame_make_writable(m.frame), "reusing a frame");
  const std::uint8_t* src[1] = {rgb};
  const int stride[1] = {m.width * 3};
  sws_scale(m.sws, src, stride, 0, m.height, m.frame->data, m.frame->linesize);
  m.frame->pts = pts;
  m.encode(m.frame);
  m.last_pts = pts;
  ++m.frames;
}

void VideoWriter::finish() {
  Impl& m = *impl_;
  if (m.finished || !m.header_written) return;
  m.finished = true;
  m.encode(nullptr);
  m.check(av_write_trailer(m.format), "writing the trailer");
}

std::int64_t VideoWriter::frames_written() const { return impl_->frames; }
std::string VideoWriter::codec_name() const { return impl_->codec ? impl_->codec->codec->name : ""; }

}  // namespace cabsim::render
