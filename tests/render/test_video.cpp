// Video export: the file decoded back with libavformat/libavcodec has one frame per export step,
// frame times that are the simulation's, and the picture the renderer drew.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <vector>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libswscale/swscale.h>
}

#include "calibration/cab.hpp"
#include "render/frame_export.hpp"
#include "render/video_writer.hpp"
#include "sim/core/error.hpp"
#include "sim/core/signals.hpp"
#include "tests/render/render_fixtures.hpp"

using namespace cabsim;
using namespace cabsim::render;
using Eigen::Vector3d;

namespace {

struct DecodedFrame {
  double time_s = 0;
  std::vector<std::uint8_t> rgb;  // top row first
};

struct Decoded {
  std::string codec;
  int width = 0, height = 0;
  double frame_rate = 0;  // the stream's average frame rate, 1/s
  std::vector<DecodedFrame> frames;
};

// Reads every frame of the file's video stream, converted back to RGB.
Decoded decode(const std::filesystem::path& file) {
  Decoded out;
  AVFormatContext* fmt = nullptr;
  if (avformat_open_input(&fmt, file.c_str(), nullptr, nullptr) < 0) throw std::runtime_error("cannot open " + file.string());
  avformat_find_stream_info(fmt, nullptr);
  const AVCodec* dec = nullptr;
  const int si = av_find_best_stream(fmt, AVMEDIA_TYPE_VIDEO, -1, -1, &dec, 0);
  if (si < 0) throw std::runtime_error("no video stream");
  AVStream* st = fmt->streams[si];
  AVCodecContext* ctx = avcodec_alloc_context3(dec);
  avcodec_parameters_to_context(ctx, st->codecpar);
  avcodec_open2(ctx, dec, nullptr);
  out.codec = dec->name;
  out.width = ctx->width;
  out.height = ctx->height;
  out.frame_rate = av_q2d(st->avg_frame_rate);
  AVPacket* pkt = av_packet_alloc();
  AVFrame* f = av_frame_alloc();
  SwsContext* sws = nullptr;
  auto drain = [&] {
    while (avcodec_receive_frame(ctx, f) == 0) {
      DecodedFrame d;
      d.time_s = static_cast<double>(f->best_effort_timestamp) * av_q2d(st->time_base);
      d.rgb.resize(static_cast<std::size_t>(f->width) * f->height * 3);
      sws = sws_getCachedContext(sws, f->width, f->height, static_cast<AVPixelFormat>(f->format), f->width, f->height,
                                 AV_PIX_FMT_RGB24, SWS_BILINEAR, nullptr, nullptr, nullptr);
      std::uint8_t* dst[1] = {d.rgb.data()};
      const int stride[1] = {f->width * 3};
      sws_scale(sws, f->data, f->linesize, 0, f->height, dst, stride);
      out.frames.push_back(std::move(d));
    }
  };
  while (av_read_frame(fmt, pkt) >= 0) {
    if (pkt->stream_index == si) {
      avcodec_send_packet(ctx, pkt);
      drain();
    }
    av_packet_unref(pkt);
  }
  avcodec_send_packet(ctx, nullptr);
  drain();
  sws_freeContext(sws);
  av_frame_free(&f);
  av_packet_free(&pkt);
  avcodec_free_context(&ctx);
  avformat_close_input(&fmt);
  return out;
}

using fixtures::flat_ground;
using fixtures::PoseSignals;

const Vector3d kEyeOffset(0.5, 0.0, 1.0);

// The mean colour of a 5x5 block centred on (column, row) of an RGB image `width` wide.
std::array<double, 3> mean_rgb(const std::vector<std::uint8_t>& rgb, int width, int column, int row) {
  std::array<double, 3> m{0, 0, 0};
  for (int r = row - 2; r <= row + 2; ++r)
    for (int c = column - 2; c <= column + 2; ++c)
      for (int k = 0; k < 3; ++k) m[k] += rgb[(static_cast<std::size_t>(r) * width + c) * 3 + k] / 25.0;
  return m;
}

}  // namespace

