// The MP4 writer: frames read back by an independent decoder (OpenCV's
// VideoCapture) in order and in colour, the container's colour tags and
// index position, byte-identical output for identical input, clear errors.
#include "chaostrack/render/video_encoder.hpp"

extern "C" {
#include <libavformat/avformat.h>
}

#include <opencv2/videoio.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

using namespace chaostrack;
namespace fs = std::filesystem;

namespace {

fs::path temp_file(const std::string &name) {
  const auto dir = fs::temp_directory_path() / "chaostrack_video_encoder";
  fs::create_directories(dir);
  return dir / name;
}

// Frame k of a test clip: a colour that changes with k on the left half and
// a white bar whose position encodes k on the right, so order shows.
cv::Scalar colour_of(int k) { return {20.0 + 9 * k, 200.0 - 7 * k, 60.0 + 5 * (k % 7)}; }
cv::Mat clip_frame(int k, cv::Size size) {
  cv::Mat f(size, CV_8UC3, cv::Scalar(0, 0, 0));
  f(cv::Rect(0, 0, size.width / 2, size.height)).setTo(colour_of(k));
  f(cv::Rect(size.width / 2 + (8 * k) % (size.width / 2), 0, 8, size.height))
      .setTo(cv::Scalar(255, 255, 255));
  return f;
}

std::string bytes_of(const fs::path &p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void write_clip(const fs::path &path, const render::EncoderSettings &s, int frames = 20,
                cv::Size size = {320, 240}) {
  render::VideoEncoder encoder(path, size, s);
  for (int k = 0; k < frames; ++k)
    encoder.write(clip_frame(k, size));
  encoder.finish();
}

} // namespace

TEST(VideoEncoder, FramesReadBackInOrderAndInColour) {
  for (const std::string codec : {"avc1", "mp4v"}) {
    // Debian's libavcodec has both (quickstart installs it).
    ASSERT_TRUE(render::has_encoder(codec)) << "this FFmpeg has no " << codec << " encoder";
    render::EncoderSettings s;
    s.codec = codec;
    s.crf = 0; // lossless in YUV: only the colour conversion rounds
    const auto path = temp_file("clip-" + codec + ".mp4");
    write_clip(path, s);
    cv::VideoCapture in(path.string(), cv::CAP_FFMPEG);
    ASSERT_TRUE(in.isOpened()) << codec;
    EXPECT_NEAR(in.get(cv::CAP_PROP_FPS), 30.0, 1e-6) << codec;
    cv::Mat f;
    int k = 0;
    for (; in.read(f); ++k) {
      ASSERT_EQ(f.size(), cv::Size(320, 240));
      // BGR -> BT.601 YUV 4:2:0 -> BGR loses a few levels; MPEG-4 at q 3 more.
      const cv::Scalar left = cv::mean(f(cv::Rect(8, 8, 144, 224)));
      const double tolerance = codec == "avc1" ? 3 : 6;
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(left[c], colour_of(k)[c], tolerance) << codec << " frame " << k << " ch " << c;
      // The bar of frame k, and none of frame k + 1's (they do not overlap).
      const int bar = 160 + 8 * k;
      EXPECT_GT(cv::mean(f(cv::Rect(bar + 2, 8, 4, 224)))[1], 230) << codec << " frame " << k;
      if (bar + 12 < 320) {
        EXPECT_LT(cv::mean(f(cv::Rect(bar + 10, 8, 4, 224)))[1], 25) << codec << " frame " << k;
      }
    }
    EXPECT_EQ(k, 20) << codec;
  }
}

TEST(VideoEncoder, TagsBt601AndPutsTheIndexFirst) {
  ASSERT_TRUE(render::has_encoder("avc1")) << "this FFmpeg has no H.264 encoder";
  const auto path = temp_file("tags.mp4");
  write_clip(path, {});
  AVFormatContext *format = nullptr;
  ASSERT_EQ(avformat_open_input(&format, path.string().c_str(), nullptr, nullptr), 0);
  ASSERT_GE(avformat_find_stream_info(format, nullptr), 0);
  ASSERT_EQ(format->nb_streams, 1u);
  const AVCodecParameters *p = format->streams[0]->codecpar;
  EXPECT_EQ(p->codec_id, AV_CODEC_ID_H264);
  EXPECT_EQ(p->color_space, AVCOL_SPC_SMPTE170M);
  EXPECT_EQ(p->color_range, AVCOL_RANGE_MPEG);
  EXPECT_EQ(p->format, AV_PIX_FMT_YUV420P); // what browsers play
  // 20 frames at 30/s last 2/3 s: the last frame's duration counts too.
  EXPECT_NEAR(static_cast<double>(format->duration) / AV_TIME_BASE, 20 / 30.0, 1e-3);
  avformat_close_input(&format);
  // +faststart: the index (moov) before the data (mdat), for playing while loading.
  const std::string bytes = bytes_of(path);
  ASSERT_NE(bytes.find("moov"), std::string::npos);
  ASSERT_NE(bytes.find("mdat"), std::string::npos);
  EXPECT_LT(bytes.find("moov"), bytes.find("mdat"));
}

TEST(VideoEncoder, TheSameFramesGiveTheSameBytes) {
  ASSERT_TRUE(render::has_encoder("avc1")) << "this FFmpeg has no H.264 encoder";
  render::EncoderSettings s;
  write_clip(temp_file("same-a.mp4"), s, 40);
  write_clip(temp_file("same-b.mp4"), s, 40);
  const auto a = bytes_of(temp_file("same-a.mp4")), b = bytes_of(temp_file("same-b.mp4"));
  EXPECT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "two encodes of the same frames differ";
  // A slower preset compresses these frames at least as well.
  s.preset = "veryfast";
  write_clip(temp_file("same-c.mp4"), s, 40);
  EXPECT_LE(fs::file_size(temp_file("same-c.mp4")), a.size());
  EXPECT_EQ(render::VideoEncoder(temp_file("d.mp4"), {320, 240}, s).description(),
            "libx264 preset veryfast crf 23");
}

TEST(VideoEncoder, BadInputIsAClearError) {
  EXPECT_THROW(render::has_encoder("h265"), std::invalid_argument);
  render::VideoEncoder encoder(temp_file("bad.mp4"), {320, 240}, {});
  try {
    encoder.write(cv::Mat(200, 320, CV_8UC3));
    FAIL();
  } catch (const std::runtime_error &e) {
    EXPECT_NE(std::string(e.what()).find("frame 0 is 320x200"), std::string::npos) << e.what();
  }
  try {
    encoder.write_i420(cv::Mat(240, 320, CV_8UC1));
    FAIL();
  } catch (const std::runtime_error &e) {
    EXPECT_NE(std::string(e.what()).find("expected an I420 frame of 320x240"), std::string::npos)
        << e.what();
  }
  encoder.write(clip_frame(0, {320, 240}));
  encoder.finish();
  EXPECT_THROW(encoder.write(clip_frame(1, {320, 240})), std::logic_error);
  render::EncoderSettings s;
  s.preset = "fastest"; // x264 refuses it: named, not ignored
  try {
    render::VideoEncoder refused(temp_file("refused.mp4"), {320, 240}, s);
    FAIL();
  } catch (const std::runtime_error &e) {
    EXPECT_NE(std::string(e.what()).find("avcodec_open2"), std::string::npos) << e.what();
  }
}
