#include "chaostrack/render/video_frames.hpp"
#include "chaostrack/render/run_render.hpp"

#include "series.hpp"

#include <opencv2/imgproc.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace chaostrack::render {
namespace {

using detail::column;
const cv::Scalar kInk(40, 40, 40), kTrack(215, 215, 215), kWhite(255, 255, 255);
constexpr double kPi = 3.14159265358979323846;

// The smallest 1, 2, 5 x 10^k at or above v.
double nice_up(double v) {
  const double m = std::pow(10.0, std::floor(std::log10(v)));
  for (double f : {1.0, 2.0, 5.0, 10.0})
    if (f * m >= v * (1 - 1e-12))
      return f * m;
  return 10 * m;
}

std::string metres(double v) {
  if (v >= 1000)
    return fmt::format("{:.3g} km", v / 1000);
  if (v >= 1 || v == 0)
    return fmt::format("{:.3g} m", v);
  if (v >= 0.01)
    return fmt::format("{:.3g} cm", v * 100);
  return fmt::format("{:.3g} mm", v * 1000);
}

// The 95 % region of a prediction: the x-y marginal's ellipse (chi2_2(0.95)
// = 5.991) mapped by `to_pixel`, or for one axis the interval +-1.96 sd.
template <class ToPixel>
void draw_ellipse(cv::Mat &frame, const ToPixel &to_pixel, double px, double py,
                  const Eigen::RowVectorXd &covariance, bool planar, std::size_t d,
                  const cv::Scalar &colour) {
  if (!planar) {
    const double r = 1.96 * std::sqrt(std::max(covariance[0], 0.0));
    cv::line(frame, to_pixel(px, py - r), to_pixel(px, py + r), colour, 1, cv::LINE_AA);
    return;
  }
  const double a = covariance[0], b = covariance[1], c = covariance[d + 1]; // P00, P10, P11
  const double mean = (a + c) / 2, spread = std::hypot((a - c) / 2, b);
  const double l1 = std::max(mean + spread, 0.0), l2 = std::max(mean - spread, 0.0);
  const double angle = 0.5 * std::atan2(2 * b, a - c), k = std::sqrt(5.991464547107979);
  std::vector<cv::Point> outline;
  for (int i = 0; i < 48; ++i) {
    const double th = 2 * kPi * i / 48;
    const double u = k * std::sqrt(l1) * std::cos(th), v = k * std::sqrt(l2) * std::sin(th);
    const cv::Point2d q = to_pixel(px + u * std::cos(angle) - v * std::sin(angle),
                                   py + u * std::sin(angle) + v * std::cos(angle));
    if (std::abs(q.x) > 1e6 || std::abs(q.y) > 1e6)
      return; // far outside: nothing to see
    outline.emplace_back(static_cast<int>(std::lround(q.x)), static_cast<int>(std::lround(q.y)));
  }
  cv::polylines(frame, outline, true, colour, 1, cv::LINE_AA);
}

cv::Point rounded(const cv::Point2d &p) {
  return {static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))};
}

} // namespace

cv::Point2d VideoFrames::FollowWindow::to_pixel(double x, double y) const {
  const double cx = box.x + 0.5 * (box.width - 1), cy = box.y + 0.5 * (box.height - 1);
  return {cx + (x - centre_x) * pixels_per_metre, cy - (y - centre_y) * pixels_per_metre};
}

