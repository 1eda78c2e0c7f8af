// A tracker's run as a video: one frame per scan, a top view per tracker.
#include "chaostrack/render/tracking_plots.hpp"

#include "chaostrack/render/plot.hpp"
#include "chaostrack/render/video_encoder.hpp"

#include <boost/math/distributions/chi_squared.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

namespace chaostrack::render {

using scenarios::TrackingResult;

namespace {

// The frame's views: one per tracker (at most 4), each an equal-aspect top view of the truths.
struct Views {
  std::vector<cv::Rect> areas;
  Range x, y;
};

Views layout(const TrackingResult &r, cv::Size size, std::size_t n) {
  Views v;
  const int columns = n > 1 ? 2 : 1, rows = n > 2 ? 2 : 1;
  const int w = size.width / columns, h = (size.height - 40) / rows;
  for (std::size_t i = 0; i < n; ++i)
    v.areas.push_back({static_cast<int>(i % 2) * w, 40 + static_cast<int>(i / 2) * h, w, h});
  std::tie(v.x, v.y) = top_view_ranges(r);
  return v;
}

// The x-y shadow of the gate {nu : nu^T S^-1 nu <= threshold}: the ellipse of
// S's x-y block at the same threshold (the projection of an ellipsoid).
void gate_ellipse(cv::Mat &image, const Axes &axes, const Eigen::Vector3d &centre,
                  const Eigen::Matrix3d &S, double threshold, const cv::Scalar &colour) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(S.topLeftCorner<2, 2>());
  if (es.info() != Eigen::Success || !(es.eigenvalues().minCoeff() > 0))
    return;
  std::vector<cv::Point> points;
  for (int k = 0; k <= 48; ++k) {
    const double a = 2 * M_PI * k / 48;
    const Eigen::Vector2d u(std::cos(a), std::sin(a));
    const Eigen::Vector2d p =
        centre.head<2>() +
        es.eigenvectors() * (es.eigenvalues().cwiseSqrt() * std::sqrt(threshold)).cwiseProduct(u);
    points.push_back(axes.to_pixel(p[0], p[1]));
  }
  cv::polylines(image, points, false, colour, 1, cv::LINE_AA);
}

void draw_frame(const TrackingResult &r, const Views &v, std::size_t k, const Eigen::Matrix3d &R,
                double threshold, cv::Mat &image) {
  image.setTo(cv::Scalar(255, 255, 255));
  draw_text(image,
            fmt::format("{}  t = {:.1f} s  scan {} of {}: {} detections", r.scenario, r.scans[k].t,
                        k + 1, r.scans.size(), r.scans[k].detections.size()),
            {10, 26}, 0.6, cv::Scalar(0, 0, 0));
  for (std::size_t i = 0; i < v.areas.size(); ++i) {
    const auto &tr = r.trackers[i];
    Range px = v.x, py = v.y;
    equal_aspect(px, py, Axes(v.areas[i], px, py).box());
    const Axes axes(v.areas[i], px, py);
    axes.frame(image,
               fmt::format("{}: GOSPA {:.1f} m ({} missed, {} false)", tr.name,
                           tr.gospa[k].distance, tr.gospa[k].missed_count, tr.gospa[k].false_count),
               "x (m)", "y (m)");
    const cv::Rect box = axes.box();
    auto inside = [&](const cv::Point2d &p) { return box.contains(cv::Point(p)); };
    // The truths so far, and where each is now; a missed target is circled red.
    for (std::size_t t = 0; t < r.truths.size(); ++t) {
      const auto &truth = r.truths[t];
      std::vector<cv::Point> trail;
      for (std::size_t q = 0; q <= k; ++q)
        if (truth.alive[q])
          trail.push_back(axes.to_pixel(truth.position(static_cast<Eigen::Index>(q), 0),
                                        truth.position(static_cast<Eigen::Index>(q), 1)));
      if (trail.size() > 1)
        cv::polylines(image, trail, false, truth_colour(), 1, cv::LINE_AA);
      if (!truth.alive[k])
        continue;
      const auto at = axes.to_pixel(truth.position(static_cast<Eigen::Index>(k), 0),
                                    truth.position(static_cast<Eigen::Index>(k), 1));
      const bool held = std::any_of(tr.tracks[k].begin(), tr.tracks[k].end(), [&](const auto &s) {
        return s.target == static_cast<long>(t);
      });
      cv::drawMarker(image, at, truth_colour(), cv::MARKER_CROSS, 10, 2);
      if (!held)
        cv::circle(image, at, 12, cv::Scalar(0, 0, 220), 2, cv::LINE_AA);
    }
    // The scan's detections, false alarms lighter (their origin shown to the viewer only).
    for (const auto &d : r.scans[k].detections) {
      const auto p = axes.to_pixel(d.position[0], d.position[1]);
      if (inside(p))
        cv::circle(image, p, 3,
                   d.origin == "clutter" ? cv::Scalar(200, 200, 200) : cv::Scalar(90, 90, 90),
                   cv::FILLED, cv::LINE_AA);
    }
    // Each track: its trail, its gate for this scan, its identity.
    std::map<long, std::vector<cv::Point>> trails;
    for (std::size_t q = k >= 20 ? k - 20 : 0; q <= k; ++q)
      for (const auto &s : tr.tracks[q])
        if (s.confirmed)
          trails[s.id].push_back(axes.to_pixel(s.estimate[0], s.estimate[1]));
    for (const auto &s : tr.tracks[k]) {
      const cv::Scalar colour = predictor_colour(static_cast<std::size_t>(s.id));
      const auto p = axes.to_pixel(s.estimate[0], s.estimate[1]);
      if (!inside(p))
        continue;
      if (s.covariance.allFinite())
        gate_ellipse(image, axes, s.estimate, s.covariance + R, threshold,
                     s.confirmed ? colour : cv::Scalar(190, 190, 190));
      if (!s.confirmed) { // many, most from false alarms: quiet
        cv::circle(image, p, 4, cv::Scalar(170, 170, 170), 1, cv::LINE_AA);
        continue;
      }
      if (const auto it = trails.find(s.id); it != trails.end() && it->second.size() > 1)
        cv::polylines(image, it->second, false, colour, 2, cv::LINE_AA);
      cv::circle(image, p, 5, colour, 2, cv::LINE_AA);
      draw_text(image, fmt::format("{}", s.id), cv::Point(p) + cv::Point(7, -7), 0.5, colour);
    }
  }
}

double gate_of(const TrackingResult &r) {
  return boost::math::quantile(boost::math::chi_squared(3),
                               r.resolved.tracker->options.gate_probability);
}

} // namespace

