#pragma once
// Plots and the error video of one run (the runner's RunResult), off-screen.
#include "chaostrack/scenarios/run/runner.hpp"

#include <opencv2/core.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace chaostrack::render {

// Writes trajectory.png (top and side view: truth, measurements, predictors),
// errors.png (prediction error against time per axis, the paper's Figs. 11
// and 15), block_mae.png (MAE per block, Figs. 13 and 16) and step_time.png
// (median and p95 step time per predictor, Fig. 17); with horizons beyond
// 1, horizon_errors.png (3-D RMSE against horizon); with a predicted
// covariance, nees.png (NEES against time with its 95 % band, per horizon);
// with a predictor that weighs components, weights.png (their weights
// against time).
// Returns the files.
enum class ErrorScale;
std::vector<std::filesystem::path> write_run_plots(const scenarios::RunResult &result,
                                                   const std::filesystem::path &directory,
                                                   ErrorScale error_scale);
std::vector<std::filesystem::path> write_run_plots(const scenarios::RunResult &result,
                                                   const std::filesystem::path &directory);

// Single images, for tests and other layouts.
cv::Mat trajectory_plot(const scenarios::RunResult &result, cv::Size size = {1400, 700});
cv::Mat error_plot(const scenarios::RunResult &result, cv::Size size = {1400, 900});
// errors.png's scale: robust (default) fits every predictor whose 99th
// percentile error is within 10x of the median predictor's and clips the
// others at the edge, naming them in the title; full fits the worst error.
enum class ErrorScale { robust, full };
cv::Mat error_plot(const scenarios::RunResult &result, cv::Size size, ErrorScale scale);
cv::Mat block_mae_plot(const scenarios::RunResult &result, cv::Size size = {1000, 600});
cv::Mat step_time_plot(const scenarios::RunResult &result, cv::Size size = {1000, 600});
cv::Mat horizon_error_plot(const scenarios::RunResult &result, cv::Size size = {1000, 600});
cv::Mat nees_plot(const scenarios::RunResult &result, cv::Size size = {1400, 900});
// One panel of `panel` size per predictor with components (a mixture's
// members, an IMM's modes): each component's weight against time.
cv::Mat component_weight_plot(const scenarios::RunResult &result, cv::Size panel = {1400, 360});
// The colour of component c of `owner`: that of the run's predictor of the
// same name, type and parameters (a mixture's member also run alone, as
// configured), else the palette entry after the run's predictors' and c
// before it (a member of the same type configured otherwise is another).
cv::Scalar component_colour(const scenarios::RunResult &result,
                            const scenarios::PredictorRun &owner, std::size_t c);

// Writes `image` as PNG under a temporary name, renamed when complete.
void write_png(const std::filesystem::path &path, const cv::Mat &image);

struct VideoOptions {
  int width = 1280, height = 720;
  double fps = 30.0;
  std::string codec = "auto"; // auto (avc1 where FFmpeg has libx264, else mp4v) | avc1 | mp4v
  // H.264 only: x264's speed preset (ultrafast ... veryslow) and constant
  // rate factor (0 lossless ... 51; 23 is x264's default quality). ultrafast
  // keeps a 720p video of 10 predictors above 100 frames/s on two cores;
  // veryfast writes files about 4x smaller at half the speed (bench_render).
  std::string preset = "ultrafast";
  int crf = 23;
  void validate() const; // throws std::invalid_argument naming the value
};

struct VideoReport {
  std::filesystem::path path;
  std::string codec;   // avc1 or mp4v
  std::string encoder; // the encoder and its settings, e.g. "libx264 preset ultrafast crf 23"
  int frames = 0;
};

// The MP4: the target with its true track, the measurements and each
// predictor's predicted next point, beside a scrolling error trace and the
// running RMSE of each predictor; one frame per sample. Encoded with FFmpeg's
// libavcodec (H.264 through libx264, else MPEG-4 Part 2), the index at the
// front so that browsers play it while it loads. Throws std::runtime_error
// naming what failed (no half-written file is left).
VideoReport write_run_video(const scenarios::RunResult &result, const std::filesystem::path &path,
                            const VideoOptions &options = {});

// Stills of the error video: frame k (the run after sample k) of each of
// `frames` as frame-KKKKK.png in `directory`, at the video's size; for a
// report, a README, or a test that pins the pixels. Throws
// std::invalid_argument naming a frame past the run's last sample.
std::vector<std::filesystem::path> write_video_frames(const scenarios::RunResult &result,
                                                      const std::filesystem::path &directory,
                                                      const std::vector<std::size_t> &frames,
                                                      cv::Size size = {1280, 720});

} // namespace chaostrack::render