VideoFrames::VideoFrames(const scenarios::RunResult &r, cv::Size size)
    : result_(r), size_(size), planar_(r.series.axes.size() >= 2) {
  const auto &s = r.series;
  const int w = size.width, h = size.height, top = h * 60 / 100;
  text_scale_ = std::clamp(0.45 * h / 720.0, 0.33, 0.7);
  layout_.overview = {0, 0, w / 2, top};
  layout_.follow = {w / 2, 0, w - w / 2, top};
  if (planar_) {
    layout_.side = {0, top, w / 3, h - top};
    layout_.trace = {w / 3, top, w / 3, h - top};
    layout_.rmse = {2 * (w / 3), top, w - 2 * (w / 3), h - top};
  } else {
    layout_.trace = {0, top, w / 2, h - top};
    layout_.rmse = {w / 2, top, w - w / 2, h - top};
  }
  // Components' weights under the RMSE list, which keeps the height it
  // needs in one column (or two); no room for two rows: no weights.
  std::size_t weight_rows = 0;
  for (const auto &p : r.predictors)
    if (p.has_components())
      weight_rows += 1 + p.component_labels.size();
  if (weight_rows > 0) {
    const int band = layout_.rmse.height, row = row_height();
    const int P = static_cast<int>(r.predictors.size());
    int list = 34 + row * P;
    if (list > band * 3 / 5)
      list = 34 + row * ((P + 1) / 2);
    list = std::max(list, band / 3);
    if (band - list >= 2 * row + 8) {
      layout_.weights = {layout_.rmse.x, layout_.rmse.y + list, layout_.rmse.width, band - list};
      layout_.rmse.height = list;
    }
  }
  // The overview: top view x-y at equal aspect (a circle is round), or x(t).
  const auto xs = planar_ ? column(s.truth, 0) : s.t, ys = column(s.truth, planar_ ? 1 : 0);
  Range xr = data_range(xs, &s.truth_valid), yr = data_range(ys, &s.truth_valid);
  if (planar_) {
    xr = merge(xr, data_range(column(s.measured, 0), &s.measured_valid));
    yr = merge(yr, data_range(column(s.measured, 1), &s.measured_valid));
    equal_aspect(xr, yr, Axes(layout_.overview, xr, yr).box());
  }
  overview_.emplace(layout_.overview, xr, yr);
  background_ = cv::Mat(size, CV_8UC3, kWhite);
  overview_->frame(background_, fmt::format("{}{}", r.scenario, planar_ ? ": top view" : ""),
                   planar_ ? s.axes[0] + " (m)" : "t (s)",
                   planar_ ? s.axes[1] + " (m)" : s.axes[0]);
  overview_->line(background_, xs, ys, kTrack, 1, &s.truth_valid);
  if (planar_) { // the side view: altitude against time
    const auto z = column(s.truth, 2);
    side_.emplace(
        layout_.side, Range{s.t.front(), s.t.back()},
        merge(data_range(z, &s.truth_valid), data_range(column(s.measured, 2), &s.measured_valid)));
    side_->frame(background_, "side view: altitude", "t (s)", s.axes[2] + " (m)");
    side_->line(background_, s.t, z, kTrack, 1, &s.truth_valid);
  }
  layer_ = background_.clone();

  const std::size_t P = r.predictors.size();
  error_.assign(P, std::vector<double>(s.size(), NAN));
  running_rmse_.assign(P, std::vector<double>(s.size(), NAN));
  std::vector<double> logs;
  for (std::size_t p = 0; p < P; ++p) {
    const auto &next = r.predictors[p].next();
    double sum = 0;
    long n = 0;
    for (std::size_t k = 0; k < s.size(); ++k) {
      if (next.predicted[k] && s.truth_valid[k]) {
        const double e = (next.prediction.row(k) - s.truth.row(k)).norm();
        if (std::isfinite(e)) {
          error_[p][k] = e;
          logs.push_back(std::log10(std::max(e, 1e-9)));
          // The RMSE list is the metrics' 3-D RMSE so far: the warm-up is
          // traced, not scored.
          if (k >= static_cast<std::size_t>(next.first_scored)) {
            sum += e * e;
            ++n;
          }
        }
      }
      if (n)
        running_rmse_[p][k] = std::sqrt(sum / n);
    }
  }
  error_range_ = data_range(logs);
}

VideoFrames::FollowWindow VideoFrames::follow_window(std::size_t k) const {
  const auto &s = result_.series;
  const std::size_t n = target(k);
  FollowWindow f;
  f.centre_x = planar_ ? s.truth(n, 0) : s.t[n];
  f.centre_y = s.truth(n, planar_ ? 1 : 0);
  double miss = 0;
  for (const auto &p : result_.predictors)
    if (n == k + 1 && p.next().predicted[n]) {
      const auto &row = p.next().prediction.row(n);
      const double d = planar_ ? std::hypot(row[0] - s.truth(n, 0), row[1] - s.truth(n, 1))
                               : std::abs(row[0] - s.truth(n, 0));
      if (std::isfinite(d))
        miss = std::max(miss, d);
    }
  f.half_width = nice_up(std::max(miss / 0.6, 0.05));
  const Axes axes(layout_.follow, {0, 1}, {0, 1}); // its plot box
  const int side = std::min(axes.box().width, axes.box().height);
  f.box = {axes.box().x + (axes.box().width - side) / 2, axes.box().y, side, side};
  f.pixels_per_metre = 0.5 * (side - 1) / f.half_width;
  return f;
}

