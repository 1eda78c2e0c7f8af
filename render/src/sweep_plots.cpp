#include "chaostrack/render/sweep_plots.hpp"

#include "chaostrack/render/plot.hpp"
#include "chaostrack/render/run_render.hpp"

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>

namespace chaostrack::render {
namespace {

std::string group_name(const scenarios::SweepCurve &c) {
  std::string s = c.scenario;
  if (c.outlier_rate)
    s += fmt::format("-outliers-{:g}", *c.outlier_rate);
  if (c.dropout)
    s += fmt::format("-dropout-{:g}", *c.dropout);
  if (c.detection_probability)
    s += fmt::format("-pd-{:g}", *c.detection_probability);
  if (c.delay)
    s += fmt::format("-delay-{:g}", *c.delay);
  if (c.clutter_rate)
    s += fmt::format("-clutter-{:g}", *c.clutter_rate);
  if (!c.association.empty())
    s += "-" + c.association;
  return s;
}

// One panel: median line and 10-90 % band per predictor, y = log10 of the error.
// The median, 10 % and 90 % of a point's error at horizon `horizon` (1: the
// next sample's), NaN where that horizon was not scored.
std::array<double, 3> spread(const scenarios::SweepPoint &p, bool rmse, int horizon) {
  if (horizon == 1)
    return rmse ? std::array<double, 3>{p.rmse_median, p.rmse_p10, p.rmse_p90}
                : std::array<double, 3>{p.max_median, p.max_p10, p.max_p90};
  for (const auto &h : p.horizons)
    if (h.horizon == horizon)
      return rmse ? std::array<double, 3>{h.rmse_median, h.rmse_p10, h.rmse_p90}
                  : std::array<double, 3>{h.max_median, h.max_p10, h.max_p90};
  return {NAN, NAN, NAN};
}

cv::Mat panel(const std::vector<const scenarios::SweepCurve *> &curves, bool rmse, int horizon,
              const std::string &title) {
  cv::Mat image(600, 900, CV_8UC3, cv::Scalar(255, 255, 255));
  std::vector<double> sigmas;
  for (const auto *c : curves)
    for (const auto &p : c->points)
      sigmas.push_back(p.sigma);
  std::sort(sigmas.begin(), sigmas.end());
  sigmas.erase(std::unique(sigmas.begin(), sigmas.end()), sigmas.end());
  const auto position = [&](double sigma) {
    return static_cast<double>(std::lower_bound(sigmas.begin(), sigmas.end(), sigma) -
                               sigmas.begin());
  };
  double lo = INFINITY, hi = -INFINITY;
  const auto lg = [](double v) { return v > 0 && std::isfinite(v) ? std::log10(v) : NAN; };
  for (const auto *c : curves)
    for (const auto &p : c->points)
      for (double v : {spread(p, rmse, horizon)[1], spread(p, rmse, horizon)[2]})
        if (std::isfinite(lg(v))) {
          lo = std::min(lo, lg(v));
          hi = std::max(hi, lg(v));
        }
  if (!(lo <= hi))
    lo = -1, hi = 1;
  lo = std::floor(lo * 4) / 4 - 0.1;
  hi = std::ceil(hi * 4) / 4 + 0.1;
  const Axes axes(cv::Rect(0, 0, 680, 600), {-0.3, sigmas.size() - 0.7}, {lo, hi});
  Axes::Ticks xt;
  for (std::size_t i = 0; i < sigmas.size(); ++i)
    xt.emplace_back(static_cast<double>(i), fmt::format("{:g}", sigmas[i]));
  const Axes::Ticks yt = log10_ticks(lo, hi);
  axes.frame(image, title, "sensor sigma (a radar: its range sigma), m (even spacing)",
             rmse ? "3-D RMSE (m, log; median, 10-90 % over seeds)"
                  : "max 3-D error (m, log; median, 10-90 %)",
             xt, yt);
  std::vector<std::pair<std::string, cv::Scalar>> entries;
  for (std::size_t i = 0; i < curves.size(); ++i) {
    std::vector<double> x, mid, p10, p90;
    for (const auto &p : curves[i]->points) {
      const auto v = spread(p, rmse, horizon);
      x.push_back(position(p.sigma));
      mid.push_back(lg(v[0]));
      p10.push_back(lg(v[1]));
      p90.push_back(lg(v[2]));
    }
    const cv::Scalar colour = predictor_colour(i);
    axes.band(image, x, p10, p90, colour, 0.15);
    axes.line(image, x, mid, colour, 2);
    axes.points(image, x, mid, colour, 3);
    entries.emplace_back(curves[i]->predictor, colour);
  }
  legend(image, {700, 40}, entries);
  return image;
}

} // namespace

std::vector<std::filesystem::path> write_sweep_plots(const scenarios::SweepSummary &summary,
                                                     const std::filesystem::path &dir) {
  std::map<std::string, std::vector<const scenarios::SweepCurve *>> groups;
  for (const auto &c : summary.curves)
    groups[group_name(c)].push_back(&c);
  std::vector<std::filesystem::path> written;
  for (const auto &[name, curves] : groups) {
    std::set<int> horizons = {1}; // every horizon the cases scored
    for (const auto *c : curves)
      for (const auto &p : c->points)
        for (const auto &h : p.horizons)
          horizons.insert(h.horizon);
    for (const int h : horizons)
      for (bool rmse : {true, false}) {
        // The next sample's keep their names; a horizon of H samples adds -hH.
        const std::string suffix = h == 1 ? "" : fmt::format("-h{}", h);
        const auto path = dir / (name + (rmse ? "-rmse" : "-max") + suffix + ".png");
        write_png(path,
                  panel(curves, rmse, h,
                        fmt::format("{}: {}, {}", name, rmse ? "3-D RMSE" : "max 3-D error",
                                    h == 1 ? "next sample" : fmt::format("{} samples ahead", h))));
        written.push_back(path);
      }
  }
  return written;
}

} // namespace chaostrack::render
