#include "chaostrack/render/tune_plots.hpp"

#include "chaostrack/render/plot.hpp"
#include "chaostrack/render/run_render.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace chaostrack::render {

void write_tune_plot(const scenarios::TuneReport &r, const std::filesystem::path &path) {
  cv::Mat image(560, 900, CV_8UC3, cv::Scalar(255, 255, 255));
  std::vector<double> x, y, best_x, best;
  double lo = INFINITY, hi = -INFINITY, so_far = INFINITY;
  for (std::size_t i = 0; i < r.evaluations.size(); ++i) {
    const double v = r.evaluations[i].objective;
    if (!std::isfinite(v))
      continue;
    x.push_back(static_cast<double>(i + 1));
    y.push_back(v);
    so_far = std::min(so_far, v);
    best_x.push_back(static_cast<double>(i + 1));
    best.push_back(so_far);
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (!(lo < hi)) { // one value, or none: a band around it
    lo = std::isfinite(lo) ? lo - 1 : 0;
    hi = lo + 2;
  }
  const double pad = (hi - lo) * 0.05;
  const Axes axes(cv::Rect(0, 0, 700, 560),
                  {0.5, static_cast<double>(std::max<std::size_t>(r.evaluations.size(), 1)) + 0.5},
                  {lo - pad, hi + pad});
  axes.frame(image,
             fmt::format("{}: tuning {} for {} ({})", r.scenario, r.given.display_name(),
                         r.objective, r.algorithm),
             "evaluation", "objective (training mean)");
  axes.points(image, x, y, predictor_colour(0), 3);
  axes.line(image, best_x, best, predictor_colour(1), 2);
  legend(image, {715, 40},
         {{"each evaluation", predictor_colour(0)}, {"best so far", predictor_colour(1)}});
  write_png(path, image);
}

} // namespace chaostrack::render