void VideoFrames::draw(std::size_t k, cv::Mat &frame) {
  frame.create(size_, CV_8UC3);
  advance_layer(k);
  layer_.copyTo(frame);
  draw_overview(frame, k);
  draw_follow(frame, k);
  if (planar_)
    draw_side(frame, k);
  draw_trace(frame, k);
  draw_rmse(frame, k);
  if (!layout_.weights.empty())
    draw_weights(frame, k);
}

// The true track up to sample k, in the overview and the side view.
void VideoFrames::advance_layer(std::size_t k) {
  const auto &s = result_.series;
  const auto &ax = *overview_;
  auto point = [&](std::size_t i) {
    return ax.to_pixel(planar_ ? s.truth(i, 0) : s.t[i], s.truth(i, planar_ ? 1 : 0));
  };
  if (k < layer_upto_) { // drawn out of order (a test): start again
    background_.copyTo(layer_);
    layer_upto_ = 0;
  }
  for (; layer_upto_ < k; ++layer_upto_) {
    const std::size_t i = layer_upto_;
    if (!s.truth_valid[i] || !s.truth_valid[i + 1])
      continue;
    cv::line(layer_, point(i), point(i + 1), truth_colour(), 2, cv::LINE_AA);
    if (side_)
      side_->line(layer_, {s.t[i], s.t[i + 1]}, {s.truth(i, 2), s.truth(i + 1, 2)}, truth_colour(),
                  2);
  }
}

void VideoFrames::draw_overview(cv::Mat &frame, std::size_t k) const {
  const auto &s = result_.series;
  const auto &ax = *overview_;
  auto point = [&](std::size_t i) {
    return ax.to_pixel(planar_ ? s.truth(i, 0) : s.t[i], s.truth(i, planar_ ? 1 : 0));
  };
  cv::Mat panel = frame(ax.box());
  const cv::Point2d origin(ax.box().x, ax.box().y);
  const std::size_t first = k >= 30 ? k - 30 : 0; // the last 30 measurements
  for (std::size_t i = first; i <= k; ++i)
    if (s.measured_valid[i])
      cv::circle(
          panel,
          rounded(ax.to_pixel(planar_ ? s.measured(i, 0) : s.t[i], s.measured(i, planar_ ? 1 : 0)) -
                  origin),
          2, measurement_colour(), cv::FILLED, cv::LINE_AA);
  if (s.truth_valid[k])
    cv::circle(panel, rounded(point(k) - origin), 6, truth_colour(), 2, cv::LINE_AA);
  if (planar_) { // where the follow view looks
    const auto f = follow_window(k);
    const cv::Point2d a = ax.to_pixel(f.centre_x - f.half_width, f.centre_y + f.half_width),
                      b = ax.to_pixel(f.centre_x + f.half_width, f.centre_y - f.half_width);
    cv::rectangle(panel, rounded(a - origin) - cv::Point(2, 2),
                  rounded(b - origin) + cv::Point(2, 2), cv::Scalar(0, 140, 255), 1);
  }
}

