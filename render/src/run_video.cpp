#include "chaostrack/render/plot.hpp"
#include "chaostrack/render/run_render.hpp"
#include "chaostrack/render/video_encoder.hpp"
#include "chaostrack/render/video_frames.hpp"
#include "series.hpp"

#include <opencv2/imgproc.hpp>

#include <tbb/parallel_pipeline.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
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

constexpr const char *kPresets[] = {"ultrafast", "superfast", "veryfast", "faster",  "fast",
                                    "medium",    "slow",      "slower",   "veryslow"};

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
  if (std::find(std::begin(kPresets), std::end(kPresets), preset) == std::end(kPresets))
    throw std::invalid_argument(
        fmt::format("video preset must be one of {}, got '{}'", fmt::join(kPresets, ", "), preset));
  if (crf < 0 || crf > 51)
    throw std::invalid_argument(fmt::format("video crf must be in [0, 51], got {}", crf));
}

VideoReport write_run_video(const RunResult &r, const std::filesystem::path &path,
                            const VideoOptions &o) {
  o.validate();
  const auto &s = r.series;
  if (s.size() < 2)
    throw std::runtime_error("video: the run has fewer than 2 samples");
  const cv::Size size(o.width, o.height);
  EncoderSettings settings;
  settings.codec = o.codec;
  if (o.codec == "auto")
    settings.codec = has_encoder("avc1") ? "avc1" : "mp4v";
  settings.preset = o.preset;
  settings.crf = o.crf;
  settings.fps = o.fps;
  // Declared first, destroyed last: the encoder closes the file before it goes.
  PartialFile partial{path.parent_path() /
                      fmt::format("{}.partial-{}.mp4", path.stem().string(), ::getpid())};
  VideoEncoder encoder(partial.path, size, settings);

  // A pipeline of kSlots frames in flight: drawing (in order: the layer
  // grows), conversion to I420 (any order) and encoding (in order) overlap.
  // Slot k % kSlots is free again once frame k is encoded.
  constexpr std::size_t kSlots = 4;
  VideoFrames frames_of(r, size);
  struct Slot {
    cv::Mat drawn, converted;
  };
  std::vector<Slot> slots(kSlots);
  std::size_t next = 0;
  int frames = 0;
  const auto draw = [&](tbb::flow_control &fc) -> std::size_t {
    if (next == s.size()) {
      fc.stop();
      return 0;
    }
    frames_of.draw(next, slots[next % kSlots].drawn);
    return next++;
  };
  const auto convert = [&](std::size_t k) {
    auto &slot = slots[k % kSlots];
    cv::cvtColor(slot.drawn, slot.converted, cv::COLOR_BGR2YUV_I420);
    return k;
  };
  const auto encode = [&](std::size_t k) {
    encoder.write_i420(slots[k % kSlots].converted);
    ++frames;
  };
  using tbb::filter_mode;
  tbb::parallel_pipeline(
      kSlots, tbb::make_filter<void, std::size_t>(filter_mode::serial_in_order, draw) &
                  tbb::make_filter<std::size_t, std::size_t>(filter_mode::parallel, convert) &
                  tbb::make_filter<std::size_t, void>(filter_mode::serial_in_order, encode));
  encoder.finish();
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
  return {path, settings.codec, encoder.description(), frames};
}

std::vector<std::filesystem::path> write_video_frames(const RunResult &r,
                                                      const std::filesystem::path &directory,
                                                      const std::vector<std::size_t> &frames,
                                                      cv::Size size) {
  VideoOptions check;
  check.width = size.width;
  check.height = size.height;
  check.validate();
  for (const auto k : frames)
    if (k >= r.series.size())
      throw std::invalid_argument(
          fmt::format("video frame {} is past the run's last sample ({})", k, r.series.size() - 1));
  VideoFrames frames_of(r, size);
  std::vector<std::filesystem::path> written;
  cv::Mat frame;
  for (const auto k : frames) {
    frames_of.draw(k, frame);
    written.push_back(directory / fmt::format("frame-{:05d}.png", k));
    write_png(written.back(), frame);
  }
  return written;
}

} // namespace chaostrack::render
