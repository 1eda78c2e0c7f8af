#include "chaostrack/render/experiment_plots.hpp"

#include "chaostrack/render/plot.hpp"
#include "chaostrack/render/run_render.hpp"

#include <fmt/format.h>

#include <cmath>
#include <set>

namespace chaostrack::render {
namespace {

double lg(double v) { return v > 0 && std::isfinite(v) ? std::log10(v) : NAN; }

} // namespace

std::optional<std::filesystem::path> write_anees_plot(const scenarios::ComparisonReport &r,
                                                      const std::filesystem::path &dir) {
  std::set<std::size_t> panels; // horizon indices with an ANEES
  for (const auto &row : r.rows)
    for (std::size_t i = 0; i < row.horizons.size(); ++i)
      if (row.horizons[i].anees)
        panels.insert(i);
  if (panels.empty() || r.t.size() < 2)
    return std::nullopt;
  const int height = 300, width = 1100;
  cv::Mat image(height * static_cast<int>(panels.size()), width, CV_8UC3,
                cv::Scalar(255, 255, 255));
  std::vector<std::pair<std::string, cv::Scalar>> entries;
  for (std::size_t p = 0; p < r.rows.size(); ++p)
    for (const auto &h : r.rows[p].horizons)
      if (h.anees) {
        entries.emplace_back(r.rows[p].name, predictor_colour(p));
        break;
      }
  int slot = 0;
  for (const std::size_t i : panels) {
    std::vector<double> all;
    int horizon = 1;
    double lower = 0, upper = 0;
    for (const auto &row : r.rows)
      if (i < row.horizons.size() && row.horizons[i].anees) {
        const auto &a = *row.horizons[i].anees;
        horizon = row.horizons[i].horizon;
        lower = a.lower, upper = a.upper;
        all.push_back(lg(a.lower));
        all.push_back(lg(a.upper));
        for (double v : a.anees)
          all.push_back(lg(v));
      }
    const Range yr = log10_range(all);
    const Axes axes({0, slot * height, width - 240, height}, {r.t.front(), r.t.back()}, yr);
    Axes::Ticks xt;
    const auto ticks = nice_ticks(r.t.front(), r.t.back());
    for (double t : ticks)
      xt.emplace_back(t, format_tick(t, ticks.size() > 1 ? ticks[1] - ticks[0] : 1));
    axes.frame(image,
               fmt::format("{}: NEES averaged over {} runs (log), h = {}; grey: the 95 % band "
                           "[{:.3g}, {:.3g}]",
                           r.name, r.runs, horizon, lower, upper),
               "t (s)", "ANEES (log scale)", xt, log10_ticks(yr.lo, yr.hi));
    axes.band(image, {r.t.front(), r.t.back()}, {lg(lower), lg(lower)}, {lg(upper), lg(upper)},
              cv::Scalar(120, 120, 120), 0.25);
    for (std::size_t p = 0; p < r.rows.size(); ++p) {
      const auto &hs = r.rows[p].horizons;
      if (i >= hs.size() || !hs[i].anees)
        continue;
      std::vector<double> y;
      std::vector<bool> valid;
      for (double v : hs[i].anees->anees) {
        y.push_back(lg(v));
        valid.push_back(std::isfinite(lg(v)));
      }
      axes.line(image, r.t, y, predictor_colour(p), 1, &valid);
    }
    ++slot;
  }
  legend(image, {width - 230, 40}, entries);
  const auto path = dir / "anees.png";
  write_png(path, image);
  return path;
}

std::optional<std::filesystem::path> write_truths_plot(const scenarios::ComparisonReport &r,
                                                       const std::filesystem::path &dir) {
  std::vector<double> xs, ys;
  for (const auto &run : r.truths)
    for (const auto &[x, y] : run) {
      xs.push_back(x);
      ys.push_back(y);
    }
  if (xs.size() < 2)
    return std::nullopt;
  const int width = 900, height = 800;
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const Axes axes({0, 0, width, height}, data_range(xs), data_range(ys));
  axes.frame(image,
             fmt::format("{}: the truth of each of its {} runs, x-y", r.name, r.truths.size()),
             "x (m)", "y (m)");
  for (std::size_t k = 0; k < r.truths.size(); ++k) {
    std::vector<double> x, y;
    for (const auto &[a, b] : r.truths[k]) {
      x.push_back(a);
      y.push_back(b);
    }
    axes.line(image, x, y, predictor_colour(k), 1);
  }
  const auto path = dir / "truths.png";
  write_png(path, image);
  return path;
}

} // namespace chaostrack::render