void VideoFrames::draw_follow(cv::Mat &frame, std::size_t k) const {
  const auto &s = result_.series;
  const auto f = follow_window(k);
  const std::size_t n = target(k);
  const int w = planar_ ? 1 : 0; // the vertical axis's column
  cv::rectangle(frame, layout_.follow, kWhite, cv::FILLED);
  const std::string title =
      fit_text(fmt::format("follow view: the next sample (t = {:.1f} s)", s.t[n]),
               layout_.follow.width - 8, 0.55);
  draw_text(frame, title,
            {layout_.follow.x + layout_.follow.width / 2 - text_width(title, 0.55) / 2, 20}, 0.55,
            kInk);
  cv::Mat panel = frame(f.box);
  const cv::Point2d origin(f.box.x, f.box.y);
  auto at = [&](double x, double y) { return f.to_pixel(x, y) - origin; };
  auto xy = [&](const Eigen::MatrixXd &m, std::size_t i) {
    return planar_ ? std::pair<double, double>(m(i, 0), m(i, 1))
                   : std::pair<double, double>(s.t[i], m(i, 0));
  };
  // Grid lines at the scale bar's step, then the truth's recent track.
  const double step = nice_up(f.half_width / 2.5);
  for (double g = -std::floor(f.half_width / step) * step; g <= f.half_width; g += step) {
    const cv::Point2d gx = at(f.centre_x + g, f.centre_y), gy = at(f.centre_x, f.centre_y + g);
    cv::line(panel, {static_cast<int>(gx.x), 0}, {static_cast<int>(gx.x), panel.rows}, kTrack, 1);
    cv::line(panel, {0, static_cast<int>(gy.y)}, {panel.cols, static_cast<int>(gy.y)}, kTrack, 1);
  }
  const std::size_t first = k >= 30 ? k - 30 : 0;
  for (std::size_t i = first; i < n; ++i)
    if (s.truth_valid[i] && s.truth_valid[i + 1]) {
      const auto [x0, y0] = xy(s.truth, i);
      const auto [x1, y1] = xy(s.truth, i + 1);
      const auto a = at(x0, y0), b = at(x1, y1);
      if (std::max({std::abs(a.x), std::abs(a.y), std::abs(b.x), std::abs(b.y)}) < 1e6)
        cv::line(panel, rounded(a), rounded(b), truth_colour(), 1, cv::LINE_AA);
    }
  for (std::size_t i = first; i <= k; ++i)
    if (s.measured_valid[i]) {
      const auto [x, y] = xy(s.measured, i);
      const auto q = at(x, y);
      if (std::abs(q.x) < 1e6 && std::abs(q.y) < 1e6)
        cv::circle(panel, rounded(q), 3, measurement_colour(), cv::FILLED, cv::LINE_AA);
    }
  const auto [tx, ty] = xy(s.truth, n);
  const cv::Point truth = rounded(at(tx, ty));
  for (std::size_t p = 0; p < result_.predictors.size() && n == k + 1; ++p) {
    const auto &next = result_.predictors[p].next();
    if (!next.predicted[n])
      continue;
    const double px = planar_ ? next.prediction(n, 0) : s.t[n], py = next.prediction(n, w);
    if (!std::isfinite(px) || !std::isfinite(py))
      continue;
    const cv::Point q = rounded(at(px, py));
    cv::line(panel, q, truth, predictor_colour(p), 1, cv::LINE_AA);
    cv::circle(panel, q, 5, predictor_colour(p), cv::FILLED, cv::LINE_AA);
    if (!next.covariance_valid.empty() && next.covariance_valid[n])
      draw_ellipse(panel, at, px, py, next.covariance.row(n), planar_, s.axes.size(),
                   predictor_colour(p));
  }
  cv::circle(panel, truth, 8, truth_colour(), 2, cv::LINE_AA);
  cv::drawMarker(panel, truth, truth_colour(), cv::MARKER_CROSS, 10, 1, cv::LINE_AA);
  cv::rectangle(frame, f.box, kInk, 1);
  // The scale bar, bottom left inside the box.
  const int bar = static_cast<int>(std::lround(step * f.pixels_per_metre));
  const cv::Point b0(f.box.x + 12, f.box.y + f.box.height - 14);
  cv::rectangle(frame, b0 - cv::Point(6, 22), b0 + cv::Point(bar + 8, 6), kWhite, cv::FILLED);
  cv::line(frame, b0, b0 + cv::Point(bar, 0), kInk, 3);
  draw_text(frame, metres(step), b0 + cv::Point(0, -8), text_scale_, kInk);
  const std::string axes_text =
      planar_ ? fmt::format("{} right, {} up; grid {}", s.axes[0], s.axes[1], metres(step))
              : fmt::format("t across, {} up", s.axes[0]);
  draw_text(
      frame,
      fit_text(axes_text, layout_.follow.width - (f.box.x - layout_.follow.x) - 8, text_scale_),
      {f.box.x, f.box.y + f.box.height + 18}, text_scale_, kInk);
}

