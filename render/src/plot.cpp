#include "chaostrack/render/plot.hpp"

#include <opencv2/imgproc.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace chaostrack::render {
namespace {
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
const cv::Scalar kInk(40, 40, 40), kGrid(225, 225, 225);
} // namespace

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi) || target < 2)
    return {lo};
  const double raw = (hi - lo) / (target - 1);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * magnitude >= raw) {
      step = m * magnitude;
      break;
    }
  std::vector<double> ticks;
  for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * step; t += step)
    ticks.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  return ticks;
}

Range data_range(const std::vector<double> &values, const std::vector<bool> *valid) {
  double lo = INFINITY, hi = -INFINITY;
  for (std::size_t i = 0; i < values.size(); ++i)
    if ((!valid || (*valid)[i]) && std::isfinite(values[i])) {
      lo = std::min(lo, values[i]);
      hi = std::max(hi, values[i]);
    }
  if (!(lo <= hi))
    return {0, 1};
  const double pad = hi > lo ? 0.05 * (hi - lo) : std::max(1.0, std::abs(lo) * 0.05);
  return {lo - pad, hi + pad};
}

Range merge(Range a, Range b) { return {std::min(a.lo, b.lo), std::max(a.hi, b.hi)}; }

cv::Scalar truth_colour() { return {0, 0, 0}; }
cv::Scalar measurement_colour() { return {150, 150, 150}; }
cv::Scalar predictor_colour(std::size_t i) {
  // Tableau 10 without its grey (the measurements' colour), then three dark
  // tones: 12 predictors apart, BGR.
  static const cv::Scalar palette[] = {{180, 119, 31},  {14, 127, 255},  {44, 160, 44},
                                       {40, 39, 214},   {189, 103, 148}, {75, 86, 140},
                                       {194, 119, 227}, {34, 189, 188},  {207, 190, 23},
                                       {0, 0, 128},     {128, 0, 0},     {0, 100, 60}};
  return palette[i % (sizeof(palette) / sizeof(palette[0]))];
}

std::string format_tick(double value, double step) {
  const int decimals = std::clamp(static_cast<int>(-std::floor(std::log10(step))), 0, 6);
  if (std::abs(value) >= 1e5 || (value != 0 && std::abs(value) < 1e-4))
    return fmt::format("{:.2g}", value);
  return fmt::format("{:.{}f}", value, decimals);
}

Axes::Axes(cv::Rect area, Range x, Range y) : area_(area), x_(x), y_(y) {
  if (!(x_.hi > x_.lo))
    x_ = {x_.lo - 1, x_.lo + 1};
  if (!(y_.hi > y_.lo))
    y_ = {y_.lo - 1, y_.lo + 1};
  const int left = 70, right = 15, top = 30, bottom = 45;
  box_ = cv::Rect(area.x + left, area.y + top, std::max(10, area.width - left - right),
                  std::max(10, area.height - top - bottom));
}

cv::Point2d Axes::to_pixel(double x, double y) const {
  const double px = box_.x + (x - x_.lo) / (x_.hi - x_.lo) * (box_.width - 1);
  const double py = box_.y + (y_.hi - y) / (y_.hi - y_.lo) * (box_.height - 1);
  return {px, py};
}

void Axes::frame(cv::Mat &image, const std::string &title, const std::string &x_label,
                 const std::string &y_label) const {
  const auto xt = nice_ticks(x_.lo, x_.hi), yt = nice_ticks(y_.lo, y_.hi);
  const double xs = xt.size() > 1 ? xt[1] - xt[0] : 1, ys = yt.size() > 1 ? yt[1] - yt[0] : 1;
  Ticks x, y;
  for (double t : xt)
    x.emplace_back(t, format_tick(t, xs));
  for (double t : yt)
    y.emplace_back(t, format_tick(t, ys));
  frame(image, title, x_label, y_label, x, y);
}

void Axes::frame(cv::Mat &image, const std::string &title, const std::string &x_label,
                 const std::string &y_label, const Ticks &xt, const Ticks &yt) const {
  for (const auto &[t, s] : xt) {
    const int px = static_cast<int>(std::lround(to_pixel(t, y_.lo).x));
    cv::line(image, {px, box_.y}, {px, box_.y + box_.height - 1}, kGrid, 1);
    int base = 0;
    const auto size = cv::getTextSize(s, kFont, 0.4, 1, &base);
    cv::putText(image, s, {px - size.width / 2, box_.y + box_.height + 16}, kFont, 0.4, kInk, 1,
                cv::LINE_AA);
  }
  for (const auto &[t, s] : yt) {
    const int py = static_cast<int>(std::lround(to_pixel(x_.lo, t).y));
    cv::line(image, {box_.x, py}, {box_.x + box_.width - 1, py}, kGrid, 1);
    int base = 0;
    const auto size = cv::getTextSize(s, kFont, 0.4, 1, &base);
    cv::putText(image, s, {box_.x - size.width - 6, py + 4}, kFont, 0.4, kInk, 1, cv::LINE_AA);
  }
  cv::rectangle(image, box_, kInk, 1);
  cv::putText(image, title, {box_.x, area_.y + 20}, kFont, 0.55, kInk, 1, cv::LINE_AA);
  int base = 0;
  const auto xl = cv::getTextSize(x_label, kFont, 0.45, 1, &base);
  cv::putText(image, x_label, {box_.x + box_.width / 2 - xl.width / 2, box_.y + box_.height + 36},
              kFont, 0.45, kInk, 1, cv::LINE_AA);
  cv::putText(image, y_label, {area_.x + 4, box_.y - 8}, kFont, 0.45, kInk, 1, cv::LINE_AA);
}

