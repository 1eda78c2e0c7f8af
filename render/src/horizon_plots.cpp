#include "chaostrack/metrics/consistency.hpp"
#include "chaostrack/render/plot.hpp"
#include "chaostrack/render/run_render.hpp"

#include <opencv2/imgproc.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace chaostrack::render {
namespace {

using scenarios::RunResult;

double interval_of(const RunResult &r) {
  return r.series.size() > 1 ? r.series.t[1] - r.series.t[0] : 1.0;
}

double lg(double v) { return v > 0 && std::isfinite(v) ? std::log10(v) : NAN; }

// [lo, hi] of the finite values, in whole quarters of a decade, padded.

} // namespace

cv::Mat horizon_error_plot(const RunResult &r, cv::Size size) {
  cv::Mat image(size, CV_8UC3, cv::Scalar(255, 255, 255));
  const double dt = interval_of(r);
  std::vector<double> x, all;
  for (int h : r.horizons)
    x.push_back(std::log10(h * dt));
  for (const auto &p : r.predictors)
    for (const auto &h : p.horizons)
      all.push_back(lg(h.against_truth.scored ? h.against_truth.rmse_3d : NAN));
  const Range xr = log10_range(x), yr = log10_range(all);
  const Axes axes({0, 0, size.width - 240, size.height}, xr, yr);
  const std::string norm = norm_name(r.series.axes);
  axes.frame(image, fmt::format("{}: {} RMSE against horizon (log scales)", r.scenario, norm),
             "horizon (s, log scale)", fmt::format("{} RMSE (m, log scale)", norm), log10_ticks(xr.lo, xr.hi),
             log10_ticks(yr.lo, yr.hi));
  std::vector<std::pair<std::string, cv::Scalar>> entries;
  for (std::size_t p = 0; p < r.predictors.size(); ++p) {
    std::vector<double> y;
    for (const auto &h : r.predictors[p].horizons)
      y.push_back(lg(h.against_truth.scored ? h.against_truth.rmse_3d : NAN));
    axes.line(image, x, y, predictor_colour(p), 2);
    axes.points(image, x, y, predictor_colour(p), 4);
    entries.emplace_back(r.predictors[p].name, predictor_colour(p));
  }
  legend(image, {size.width - 230, 50}, entries);
  return image;
}

cv::Mat nees_plot(const RunResult &r, cv::Size size) {
  cv::Mat image(size, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto &s = r.series;
  const int d = static_cast<int>(s.axes.size());
  const int block = std::max(1, r.resolved.metrics.options.block);
  // At most 8 panels, the horizons spread evenly from the first to the last.
  const std::size_t n = r.horizons.size(), shown = std::min<std::size_t>(n, 8);
  std::vector<std::size_t> panel(shown);
  for (std::size_t j = 0; j < shown; ++j)
    panel[j] = shown < 2 ? j : (j * (n - 1) + (shown - 1) / 2) / (shown - 1);
  const int rows = static_cast<int>(shown);
  const int h = size.height / std::max(rows, 1);
  // The band a block average of a consistent predictor lies in, 95 % of the time.
  const auto [band_lo, band_hi] = metrics::nees_interval(block, d);
  std::vector<std::pair<std::string, cv::Scalar>> entries;
  for (std::size_t p = 0; p < r.predictors.size(); ++p)
    if (std::any_of(r.predictors[p].horizons.begin(), r.predictors[p].horizons.end(),
                    [](const auto &h) { return h.consistency.has_value(); })) // an own Gaussian
      entries.emplace_back(r.predictors[p].name, predictor_colour(p));
  for (int i = 0; i < rows; ++i) {
    // Block averages of NEES at each block's middle time, per predictor.
    std::vector<std::vector<double>> times(r.predictors.size()), values(r.predictors.size());
    std::vector<double> all = {lg(band_lo), lg(band_hi)};
    for (std::size_t p = 0; p < r.predictors.size(); ++p) {
      const auto &hr = r.predictors[p].horizons[panel[static_cast<std::size_t>(i)]];
      if (hr.covariance.size() == 0)
        continue;
      // NEES only of a predictor's own Gaussian: a calibrated region's means
      // nothing (its coverage, sharpness and score are in the tables).
      const auto nees =
          metrics::nees_per_sample(hr.prediction, hr.predicted, hr.covariance, own_regions(hr),
                                   s.truth, s.truth_valid, hr.first_scored);
      double sum = 0, t_sum = 0;
      int n = 0;
      for (std::size_t k = 0; k < nees.size(); ++k) {
        if (std::isnan(nees[k]))
          continue;
        sum += nees[k];
        t_sum += s.t[k];
        if (++n == block) {
          times[p].push_back(t_sum / n);
          values[p].push_back(lg(sum / n));
          all.push_back(values[p].back());
          sum = t_sum = 0;
          n = 0;
        }
      }
    }
    const Range yr = log10_range(all);
    const Axes axes({0, i * h, size.width - 240, h}, {s.t.front(), s.t.back()}, yr);
    Axes::Ticks xt;
    const auto ticks = nice_ticks(s.t.front(), s.t.back());
    for (double t : ticks)
      xt.emplace_back(t, format_tick(t, ticks.size() > 1 ? ticks[1] - ticks[0] : 1));
    const int horizon = r.horizons[panel[static_cast<std::size_t>(i)]];
    const std::string title =
        i == 0 ? fmt::format("{}: NEES, mean of {} samples (log), h = {}; grey: its 95 % band",
                             r.scenario, block, horizon)
               : fmt::format("h = {} ({:.3g} s)", horizon, horizon * interval_of(r));
    axes.frame(image, title, "t (s)", "NEES (log scale)", xt, log10_ticks(yr.lo, yr.hi));
    axes.band(image, {s.t.front(), s.t.back()}, {lg(band_lo), lg(band_lo)},
              {lg(band_hi), lg(band_hi)}, cv::Scalar(120, 120, 120), 0.25);
    for (std::size_t p = 0; p < r.predictors.size(); ++p) {
      axes.line(image, times[p], values[p], predictor_colour(p), 2);
      axes.points(image, times[p], values[p], predictor_colour(p), 2);
    }
  }
  legend(image, {size.width - 230, 50}, entries);
  return image;
}

} // namespace chaostrack::render