void VideoFrames::draw_side(cv::Mat &frame, std::size_t k) const {
  const auto &s = result_.series;
  const auto &ax = *side_; // its axes and the track so far are on the layer
  const std::size_t n = target(k);
  if (s.truth_valid[k])
    cv::circle(frame, rounded(ax.to_pixel(s.t[k], s.truth(k, 2))), 5, truth_colour(), 2,
               cv::LINE_AA);
  for (std::size_t p = 0; p < result_.predictors.size() && n == k + 1; ++p) {
    const auto &next = result_.predictors[p].next();
    if (next.predicted[n] && std::isfinite(next.prediction(n, 2))) {
      const auto q = ax.to_pixel(s.t[n], next.prediction(n, 2));
      if (ax.box().contains(rounded(q)))
        cv::circle(frame, rounded(q), 3, predictor_colour(p), cv::FILLED, cv::LINE_AA);
    }
  }
}

void VideoFrames::draw_trace(cv::Mat &frame, std::size_t k) const {
  const auto &s = result_.series;
  cv::rectangle(frame, layout_.trace, kWhite, cv::FILLED);
  const int span = 100;
  const double dt = s.size() > 1 ? (s.t.back() - s.t.front()) / (s.size() - 1) : 1.0;
  const double t_hi = s.t[k], t_lo = t_hi - span * dt;
  const Axes trace(layout_.trace, {t_lo, t_hi + 1e-9}, error_range_);
  Axes::Ticks x_ticks;
  const auto ticks = nice_ticks(t_lo, t_hi, 5);
  const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : 1;
  for (double tt : ticks)
    x_ticks.emplace_back(tt, format_tick(tt, step));
  trace.frame(frame, fmt::format("{} error of the next sample", norm_name(result_.series.axes)),
              "t (s)", "error (m)", x_ticks,
              log10_ticks(error_range_.lo, error_range_.hi));
  const std::size_t from = k > static_cast<std::size_t>(span) ? k - span - 1 : 0;
  std::vector<double> t(s.t.begin() + from, s.t.begin() + k + 1), e(t.size());
  for (std::size_t p = 0; p < error_.size(); ++p) {
    for (std::size_t i = 0; i < t.size(); ++i) {
      const double v = error_[p][from + i];
      e[i] = std::isfinite(v) ? std::log10(std::max(v, 1e-9)) : NAN;
    }
    trace.line(frame, t, e, predictor_colour(p), 1);
  }
}

void VideoFrames::draw_rmse(cv::Mat &frame, std::size_t k) const {
  const cv::Rect &area = layout_.rmse;
  cv::rectangle(frame, area, kWhite, cv::FILLED);
  const double scale = text_scale_;
  const int row = row_height();
  const std::string head = fit_text(
      fmt::format("running {} RMSE, t = {:.1f} s", norm_name(result_.series.axes),
                  result_.series.t[k]),
      area.width - 16, scale);
  draw_text(frame, head, {area.x + 8, area.y + 20}, scale, kInk);
  const std::size_t P = result_.predictors.size();
  const int rows_fit = std::max(1, (area.height - 34) / row);
  const int columns = static_cast<int>((P + rows_fit - 1) / rows_fit);
  const int rows = static_cast<int>((P + columns - 1) / std::max(columns, 1));
  const int column_width = (area.width - 8) / std::max(columns, 1);
  for (std::size_t p = 0; p < P; ++p) {
    const int c = static_cast<int>(p) / rows, r = static_cast<int>(p) % rows;
    const int x = area.x + 8 + c * column_width, y = area.y + 24 + (r + 1) * row;
    cv::line(frame, {x, y - 5}, {x + 16, y - 5}, predictor_colour(p), 3);
    const double v = running_rmse_[p][k];
    const std::string text =
        result_.predictors[p].name + ": " + (std::isfinite(v) ? metres(v) : std::string("-"));
    // The value matters more than the whole name: shorten the name first.
    std::string shown = fit_text(text, column_width - 26, scale);
    if (shown != text && std::isfinite(v)) {
      const std::string value = ": " + metres(v);
      shown = fit_text(result_.predictors[p].name, column_width - 26 - text_width(value, scale),
                       scale) +
              value;
    }
    draw_text(frame, shown, {x + 20, y}, scale, kInk);
  }
}

