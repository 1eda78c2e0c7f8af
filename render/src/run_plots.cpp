#include "chaostrack/render/plot.hpp"
#include "chaostrack/render/run_render.hpp"
#include "series.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <fmt/format.h>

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
void view(cv::Mat &image, cv::Rect area, const RunResult &r, int a, int b,
          const std::string &title) {
  const auto &s = r.series;
  const auto xs = a < 0 ? s.t : column(s.truth, a);
  const auto ys = column(s.truth, b);
  Range xr = data_range(xs, &s.truth_valid), yr = data_range(ys, &s.truth_valid);
  if (a >= 0)
    xr = merge(xr, data_range(column(s.measured, a), &s.measured_valid));
  yr = merge(yr, data_range(column(s.measured, b), &s.measured_valid));
  const Axes axes(area, xr, yr);
  axes.frame(image, title, a < 0 ? "t (s)" : s.axes[a], s.axes[b]);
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
  if (three) {
    view(image, {0, 0, size.width / 2, size.height}, r, 0, 1,
         fmt::format("{}: top view", r.scenario));
    view(image, {size.width / 2, 0, size.width - size.width / 2, size.height}, r, 0, 2,
         "side view");
  } else {
    view(image, {0, 0, size.width, size.height}, r, -1, 0, fmt::format("{}", r.scenario));
  }
  legend(image, {size.width - 220, 50}, legend_entries(r, true));
  return image;
}

cv::Mat error_plot(const RunResult &r, cv::Size size) {
  cv::Mat image(size, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto &s = r.series;
  const int d = static_cast<int>(s.axes.size());
  for (int a = 0; a < d; ++a) {
    std::vector<std::vector<double>> errors;
    std::vector<std::vector<bool>> valid;
    Range yr{0, 0};
    bool first = true;
    for (const auto &run : r.predictors) {
      std::vector<double> e(s.size(), 0.0);
      std::vector<bool> ok(s.size(), false);
      for (std::size_t k = 0; k < s.size(); ++k)
        if (run.next().predicted[k] && s.truth_valid[k]) {
          e[k] = run.next().prediction(k, a) - s.truth(k, a);
          ok[k] = true;
        }
      const Range range = data_range(e, &ok);
      yr = first ? range : merge(yr, range);
      first = false;
      errors.push_back(std::move(e));
      valid.push_back(std::move(ok));
    }
    const int h = size.height / d;
    const Axes axes({0, a * h, size.width, h}, data_range(s.t), yr);
    axes.frame(image, a == 0 ? fmt::format("{}: prediction error", r.scenario) : "", "t (s)",
               fmt::format("error {}", s.axes[a]));
    for (std::size_t p = 0; p < errors.size(); ++p)
      axes.line(image, s.t, errors[p], predictor_colour(p), 1, &valid[p]);
  }
  legend(image, {size.width - 220, 50}, legend_entries(r, false));
  return image;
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
  const Axes axes({0, 0, size.width, size.height}, {0.5, std::max<double>(1.5, blocks + 0.5)},
                  data_range(all));
  axes.frame(image, fmt::format("{}: MAE per block (log10)", r.scenario), "block", "log10 MAE");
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
  legend(image, {size.width - 220, 50}, legend_entries(r, false));
  return image;
}

cv::Mat step_time_plot(const RunResult &r, cv::Size size) {
  cv::Mat image(size, CV_8UC3, cv::Scalar(255, 255, 255));
  std::vector<double> values;
  for (const auto &run : r.predictors) {
    values.push_back(std::log10(std::max(run.step_time.median, 1e-3)));
    values.push_back(std::log10(std::max(run.step_time.p95, 1e-3)));
  }
  values.push_back(std::log10(1e-3));
  const double n = static_cast<double>(r.predictors.size());
  const Axes axes({0, 0, size.width, size.height}, {0.0, n + 1.0}, data_range(values));
  axes.frame(image, fmt::format("{}: step time (log10 us), median and p95", r.scenario),
             "predictor", "log10 us");
  const double lo = axes.y_range().lo;
  for (std::size_t p = 0; p < r.predictors.size(); ++p) {
    const auto &st = r.predictors[p].step_time;
    const double m = std::log10(std::max(st.median, 1e-3)) - lo;
    const double q = std::log10(std::max(st.p95, 1e-3)) - lo;
    // Bars from the bottom of the axis: shift so the bar height shows the value.
    Axes shifted({0, 0, size.width, size.height}, {0.0, n + 1.0}, {0.0, axes.y_range().hi - lo});
    shifted.bar(image, p + 0.85, 0.3, m, predictor_colour(p));
    shifted.bar(image, p + 1.15, 0.3, q, predictor_colour(p) * 0.6);
  }
  legend(image, {size.width - 220, 50}, legend_entries(r, false));
  return image;
}

std::vector<std::filesystem::path> write_run_plots(const RunResult &r,
                                                   const std::filesystem::path &dir) {
  std::vector<std::filesystem::path> files = {dir / "trajectory.png", dir / "errors.png",
                                              dir / "block_mae.png", dir / "step_time.png"};
  write_png(files[0], trajectory_plot(r));
  write_png(files[1], error_plot(r));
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
  return files;
}

} // namespace chaostrack::render
