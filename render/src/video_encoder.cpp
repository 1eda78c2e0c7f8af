#include "chaostrack/render/video_encoder.hpp"

#include <opencv2/imgproc.hpp>

#include <fmt/format.h>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/error.h>
#include <libavutil/log.h>
#include <libavutil/opt.h>
}

#include <cstring>
#include <stdexcept>

namespace chaostrack::render {
namespace {

std::string av_message(int code) {
  char text[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, text, sizeof text);
  return text;
}

// Throws naming the call when an FFmpeg function returned an error.
int check(int code, const char *call) {
  if (code < 0)
    throw std::runtime_error(fmt::format("video: {} failed: {}", call, av_message(code)));
  return code;
}

const AVCodec *encoder_for(const std::string &codec) {
  if (codec == "avc1")
    return avcodec_find_encoder_by_name("libx264");
  if (codec == "mp4v")
    return avcodec_find_encoder(AV_CODEC_ID_MPEG4);
  throw std::invalid_argument(fmt::format("video codec must be avc1 or mp4v, got '{}'", codec));
}

} // namespace

bool has_encoder(const std::string &codec) { return encoder_for(codec) != nullptr; }

struct VideoEncoder::State {
  AVFormatContext *format = nullptr;
  AVCodecContext *codec = nullptr;
  AVStream *stream = nullptr;
  AVFrame *frame = nullptr;
  AVPacket *packet = nullptr;
  cv::Mat i420; // the converted frame: Y, then U, then V, contiguous
  cv::Size size;
  std::int64_t next_pts = 0;
  bool header_written = false, finished = false;
  std::string description;

  ~State() {
    av_packet_free(&packet);
    av_frame_free(&frame);
    avcodec_free_context(&codec);
    if (format) {
      if (format->pb)
        avio_closep(&format->pb);
      avformat_free_context(format);
    }
  }