int VideoFrames::row_height() const {
  return static_cast<int>(std::lround(28 * text_scale_ / 0.45 * 0.8));
}

// Per predictor with components: its name, then a row per component: the
// label, a bar as long as the weight and the weight in percent. Rows that do
// not fit one column go on in the next (each at least 200 px wide, as a
// mixture's default members need at 1280 x 720); those that fit in none are
// left out, and the last row says how many.
void VideoFrames::draw_weights(cv::Mat &frame, std::size_t k) const {
  const cv::Rect &area = layout_.weights;
  cv::rectangle(frame, area, kWhite, cv::FILLED);
  const double scale = text_scale_;
  const int row = row_height();
  std::vector<std::pair<std::size_t, int>> rows; // predictor, component (-1: its name)
  for (std::size_t p = 0; p < result_.predictors.size(); ++p)
    if (result_.predictors[p].has_components()) {
      rows.emplace_back(p, -1);
      for (std::size_t c = 0; c < result_.predictors[p].component_labels.size(); ++c)
        rows.emplace_back(p, static_cast<int>(c));
    }
  const std::size_t per_column = static_cast<std::size_t>(std::max(1, (area.height - 4) / row));
  const std::size_t most_columns = static_cast<std::size_t>(std::max(1, (area.width - 16) / 200));
  const std::size_t columns =
      std::min(most_columns, std::max<std::size_t>(1, (rows.size() + per_column - 1) / per_column));
  const std::size_t fit = per_column * columns;
  const std::size_t shown = rows.size() <= fit ? rows.size() : fit - 1;
  const int column_width = (area.width - 16) / static_cast<int>(columns);
  const int width = column_width - (columns > 1 ? 12 : 0);
  const int label_width = width * 2 / 5, value_width = text_width("100%", scale) + 6;
  const int bar_width = std::max(4, width - label_width - 6 - value_width);
  for (std::size_t i = 0; i < shown; ++i) {
    const int x = area.x + 8 + static_cast<int>(i / per_column) * column_width;
    const int y = area.y + static_cast<int>(i % per_column + 1) * row;
    const int bar_x = x + label_width + 6;
    const auto [p, c] = rows[i];
    const auto &run = result_.predictors[p];
    if (c < 0) {
      cv::line(frame, {x, y - 5}, {x + 16, y - 5}, predictor_colour(p), 3);
      draw_text(frame, fit_text(run.name + ": weights", width - 20, scale), {x + 20, y}, scale,
                kInk);
      continue;
    }
    const auto &label = run.component_labels[static_cast<std::size_t>(c)];
    draw_text(frame, fit_text(label, label_width - 8, scale), {x + 8, y}, scale, kInk);
    const cv::Point corner(bar_x, y - row / 2 - 2);
    cv::rectangle(frame, corner, {bar_x + bar_width, y}, kTrack, 1);
    if (!run.component_weights_valid[k]) {
      draw_text(frame, "-", {bar_x + bar_width + 6, y}, scale, kInk);
      continue;
    }
    const double w = std::clamp(run.component_weights(static_cast<Eigen::Index>(k), c), 0.0, 1.0);
    const int filled = static_cast<int>(std::lround(w * bar_width));
    if (filled > 0)
      cv::rectangle(frame, corner, {bar_x + filled, y},
                    component_colour(result_, run, static_cast<std::size_t>(c)), cv::FILLED);
    draw_text(frame, fmt::format("{:.0f}%", 100 * w), {bar_x + bar_width + 6, y}, scale, kInk);
  }
  if (shown < rows.size()) {
    const int x = area.x + 8 + static_cast<int>(shown / per_column) * column_width;
    draw_text(frame, fmt::format("+{} more rows", rows.size() - shown),
              {x + 8, area.y + static_cast<int>(shown % per_column + 1) * row}, scale, kInk);
  }
}

} // namespace chaostrack::render
