#include "chaostrack/render/plot.hpp"
#include "chaostrack/render/run_render.hpp"
#include "series.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <system_error>
#include <unistd.h>

namespace chaostrack::render {
namespace {

using scenarios::RunResult;

using detail::column;

std::vector<std::pair<std::string, cv::Scalar>> legend_entries(const RunResult &r, bool data) {
  std::vector<std::pair<std::string, cv::Scalar>> e;
  if (data) {
    e.emplace_back("truth", truth_colour());
    e.emplace_back("measurements", measurement_colour());
  }
  for (std::size_t p = 0; p < r.predictors.size(); ++p)
    e.emplace_back(r.predictors[p].name, predictor_colour(p));
  return e;
}

// One view: horizontal axis a (or time if a < 0) against axis b.
void view(cv::Mat &image, cv::Rect area, const RunResult &r, int a, int b, const std::string &title,
          bool equal = false) {
  const auto &s = r.series;
  const auto xs = a < 0 ? s.t : column(s.truth, a);
  const auto ys = column(s.truth, b);
  Range xr = data_range(xs, &s.truth_valid), yr = data_range(ys, &s.truth_valid);
  if (a >= 0)
    xr = merge(xr, data_range(column(s.measured, a), &s.measured_valid));
  yr = merge(yr, data_range(column(s.measured, b), &s.measured_valid));
  if (equal) // the top view: a circle is round
    equal_aspect(xr, yr, Axes(area, xr, yr).box());
  const Axes axes(area, xr, yr);
  axes.frame(image, title, a < 0 ? "t (s)" : s.axes[a] + " (m)",
             a < 0 ? s.axes[b] : s.axes[b] + " (m)");
  const auto mx = a < 0 ? s.t : column(s.measured, a);
  axes.points(image, mx, column(s.measured, b), measurement_colour(), 2, &s.measured_valid);
  axes.line(image, xs, ys, truth_colour(), 2, &s.truth_valid);
  for (std::size_t p = 0; p < r.predictors.size(); ++p) {
    const auto &run = r.predictors[p];
    const auto px = a < 0 ? s.t : column(run.next().prediction, a);
    axes.line(image, px, column(run.next().prediction, b), predictor_colour(p), 1,
              &run.next().predicted);
  }
}

} // namespace

void write_png(const std::filesystem::path &path, const cv::Mat &image) {
  if (image.empty() || image.type() != CV_8UC3)
    throw std::runtime_error(
        fmt::format("refusing to write '{}': not an 8-bit colour image", path.string()));
  const auto partial =
      path.parent_path() / fmt::format("{}.partial-{}.png", path.stem().string(), ::getpid());
  if (!cv::imwrite(partial.string(), image))
    throw std::runtime_error(fmt::format("cannot write '{}'", partial.string()));
  std::error_code ec;
  std::filesystem::rename(partial, path, ec);
  if (ec)
    throw std::runtime_error(fmt::format("cannot rename '{}': {}", partial.string(), ec.message()));
}

cv::Mat trajectory_plot(const RunResult &r, cv::Size size) {
  cv::Mat image(size, CV_8UC3, cv::Scalar(255, 255, 255));
  const bool three = r.series.axes.size() == 3;
  // Ranges from the truth and the measurements: a predictor far off leaves
  // the box (clipped) instead of flattening the track.
  const cv::Rect area =
      legend_beside(image, {0, 0, size.width, size.height}, legend_entries(r, true));
  if (three) {
    view(image, {area.x, area.y, area.width / 2, area.height}, r, 0, 1,
         fmt::format("{}: top view", r.scenario), true);
    view(image, {area.x + area.width / 2, area.y, area.width - area.width / 2, area.height}, r, 0,
         2, "side view");
  } else {
    view(image, area, r, -1, 0, fmt::format("{}", r.scenario));
  }
  return image;
}

cv::Mat error_plot(const RunResult &r, cv::Size size, ErrorScale scale) {
  cv::Mat image(size, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto &s = r.series;
  const int d = static_cast<int>(s.axes.size());
  const cv::Rect area =
      legend_beside(image, {0, 0, size.width, size.height}, legend_entries(r, false));
  for (int a = 0; a < d; ++a) {
    std::vector<std::vector<double>> errors;
    std::vector<std::vector<bool>> valid;
    std::vector<double> p99; // each predictor's 99th percentile |e|
    for (const auto &run : r.predictors) {
      std::vector<double> e(s.size(), 0.0), magnitudes;
      std::vector<bool> ok(s.size(), false);
      for (std::size_t k = 0; k < s.size(); ++k)
        if (run.next().predicted[k] && s.truth_valid[k] &&
            std::isfinite(run.next().prediction(k, a))) {
          e[k] = run.next().prediction(k, a) - s.truth(k, a);
          ok[k] = true;
          magnitudes.push_back(std::abs(e[k]));
        }
      std::sort(magnitudes.begin(), magnitudes.end());
      p99.push_back(
          magnitudes.empty()
              ? 0.0
              : magnitudes[std::min(magnitudes.size() - 1, magnitudes.size() * 99 / 100)]);
      errors.push_back(std::move(e));
      valid.push_back(std::move(ok));
    }
    // robust: +-the largest p99 among predictors within 10x of the median
    // p99; a predictor beyond is clipped at the edge and named in the title.
    std::vector<double> sorted = p99;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted.empty() ? 1.0 : sorted[sorted.size() / 2];
    double limit = 0;
    std::string clipped;
    for (std::size_t p = 0; p < p99.size(); ++p) {
      if (scale == ErrorScale::full || p99[p] <= 10 * std::max(median, 1e-12))
        limit = std::max(limit, p99[p]);
      else
        clipped += (clipped.empty() ? "" : ", ") + r.predictors[p].name;
    }
    if (scale == ErrorScale::full)
      for (std::size_t p = 0; p < errors.size(); ++p)
        for (std::size_t k = 0; k < s.size(); ++k)
          if (valid[p][k])
            limit = std::max(limit, std::abs(errors[p][k]));
    limit = limit > 0 ? 1.1 * limit : 1.0;
    const int h = area.height / d;
    const Axes axes({area.x, area.y + a * h, area.width, h}, data_range(s.t), {-limit, limit});
    std::string title =
        a == 0 ? fmt::format("{}: prediction error of the next sample", r.scenario) : std::string();
    if (!clipped.empty())
      title += (title.empty() ? "" : "; ") + ("clipped at the edge: " + clipped);
    axes.frame(image, title, a == d - 1 ? "t (s)" : "", fmt::format("error {} (m)", s.axes[a]));
    for (std::size_t p = 0; p < errors.size(); ++p) {
      std::vector<double> e = errors[p];
      for (double &v : e)
        v = std::clamp(v, -limit, limit);
      axes.line(image, s.t, e, predictor_colour(p), 1, &valid[p]);
    }
  }
  return image;
}

cv::Mat error_plot(const RunResult &r, cv::Size size) {
  return error_plot(r, size, ErrorScale::robust);
}

cv::Mat block_mae_plot(const RunResult &r, cv::Size size) {
  cv::Mat image(size, CV_8UC3, cv::Scalar(255, 255, 255));
  std::size_t blocks = 0;
  std::vector<double> all;
  for (const auto &run : r.predictors) {
    blocks = std::max(blocks, run.next().against_truth.block_mae_3d.size());
    for (double v : run.next().against_truth.block_mae_3d)
      if (v > 0)
        all.push_back(std::log10(v));
  }
  const cv::Rect area =
      legend_beside(image, {0, 0, size.width, size.height}, legend_entries(r, false));
  const Range yr = data_range(all);
  const Axes axes(area, {0.5, std::max<double>(1.5, blocks + 0.5)}, yr);
  Axes::Ticks x_ticks;
  const auto xt = nice_ticks(1, std::max<double>(1, blocks), 8);
  for (double t : xt)
    if (t == std::floor(t))
      x_ticks.emplace_back(t, fmt::format("{:g}", t));
  axes.frame(image,
             fmt::format("{}: {} MAE per block of {} samples", r.scenario,
                         norm_name(r.series.axes), r.resolved.metrics.options.block),
             "block", "MAE (m, log scale)", x_ticks, log10_ticks(yr.lo, yr.hi));
  for (std::size_t p = 0; p < r.predictors.size(); ++p) {
    std::vector<double> x, y;
    for (std::size_t b = 0; b < r.predictors[p].next().against_truth.block_mae_3d.size(); ++b) {
      const double v = r.predictors[p].next().against_truth.block_mae_3d[b];
      x.push_back(b + 1.0);
      y.push_back(v > 0 ? std::log10(v) : NAN);
    }
    axes.line(image, x, y, predictor_colour(p), 2);
    axes.points(image, x, y, predictor_colour(p), 3);
  }
  return image;
}

// Horizontal bars: each predictor's name on its row, the median (full
// colour) and the p95 (darker) step time on a log axis in microseconds.
cv::Mat step_time_plot(const RunResult &r, cv::Size size) {
  cv::Mat image(size, CV_8UC3, cv::Scalar(255, 255, 255));
  std::vector<double> values;
  int names = 0;
  for (const auto &run : r.predictors) {
    values.push_back(std::log10(std::max(run.step_time.median, 1e-3)));
    values.push_back(std::log10(std::max(run.step_time.p95, 1e-3)));
    names = std::max(names, text_width(run.name, 0.42));
  }
  names = std::min(names, size.width / 4);
  Range xr = data_range(values);
  xr.lo = std::floor(xr.lo);
  xr.hi = std::ceil(xr.hi + 0.3); // room for the value labels
  const double n = static_cast<double>(r.predictors.size());
  const cv::Rect area(names - 50, 0, size.width - names + 50, size.height - 10);
  const Axes axes(area, xr, {0.0, n});
  Axes::Ticks y_ticks; // none: the names label the rows
  axes.frame(image, fmt::format("{}: wall time of a step, median and p95", r.scenario),
             "step time (us, log scale)", "", log10_ticks(xr.lo, xr.hi), y_ticks);
  auto label = [](double us) {
    return us >= 1000 ? fmt::format("{:.3g} ms", us / 1000) : fmt::format("{:.3g} us", us);
  };
  for (std::size_t p = 0; p < r.predictors.size(); ++p) {
    const auto &st = r.predictors[p].step_time;
    const double row = n - p - 0.5; // first predictor on top
    const auto bar = [&](double value, double offset, const cv::Scalar &colour) {
      const auto a = axes.to_pixel(xr.lo, row + offset + 0.17),
                 b = axes.to_pixel(std::log10(std::max(value, 1e-3)), row + offset - 0.17);
      cv::rectangle(image, cv::Point(static_cast<int>(a.x), static_cast<int>(a.y)),
                    cv::Point(static_cast<int>(b.x), static_cast<int>(b.y)), colour, cv::FILLED);
      draw_text(image, label(value), {static_cast<int>(b.x) + 4, static_cast<int>(b.y) - 1}, 0.38,
                cv::Scalar(40, 40, 40));
    };
    bar(st.median, 0.2, predictor_colour(p));
    bar(st.p95, -0.2, predictor_colour(p) * 0.6);
    const std::string name = fit_text(r.predictors[p].name, names, 0.42);
    const auto at = axes.to_pixel(xr.lo, row);
    draw_text(image, name, {axes.box().x - 8 - text_width(name, 0.42), static_cast<int>(at.y) + 5},
              0.42, cv::Scalar(40, 40, 40));
  }
  const cv::Point key(axes.box().x + axes.box().width - 170, axes.box().y - 6);
  cv::rectangle(image, key + cv::Point(0, -9), key + cv::Point(14, 0), cv::Scalar(120, 120, 120),
                cv::FILLED);
  draw_text(image, "median", key + cv::Point(18, 0), 0.4, cv::Scalar(40, 40, 40));
  cv::rectangle(image, key + cv::Point(80, -9), key + cv::Point(94, 0), cv::Scalar(72, 72, 72),
                cv::FILLED);
  draw_text(image, "p95", key + cv::Point(98, 0), 0.4, cv::Scalar(40, 40, 40));
  return image;
}

std::vector<std::filesystem::path> write_run_plots(const RunResult &r,
                                                   const std::filesystem::path &dir) {
  return write_run_plots(r, dir, ErrorScale::robust);
}

std::vector<std::filesystem::path>
write_run_plots(const RunResult &r, const std::filesystem::path &dir, ErrorScale error_scale) {
  std::vector<std::filesystem::path> files = {dir / "trajectory.png", dir / "errors.png",
                                              dir / "block_mae.png", dir / "step_time.png"};
  write_png(files[0], trajectory_plot(r));
  write_png(files[1], error_plot(r, {1400, 900}, error_scale));
  write_png(files[2], block_mae_plot(r));
  write_png(files[3], step_time_plot(r));
  if (r.horizons.size() > 1) {
    files.push_back(dir / "horizon_errors.png");
    write_png(files.back(), horizon_error_plot(r));
  }
  bool consistency = false;
  for (const auto &p : r.predictors)
    consistency = consistency || p.next().consistency.has_value();
  if (consistency) {
    files.push_back(dir / "nees.png");
    write_png(files.back(), nees_plot(r));
  }
  if (std::any_of(r.predictors.begin(), r.predictors.end(),
                  [](const scenarios::PredictorRun &p) { return p.has_components(); })) {
    files.push_back(dir / "weights.png");
    write_png(files.back(), component_weight_plot(r));
  }
  return files;
}

} // namespace chaostrack::render
