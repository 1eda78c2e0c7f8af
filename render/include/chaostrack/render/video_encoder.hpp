#pragma once
// An MP4 writer over FFmpeg's libavcodec and libavformat. OpenCV 4.6's
// VideoWriter cannot set the H.264 encoder's preset: through it libx264 ran
// at 42 frames/s at 1280x720 on two cores, a third of what the video needs.
// Here the preset, the quality (CRF) and the colour tags are ours to set.
#include <opencv2/core.hpp>

#include <filesystem>
#include <memory>
#include <string>

namespace chaostrack::render {

struct EncoderSettings {
  std::string codec = "avc1";       // avc1 (H.264, libx264) | mp4v (MPEG-4 Part 2)
  std::string preset = "ultrafast"; // x264's speed preset; avc1 only
  int crf = 23;                     // x264's constant rate factor; avc1 only
  double fps = 30.0;
};

// True where this FFmpeg has the encoder for `codec` (avc1 or mp4v).
bool has_encoder(const std::string &codec);

// Writes BGR frames of one size to `path` (MP4, its index at the front so that
// a browser plays it while loading). Every failure throws std::runtime_error
// naming the FFmpeg call and its message; the destructor frees all without
// throwing, leaving a partial file for the caller to remove.
class VideoEncoder {
public:
  VideoEncoder(const std::filesystem::path &path, cv::Size size, const EncoderSettings &settings);
  ~VideoEncoder();
  VideoEncoder(const VideoEncoder &) = delete;
  VideoEncoder &operator=(const VideoEncoder &) = delete;

  void write(const cv::Mat &bgr); // CV_8UC3 of the size given
  // A frame already converted by cv::cvtColor(bgr, i420, cv::COLOR_BGR2YUV_I420)
  // (CV_8UC1, height * 3 / 2 rows), so that the conversion can run elsewhere.
  void write_i420(const cv::Mat &i420);
  void finish(); // flushes the encoder and writes the index
  // The encoder and the settings in force, e.g. "libx264 preset ultrafast crf 23".
  const std::string &description() const;

private:
  struct State;
  std::unique_ptr<State> state_;
};

} // namespace chaostrack::render