TEST(Video, OneFramePerPeriodAtSimulationTimesShowingTheRedBodyWhereItWasDrawn) {
  PoseSignals sig;
  const calibration::CabDef cab = calibration::load_cab(calibration::default_cab_path());
  const terrain::Heightmap ground = flat_ground();
  const auto file = std::filesystem::path(testing::TempDir()) / "cabsim_video_test.mp4";
  std::filesystem::remove(file);
  FrameExportOptions o;
  o.body.size = Vector3d(6.0, 1.8, 0.8);  // top at world z 0.9, reaching 3 m ahead of the CG
  o.body.color = {0.9f, 0.05f, 0.05f};
  o.video_file = file;
  o.video_every = 4;
  o.external_step_s = 0.01;  // a frame every 0.04 s: 25 frames per second of simulation
  const int W = 320, H = 180;
  std::vector<std::uint8_t> drawn;
  {
    FrameExportComponent exporter(sig.table, ground, cab, "", 1, W, H, kEyeOffset, o);
    // 22 steps: frames at steps 4, 8, ..., 20 (t = 0.04 .. 0.20 s); the last two steps give none.
    for (int i = 0; i < 22; ++i) exporter.on_external_step(StepContext{i, 0.01 * (i + 1), 0.01});
    EXPECT_EQ(exporter.video_frames_written(), 5);
    drawn = exporter.renderer().mosaic().rgb;
    exporter.finish_video();
  }
  const Decoded d = decode(file);
  EXPECT_EQ(d.codec, avcodec_find_encoder_by_name("libx264") ? "h264" : "mpeg4");
  EXPECT_EQ(d.width, 4 * W);
  EXPECT_EQ(d.height, H);
  EXPECT_NEAR(d.frame_rate, 25.0, 1e-6);
  ASSERT_EQ(d.frames.size(), 5u);
  for (std::size_t k = 0; k < d.frames.size(); ++k) EXPECT_NEAR(d.frames[k].time_s, 0.04 * (k + 1), 1e-6) << k;

  // The body's top seen from the eye (world (2.7, 0.3, 0.9)), in front_left (the second channel).
  const auto frusta = calibration::compute_frusta(cab);  // kept: f refers into it
  const calibration::ScreenFrustum& f = frusta[1];
  const Vector3d cab_point = Vector3d(2.7, 0.3, 0.9) - (Vector3d(0.5, 0.0, 1.5) - cab.eye);
  const Vector3d ndc = calibration::project_ndc(f, cab_point);
  const int column = W + static_cast<int>((ndc.x() + 1) / 2 * W), row = static_cast<int>((1 - ndc.y()) / 2 * H);
  ASSERT_TRUE(column > W + 2 && column < 2 * W - 3 && row > 2 && row < H - 3);
  const auto red = mean_rgb(d.frames.back().rgb, 4 * W, column, row);
  EXPECT_GT(red[0], 150);
  EXPECT_LT(red[1], 60);
  EXPECT_LT(red[2], 60);
  // Sky above in the left channel: not red, and close to what was rendered (lossy but faithful).
  const auto sky = mean_rgb(d.frames.back().rgb, 4 * W, W / 2, 10);
  const auto sky_drawn = mean_rgb(drawn, 4 * W, W / 2, 10);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(sky[k], sky_drawn[k], 8.0) << k;
  EXPECT_GT(sky[2], sky[0]);
}

TEST(Video, RefusesUnknownContainersOddSizesAndTimeGoingBack) {
  const auto dir = std::filesystem::path(testing::TempDir());
  EXPECT_THROW(VideoWriter(dir / "v.avi", 64, 64, Seconds{1, 25}), InputError);
  EXPECT_THROW(VideoWriter(dir / "v.mp4", 63, 64, Seconds{1, 25}), InputError);
  EXPECT_THROW((void)seconds_fraction(0.0100003, "step"), InputError);
  EXPECT_EQ(seconds_fraction(0.04, "step").den, 25);
  VideoWriter w(dir / "v.mkv", 64, 64, Seconds{1, 25});
  std::vector<std::uint8_t> grey(64 * 64 * 3, 128);
  w.write(grey.data(), 3);
  EXPECT_THROW(w.write(grey.data(), 3), InputError);
  w.write(grey.data(), 4);
  w.finish();
  const Decoded d = decode(dir / "v.mkv");
  ASSERT_EQ(d.frames.size(), 2u);
  EXPECT_NEAR(d.frames[1].time_s - d.frames[0].time_s, 0.04, 1e-3);  // Matroska keeps milliseconds
}