void Axes::band(cv::Mat &image, const std::vector<double> &x, const std::vector<double> &lo,
                const std::vector<double> &hi, const cv::Scalar &colour, double alpha) const {
  std::vector<cv::Point> polygon;
  const auto add = [&](std::size_t i, const std::vector<double> &y) {
    if (std::isfinite(x[i]) && std::isfinite(y[i])) {
      const auto p = to_pixel(x[i], y[i]);
      polygon.emplace_back(static_cast<int>(std::lround(p.x)) - box_.x,
                           static_cast<int>(std::lround(p.y)) - box_.y);
    }
  };
  const std::size_t n = std::min({x.size(), lo.size(), hi.size()});
  for (std::size_t i = 0; i < n; ++i)
    add(i, hi);
  for (std::size_t i = n; i-- > 0;)
    add(i, lo);
  if (polygon.size() < 3)
    return;
  cv::Mat roi = image(box_);
  cv::Mat overlay = roi.clone();
  cv::fillPoly(overlay, std::vector<std::vector<cv::Point>>{polygon}, colour, cv::LINE_AA);
  cv::addWeighted(overlay, alpha, roi, 1 - alpha, 0, roi);
}

void Axes::line(cv::Mat &image, const std::vector<double> &x, const std::vector<double> &y,
                const cv::Scalar &colour, int thickness, const std::vector<bool> *valid,
                std::size_t count) const {
  const std::size_t n = std::min({x.size(), y.size(), count});
  std::vector<cv::Point> run;
  cv::Mat roi = image(box_); // drawing in the box clips at its edges
  const auto flush = [&] {
    if (run.size() > 1)
      cv::polylines(roi, run, false, colour, thickness, cv::LINE_AA, 0);
    run.clear();
  };
  for (std::size_t i = 0; i < n; ++i) {
    if ((valid && !(*valid)[i]) || !std::isfinite(x[i]) || !std::isfinite(y[i])) {
      flush();
      continue;
    }
    const auto p = to_pixel(x[i], y[i]);
    run.emplace_back(static_cast<int>(std::lround(p.x)) - box_.x,
                     static_cast<int>(std::lround(p.y)) - box_.y);
  }
  flush();
}

void Axes::points(cv::Mat &image, const std::vector<double> &x, const std::vector<double> &y,
                  const cv::Scalar &colour, int radius, const std::vector<bool> *valid,
                  std::size_t count) const {
  const std::size_t n = std::min({x.size(), y.size(), count});
  cv::Mat roi = image(box_);
  for (std::size_t i = 0; i < n; ++i) {
    if ((valid && !(*valid)[i]) || !std::isfinite(x[i]) || !std::isfinite(y[i]))
      continue;
    const auto p = to_pixel(x[i], y[i]);
    cv::circle(
        roi,
        {static_cast<int>(std::lround(p.x)) - box_.x, static_cast<int>(std::lround(p.y)) - box_.y},
        radius, colour, cv::FILLED, cv::LINE_AA);
  }
}

void Axes::bar(cv::Mat &image, double x_centre, double width, double value,
               const cv::Scalar &colour) const {
  const auto a = to_pixel(x_centre - width / 2, std::max(y_.lo, 0.0));
  const auto b = to_pixel(x_centre + width / 2, std::min(value, y_.hi));
  cv::Rect r(cv::Point(static_cast<int>(std::lround(a.x)), static_cast<int>(std::lround(a.y))),
             cv::Point(static_cast<int>(std::lround(b.x)), static_cast<int>(std::lround(b.y))));
  cv::rectangle(image, r & box_, colour, cv::FILLED);
}

void legend(cv::Mat &image, cv::Point top_left,
            const std::vector<std::pair<std::string, cv::Scalar>> &entries) {
  int y = top_left.y;
  int width = 0;
  for (const auto &[name, colour] : entries) {
    int base = 0;
    width = std::max(width, cv::getTextSize(name, kFont, 0.42, 1, &base).width);
  }
  cv::rectangle(image, {top_left.x - 6, top_left.y - 14},
                {top_left.x + width + 36, top_left.y + 18 * static_cast<int>(entries.size()) - 8},
                {255, 255, 255}, cv::FILLED);
  for (const auto &[name, colour] : entries) {
    cv::line(image, {top_left.x, y - 4}, {top_left.x + 22, y - 4}, colour, 2, cv::LINE_AA);
    cv::putText(image, name, {top_left.x + 28, y}, kFont, 0.42, kInk, 1, cv::LINE_AA);
    y += 18;
  }
}

Axes::Ticks log10_ticks(double lo, double hi) {
  Axes::Ticks ticks;
  for (int k = static_cast<int>(std::ceil(lo)) - 1; k <= static_cast<int>(std::floor(hi)); ++k)
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = std::log10(m) + k;
      if (v >= lo && v <= hi && (m == 1.0 || hi - lo < 3))
        ticks.emplace_back(v, fmt::format("{:g}", m * std::pow(10.0, k)));
    }
  return ticks;
}

} // namespace chaostrack::render
