#include "chaostrack/render/plot.hpp"
#include "chaostrack/render/run_render.hpp"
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

// The predicted point's 95 % region in the track view: the ellipse of the x-y
// marginal (chi2_2(0.95) = 5.991), or for one axis the interval +-1.96 sd.
void draw_ellipse(cv::Mat &frame, const Axes &track, double px, double py,
                  const Eigen::RowVectorXd &covariance, bool planar, std::size_t d,
                  const cv::Scalar &colour) {
  if (!planar) {
    const double r = 1.96 * std::sqrt(std::max(covariance[0], 0.0));
    cv::line(frame, track.to_pixel(px, py - r), track.to_pixel(px, py + r), colour, 1, cv::LINE_AA);
    return;
  }
  const double a = covariance[0], b = covariance[1], c = covariance[d + 1]; // P00, P10, P11
  const double mean = (a + c) / 2, spread = std::hypot((a - c) / 2, b);
  const double l1 = std::max(mean + spread, 0.0), l2 = std::max(mean - spread, 0.0);
  const double angle = 0.5 * std::atan2(2 * b, a - c), k = std::sqrt(5.991464547107979);
  std::vector<cv::Point> outline;
  for (int i = 0; i < 48; ++i) {
    const double th = 2 * 3.14159265358979323846 * i / 48;
    const double u = k * std::sqrt(l1) * std::cos(th), v = k * std::sqrt(l2) * std::sin(th);
    const cv::Point2d q = track.to_pixel(px + u * std::cos(angle) - v * std::sin(angle),
                                         py + u * std::sin(angle) + v * std::cos(angle));
    outline.emplace_back(static_cast<int>(std::lround(q.x)), static_cast<int>(std::lround(q.y)));
  }
  cv::polylines(frame, outline, true, colour, 2, cv::LINE_AA);
}

using scenarios::RunResult;

using detail::column;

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

  // Left: the track (top view x-y, or x against t for one axis); right: a
  // scrolling 3-D error trace over the last `span` samples and the running RMSE.
  const bool planar = s.axes.size() >= 2;
  const int split = o.width * 3 / 5;
  const auto xs = planar ? column(s.truth, 0) : s.t;
  const auto ys = column(s.truth, planar ? 1 : 0);
  const auto mx = planar ? column(s.measured, 0) : s.t;
  const auto my = column(s.measured, planar ? 1 : 0);
  Range xr = data_range(xs, &s.truth_valid), yr = data_range(ys, &s.truth_valid);
  if (planar) {
    xr = merge(xr, data_range(mx, &s.measured_valid));
    yr = merge(yr, data_range(my, &s.measured_valid));
  }
  const Axes track({0, 0, split, o.height}, xr, yr);
  cv::Mat background(size, CV_8UC3, cv::Scalar(255, 255, 255));
  track.frame(background, fmt::format("{}{}", r.scenario, planar ? ": top view" : ""),
              planar ? s.axes[0] : "t (s)", planar ? s.axes[1] : s.axes[0]);
  track.line(background, xs, ys, cv::Scalar(215, 215, 215), 1, &s.truth_valid);

  // 3-D errors of every predictor, on a log10 scale fixed for the whole video.
  const std::size_t P = r.predictors.size();
  std::vector<std::vector<double>> log_error(P, std::vector<double>(s.size(), NAN));
  std::vector<double> all;
  for (std::size_t p = 0; p < P; ++p)
    for (std::size_t k = 0; k < s.size(); ++k)
      if (r.predictors[p].next().predicted[k] && s.truth_valid[k]) {
        const double e = (r.predictors[p].next().prediction.row(k) - s.truth.row(k)).norm();
        log_error[p][k] = std::log10(std::max(e, 1e-9));
        all.push_back(log_error[p][k]);
      }
  const Range er = data_range(all);
  const int span = 100;
  const double dt = (s.t.back() - s.t.front()) / static_cast<double>(s.size() - 1);
  std::vector<double> sum_sq(P, 0.0);
  std::vector<long> count(P, 0);
  const cv::Rect right(split, 0, o.width - split, o.height * 2 / 3);
  cv::Mat layer = background.clone(); // the true track so far, drawn incrementally
  // Frame k is drawn into one buffer while the encoder takes the other.
  const auto render = [&](std::size_t k, cv::Mat &frame) {
    if (k > 0 && s.truth_valid[k - 1] && s.truth_valid[k])
      cv::line(layer, track.to_pixel(xs[k - 1], ys[k - 1]), track.to_pixel(xs[k], ys[k]),
               truth_colour(), 2, cv::LINE_AA);
    layer.copyTo(frame);
    const std::size_t first = k >= 30 ? k - 30 : 0; // the last 30 measurements
    for (std::size_t i = first; i <= k; ++i)
      if (s.measured_valid[i])
        cv::circle(frame, track.to_pixel(mx[i], my[i]), 2, measurement_colour(), cv::FILLED,
                   cv::LINE_AA);
    if (s.truth_valid[k])
      cv::circle(frame, track.to_pixel(xs[k], ys[k]), 6, truth_colour(), 2, cv::LINE_AA);
    for (std::size_t p = 0; p < P; ++p) {
      const auto &run = r.predictors[p];
      if (k + 1 < s.size() && run.next().predicted[k + 1]) { // the predicted next point
        const double px = planar ? run.next().prediction(k + 1, 0) : s.t[k + 1];
        const double py = run.next().prediction(k + 1, planar ? 1 : 0);
        if (std::isfinite(px) && std::isfinite(py)) {
          cv::circle(frame, track.to_pixel(px, py), 5, predictor_colour(p), 2, cv::LINE_AA);
          if (!run.next().covariance_valid.empty() && run.next().covariance_valid[k + 1])
            draw_ellipse(frame, track, px, py, run.next().covariance.row(k + 1), planar,
                         s.axes.size(), predictor_colour(p));
        }
      }
      if (std::isfinite(log_error[p][k])) {
        sum_sq[p] += std::pow(10.0, 2 * log_error[p][k]);
        ++count[p];
      }
    }
    const double t_hi = s.t[k], t_lo = t_hi - span * dt;
    const Axes trace(right, {t_lo, t_hi + 1e-9}, er);
    trace.frame(frame, "3-D error (log10)", "t (s)", "log10 |e|");
    const std::size_t from = k > static_cast<std::size_t>(span) ? k - span - 1 : 0;
    for (std::size_t p = 0; p < P; ++p) {
      const std::vector<double> t(s.t.begin() + from, s.t.begin() + k + 1);
      const std::vector<double> e(log_error[p].begin() + from, log_error[p].begin() + k + 1);
      trace.line(frame, t, e, predictor_colour(p), 1);
    }
    int y = o.height * 2 / 3 + 30;
    cv::putText(frame, fmt::format("t = {:.2f} s   running RMSE (3-D):", s.t[k]), {split + 20, y},
                cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
    for (std::size_t p = 0; p < P && y < o.height - 10; ++p) {
      y += 22;
      const std::string value =
          count[p] ? fmt::format("{:.4g}", std::sqrt(sum_sq[p] / count[p])) : std::string("-");
      cv::line(frame, {split + 20, y - 5}, {split + 42, y - 5}, predictor_colour(p), 2);
      cv::putText(frame, fmt::format("{}: {}", r.predictors[p].name, value), {split + 50, y},
                  cv::FONT_HERSHEY_SIMPLEX, 0.48, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
    }
  };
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