  // Sends `f` (nullptr: flush) and writes every packet the encoder returns.
  void encode(AVFrame *f) {
    check(avcodec_send_frame(codec, f), "avcodec_send_frame");
    for (;;) {
      const int got = avcodec_receive_packet(codec, packet);
      if (got == AVERROR(EAGAIN) || got == AVERROR_EOF)
        return;
      check(got, "avcodec_receive_packet");
      av_packet_rescale_ts(packet, codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      check(av_interleaved_write_frame(format, packet), "av_interleaved_write_frame");
    }
  }
};

VideoEncoder::VideoEncoder(const std::filesystem::path &path, cv::Size size,
                           const EncoderSettings &s)
    : state_(std::make_unique<State>()) {
  auto &st = *state_;
  st.size = size;
  av_log_set_level(AV_LOG_QUIET); // failures reach the user as our exceptions
  const AVCodec *codec = encoder_for(s.codec);
  if (!codec)
    throw std::runtime_error(fmt::format("video: this FFmpeg has no {} encoder",
                                         s.codec == "avc1" ? "H.264 (libx264)" : "MPEG-4 Part 2"));
  const std::string file = path.string();
  check(avformat_alloc_output_context2(&st.format, nullptr, "mp4", file.c_str()),
        "avformat_alloc_output_context2");
  st.stream = avformat_new_stream(st.format, nullptr);
  st.codec = avcodec_alloc_context3(codec);
  st.frame = av_frame_alloc();
  st.packet = av_packet_alloc();
  if (!st.stream || !st.codec || !st.frame || !st.packet)
    throw std::runtime_error("video: out of memory setting up the encoder");

  AVCodecContext &c = *st.codec;
  c.width = size.width;
  c.height = size.height;
  c.pix_fmt = AV_PIX_FMT_YUV420P;
  c.framerate = av_d2q(s.fps, 100000);
  c.time_base = av_inv_q(c.framerate);
  c.thread_count = 0; // as many as the encoder finds useful
  // cv::COLOR_BGR2YUV_I420 is BT.601 at limited range: say so, so that
  // players do not assume BT.709 for HD sizes and shift the colours.
  c.colorspace = AVCOL_SPC_SMPTE170M;
  c.color_primaries = AVCOL_PRI_SMPTE170M;
  c.color_trc = AVCOL_TRC_SMPTE170M;
  c.color_range = AVCOL_RANGE_MPEG;
  if (st.format->oformat->flags & AVFMT_GLOBALHEADER)
    c.flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  AVDictionary *options = nullptr;
  if (s.codec == "avc1") {
    av_dict_set(&options, "preset", s.preset.c_str(), 0);
    av_dict_set(&options, "crf", std::to_string(s.crf).c_str(), 0);
    st.description = fmt::format("libx264 preset {} crf {}", s.preset, s.crf);
  } else {
    c.flags |= AV_CODEC_FLAG_QSCALE; // constant quality, as crf for x264
    c.global_quality = FF_QP2LAMBDA * 3;
    st.description = "mpeg4 qscale 3";
  }
  const int opened = avcodec_open2(&c, codec, &options);
  const bool unused = av_dict_count(options) > 0;
  av_dict_free(&options);
  check(opened, "avcodec_open2");
  if (unused)
    throw std::runtime_error(
        fmt::format("video: the encoder refused its settings ({})", st.description));
  check(avcodec_parameters_from_context(st.stream->codecpar, &c),
        "avcodec_parameters_from_context");
  st.stream->time_base = c.time_base;
  st.stream->avg_frame_rate = c.framerate; // else readers guess it from the length
  if (const int opened_file = avio_open(&st.format->pb, file.c_str(), AVIO_FLAG_WRITE);
      opened_file < 0)
    throw std::runtime_error(
        fmt::format("video: cannot open '{}' for writing: {}", file, av_message(opened_file)));
  AVDictionary *muxer = nullptr;
  av_dict_set(&muxer, "movflags", "+faststart", 0);
  const int header = avformat_write_header(st.format, &muxer);
  av_dict_free(&muxer);
  check(header, "avformat_write_header");
  st.header_written = true;

  st.frame->format = c.pix_fmt;
  st.frame->width = c.width;
  st.frame->height = c.height;
  check(av_frame_get_buffer(st.frame, 0), "av_frame_get_buffer");
}

VideoEncoder::~VideoEncoder() = default;

void VideoEncoder::write(const cv::Mat &bgr) {
  auto &st = *state_;
  if (bgr.size() != st.size || bgr.type() != CV_8UC3)
    throw std::runtime_error(fmt::format("video: frame {} is {}x{} type {}, expected {}x{} CV_8UC3",
                                         st.next_pts, bgr.cols, bgr.rows, bgr.type(), st.size.width,
                                         st.size.height));
  cv::cvtColor(bgr, st.i420, cv::COLOR_BGR2YUV_I420);
  write_i420(st.i420);
}

void VideoEncoder::write_i420(const cv::Mat &i420) {
  auto &st = *state_;
  if (st.finished)
    throw std::logic_error("video: write after finish");
  const int w = st.size.width, h = st.size.height;
  if (i420.cols != w || i420.rows != h * 3 / 2 || i420.type() != CV_8UC1 || !i420.isContinuous())
    throw std::runtime_error(
        fmt::format("video: frame {} is {}x{} type {}, expected an I420 frame of {}x{}",
                    st.next_pts, i420.cols, i420.rows, i420.type(), w, h));
  // The encoder may still hold the previous frame's buffer.
  check(av_frame_make_writable(st.frame), "av_frame_make_writable");
  const uchar *plane = i420.data;
  for (int p = 0; p < 3; ++p) {
    const int pw = p == 0 ? w : w / 2, ph = p == 0 ? h : h / 2;
    for (int row = 0; row < ph; ++row)
      std::memcpy(st.frame->data[p] + static_cast<std::ptrdiff_t>(row) * st.frame->linesize[p],
                  plane + static_cast<std::ptrdiff_t>(row) * pw, static_cast<std::size_t>(pw));
    plane += static_cast<std::ptrdiff_t>(pw) * ph;
  }
  st.frame->pts = st.next_pts++;
  st.encode(st.frame);
}

void VideoEncoder::finish() {
  auto &st = *state_;
  if (st.finished)
    return;
  st.finished = true;
  st.encode(nullptr);
  check(av_write_trailer(st.format), "av_write_trailer");
  check(avio_closep(&st.format->pb), "avio_closep");
}

const std::string &VideoEncoder::description() const { return state_->description; }

} // namespace chaostrack::render
