// A tracker's run drawn: GOSPA over time and the tracks against the truths.
#include "chaostrack/render/tracking_plots.hpp"

#include "chaostrack/render/plot.hpp"
#include "chaostrack/render/run_render.hpp"

#include <opencv2/imgproc.hpp>

#include <fmt/format.h>

#include <cmath>
#include <map>

namespace chaostrack::render {

using scenarios::TrackingResult;

cv::Mat gospa_plot(const TrackingResult &r, cv::Size size) {
  cv::Mat image(size, CV_8UC3, cv::Scalar(255, 255, 255));
  std::vector<std::pair<std::string, cv::Scalar>> entries;
  for (std::size_t i = 0; i < r.trackers.size(); ++i)
    entries.emplace_back(r.trackers[i].name, predictor_colour(i));
  const cv::Rect area = legend_beside(image, {0, 0, size.width, size.height}, entries);
  std::vector<double> t;
  for (const auto &s : r.scans)
    t.push_back(s.t);
  const Range x = data_range(t);
  const double p = r.resolved.tracker->gospa.p;
  // Top: the distance; below, its parts as shares of d^p, in metres (the p-th root).
  const char *titles[] = {"GOSPA per scan", "localisation part", "missed targets part",
                          "false tracks part"};
  const int rows = 4, height = area.height / rows;
  for (int panel = 0; panel < rows; ++panel) {
    std::vector<std::vector<double>> ys;
    std::vector<double> all;
    for (const auto &tr : r.trackers) {
      std::vector<double> y;
      for (const auto &g : tr.gospa) {
        const double part = panel == 0   ? g.distance
                            : panel == 1 ? std::pow(g.localisation, 1 / p)
                            : panel == 2 ? std::pow(g.missed, 1 / p)
                                         : std::pow(g.false_, 1 / p);
        y.push_back(part);
        all.push_back(part);
      }
      ys.push_back(std::move(y));
    }
    all.push_back(0);
    const Axes axes({area.x, area.y + panel * height, area.width, height}, x, data_range(all));
    axes.frame(image, fmt::format("{}: {}", r.scenario, titles[panel]),
               panel == rows - 1 ? "t (s)" : "", "m");
    for (std::size_t i = 0; i < ys.size(); ++i)
      axes.line(image, t, ys[i], predictor_colour(i), 2);
  }
  return image;
}

std::pair<Range, Range> top_view_ranges(const TrackingResult &r) {
  std::vector<double> xs, ys;
  for (const auto &t : r.truths)
    for (Eigen::Index k = 0; k < t.position.rows(); ++k)
      if (t.alive[static_cast<std::size_t>(k)]) {
        xs.push_back(t.position(k, 0));
        ys.push_back(t.position(k, 1));
      }
  if (xs.empty())
    for (const auto &s : r.scans)
      for (const auto &d : s.detections) {
        xs.push_back(d.position[0]);
        ys.push_back(d.position[1]);
      }
  Range x = data_range(xs), y = data_range(ys);
  const double pad = 0.15 * std::max(x.hi - x.lo, y.hi - y.lo);
  x = {x.lo - pad, x.hi + pad};
  y = {y.lo - pad, y.hi + pad};
  return {x, y};
}

cv::Mat tracks_plot(const TrackingResult &r, cv::Size panel) {
  const int n = static_cast<int>(std::max<std::size_t>(1, r.trackers.size()));
  const int columns = std::min(n, 2), rows = (n + columns - 1) / columns;
  cv::Mat image(panel.height * rows, panel.width * columns, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto [x, y] = top_view_ranges(r);
  for (int i = 0; i < n && i < static_cast<int>(r.trackers.size()); ++i) {
    const auto &tr = r.trackers[static_cast<std::size_t>(i)];
    const cv::Rect area{(i % columns) * panel.width, (i / columns) * panel.height, panel.width,
                        panel.height};
    Range px = x, py = y;
    Axes probe(area, px, py);
    equal_aspect(px, py, probe.box());
    const Axes axes(area, px, py);
    axes.frame(image, fmt::format("{}: {} (top view)", r.scenario, tr.name), "x (m)", "y (m)");
    auto inside = [&](double a, double b) {
      return a >= px.lo && a <= px.hi && b >= py.lo && b <= py.hi;
    };
    for (const auto &s : r.scans)
      for (const auto &d : s.detections)
        if (inside(d.position[0], d.position[1]))
          cv::circle(image, axes.to_pixel(d.position[0], d.position[1]), 1,
                     d.origin == "clutter" ? cv::Scalar(215, 215, 215) : cv::Scalar(110, 110, 110),
                     cv::FILLED);
    for (const auto &t : r.truths) {
      std::vector<double> a, b;
      for (Eigen::Index k = 0; k < t.position.rows(); ++k) {
        a.push_back(t.position(k, 0));
        b.push_back(t.position(k, 1));
      }
      axes.line(image, a, b, truth_colour(), 2, &t.alive);
    }
    // Each track's confirmed positions as a line, its tentative ones as dots.
    std::map<long, std::vector<std::pair<cv::Point2d, bool>>> paths;
    for (const auto &scan : tr.tracks)
      for (const auto &s : scan)
        if (inside(s.estimate[0], s.estimate[1]))
          paths[s.id].emplace_back(axes.to_pixel(s.estimate[0], s.estimate[1]), s.confirmed);
    for (const auto &[id, path] : paths) {
      const cv::Scalar colour = predictor_colour(static_cast<std::size_t>(id));
      for (std::size_t k = 0; k < path.size(); ++k) {
        if (!path[k].second)
          cv::circle(image, path[k].first, 2, colour, cv::FILLED, cv::LINE_AA);
        else if (k > 0 && path[k - 1].second)
          cv::line(image, path[k - 1].first, path[k].first, colour, 2, cv::LINE_AA);
      }
      const auto &last = path.back();
      if (last.second)
        draw_text(image, fmt::format("{}", id), last.first + cv::Point2d(4, -4), 0.45, colour);
    }
  }
  return image;
}

std::vector<std::filesystem::path> write_tracking_plots(const TrackingResult &r,
                                                        const std::filesystem::path &dir) {
  const std::vector<std::filesystem::path> files{dir / "gospa.png", dir / "tracks.png"};
  write_png(files[0], gospa_plot(r));
  write_png(files[1], tracks_plot(r));
  return files;
}

} // namespace chaostrack::render