cv::Mat tracking_frame(const TrackingResult &r, std::size_t scan, cv::Size size) {
  if (scan >= r.scans.size() || r.trackers.empty())
    throw std::invalid_argument(
        fmt::format("video frame {}: the run has {} scans", scan, r.scans.size()));
  cv::Mat image(size, CV_8UC3);
  draw_frame(r, layout(r, size, std::min<std::size_t>(4, r.trackers.size())), scan, r.noise,
             gate_of(r), image);
  return image;
}

VideoReport write_tracking_video(const TrackingResult &r, const std::filesystem::path &path,
                                 const VideoOptions &o) {
  o.validate();
  if (r.scans.size() < 2 || r.trackers.empty())
    throw std::runtime_error("video: the run has fewer than 2 scans or no tracker");
  const cv::Size size(o.width, o.height);
  EncoderSettings settings;
  settings.codec = o.codec == "auto" ? (has_encoder("avc1") ? "avc1" : "mp4v") : o.codec;
  settings.preset = o.preset;
  settings.crf = o.crf;
  settings.fps = std::min(o.fps, 10.0); // a scan a frame: slower than a sample a frame
  const auto partial =
      path.parent_path() / fmt::format("{}.partial-{}.mp4", path.stem().string(), ::getpid());
  const Eigen::Matrix3d &R = r.noise;
  const double threshold = gate_of(r);
  const Views views = layout(r, size, std::min<std::size_t>(4, r.trackers.size()));
  int frames = 0;
  try {
    VideoEncoder encoder(partial, size, settings);
    cv::Mat image(size, CV_8UC3);
    for (std::size_t k = 0; k < r.scans.size(); ++k) {
      draw_frame(r, views, k, R, threshold, image);
      encoder.write(image);
      ++frames;
    }
    encoder.finish();
    std::filesystem::rename(partial, path);
    return {path, settings.codec, encoder.description(), frames};
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(partial, ignored);
    throw;
  }
}

} // namespace chaostrack::render
