#include "chaostrack/render/plot.hpp"
#include "chaostrack/render/run_render.hpp"
#include "chaostrack/render/video_frames.hpp"
#include "series.hpp"

#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <future>
#include <string>
#include <system_error>
#include <unistd.h>
#include <vector>

namespace chaostrack::render {
namespace {

using scenarios::RunResult;

// Removes the partial file unless released.
struct PartialFile {
  std::filesystem::path path;
  bool keep = false;
  ~PartialFile() {
    if (!keep) {
      std::error_code ignored;
      std::filesystem::remove(path, ignored);
    }
  }
};

} // namespace

void VideoOptions::validate() const {
  if (width < 320 || height < 240 || width > 7680 || height > 4320 || width % 2 || height % 2)
    throw std::invalid_argument(fmt::format(
        "video size {}x{} must be even and between 320x240 and 7680x4320", width, height));
  if (!(fps > 0 && fps <= 240))
    throw std::invalid_argument(fmt::format("video fps must be in (0, 240], got {}", fps));
  if (codec != "auto" && codec != "avc1" && codec != "mp4v")
    throw std::invalid_argument(
        fmt::format("video codec must be auto, avc1 or mp4v, got '{}'", codec));
}

VideoReport write_run_video(const RunResult &r, const std::filesystem::path &path,
                            const VideoOptions &o) {
  o.validate();
  const auto &s = r.series;
  if (s.size() < 2)
    throw std::runtime_error("video: the run has fewer than 2 samples");
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  const cv::Size size(o.width, o.height);
  PartialFile partial{path.parent_path() /
                      fmt::format("{}.partial-{}.mp4", path.stem().string(), ::getpid())};
  cv::VideoWriter writer;
  std::string codec;
  std::vector<std::string> codecs = {"avc1", "mp4v"};
  if (o.codec != "auto")
    codecs = {o.codec};
  for (const auto &c : codecs) {
    writer.open(partial.path.string(), cv::CAP_FFMPEG,
                cv::VideoWriter::fourcc(c[0], c[1], c[2], c[3]), o.fps, size, true);
    if (writer.isOpened()) {
      codec = c;
      break;
    }
  }
  if (!writer.isOpened())
    throw std::runtime_error(
        fmt::format("video: cannot open '{}' for writing with {} (FFmpeg backend)",
                    partial.path.string(), o.codec == "auto" ? "avc1 or mp4v" : o.codec));

  VideoFrames frames_of(r, size);
  const auto render = [&](std::size_t k, cv::Mat &frame) { frames_of.draw(k, frame); };
  cv::Mat buffers[2] = {cv::Mat(size, CV_8UC3), cv::Mat(size, CV_8UC3)};
  render(0, buffers[0]);
  int frames = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    std::future<void> next;
    if (k + 1 < s.size()) // draw the next frame while this one is encoded
      next = std::async(std::launch::async, render, k + 1, std::ref(buffers[(k + 1) % 2]));
    const cv::Mat &frame = buffers[k % 2];
    // OpenCV drops frames of the wrong size or type without a word: check.
    if (frame.size() != size || frame.type() != CV_8UC3) {
      if (next.valid())
        next.wait();
      throw std::runtime_error(
          fmt::format("video: frame {} is {}x{} type {}, expected {}x{} CV_8UC3", k, frame.cols,
                      frame.rows, frame.type(), o.width, o.height));
    }
    writer.write(frame);
    ++frames;
    if (next.valid())
      next.get(); // rethrows what the drawing threw
  }
  writer.release();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(partial.path) ||
      std::filesystem::file_size(partial.path) == 0)
    throw std::runtime_error(
        fmt::format("video: '{}' is empty after encoding", partial.path.string()));
  std::filesystem::rename(partial.path, path, ec);
  if (ec)
    throw std::runtime_error(
        fmt::format("video: cannot rename '{}': {}", partial.path.string(), ec.message()));
  partial.keep = true;
  return {path, codec, frames};
}

} // namespace chaostrack::render
