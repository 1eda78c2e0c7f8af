#include "chaostrack/render/plot.hpp"

#include <opencv2/imgproc.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace chaostrack::render {
namespace {
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
const cv::Scalar kInk(40, 40, 40), kGrid(225, 225, 225);
thread_local TextBoxRecorder *recorder = nullptr;
} // namespace

TextBoxRecorder::TextBoxRecorder() : previous_(recorder) { recorder = this; }
TextBoxRecorder::~TextBoxRecorder() { recorder = previous_; }

cv::Rect draw_text(cv::Mat &image, const std::string &text, cv::Point origin, double scale,
                   const cv::Scalar &colour, int thickness) {
  int base = 0;
  const auto size = cv::getTextSize(text, kFont, scale, thickness, &base);
  cv::putText(image, text, origin, kFont, scale, colour, thickness, cv::LINE_AA);
  const cv::Rect box(origin.x, origin.y - size.height, size.width, size.height + base);
  if (recorder)
    recorder->add(box, text);
  return box;
}

cv::Rect draw_vertical_text(cv::Mat &image, const std::string &text, int x, int y_centre,
                            double scale, const cv::Scalar &colour) {
  int base = 0;
  const auto size = cv::getTextSize(text, kFont, scale, 1, &base);
  cv::Mat strip(size.height + base + 2, size.width + 2, image.type(), cv::Scalar::all(255));
  cv::putText(strip, text, {1, size.height + 1}, kFont, scale, colour, 1, cv::LINE_AA);
  cv::Mat turned;
  cv::rotate(strip, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
  cv::Rect box(x, y_centre - turned.rows / 2, turned.cols, turned.rows);
  box &= cv::Rect(0, 0, image.cols, image.rows);
  // Only the ink: where the strip is darker than white, keep the darker.
  cv::Mat target = image(box), source = turned(cv::Rect(0, 0, box.width, box.height));
  cv::min(target, source, target);
  if (recorder)
    recorder->add(box, text);
  return box;
}

int text_width(const std::string &text, double scale, int thickness) {
  int base = 0;
  return cv::getTextSize(text, kFont, scale, thickness, &base).width;
}

std::string fit_text(const std::string &text, int width, double scale, int thickness) {
  if (text_width(text, scale, thickness) <= width)
    return text;
  std::string t = text;
  while (!t.empty() && text_width(t + "..", scale, thickness) > width)
    t.pop_back();
  return t.empty() ? std::string() : t + "..";
}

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

void equal_aspect(Range &x, Range &y, const cv::Rect &box) {
  const double w = box.width - 1, h = box.height - 1; // as Axes::to_pixel spans them
  const double sx = (x.hi - x.lo) / w, sy = (y.hi - y.lo) / h;
  if (sx > sy) {
    const double half = 0.5 * sx * h, mid = 0.5 * (y.lo + y.hi);
    y = {mid - half, mid + half};
  } else {
    const double half = 0.5 * sy * w, mid = 0.5 * (x.lo + x.hi);
    x = {mid - half, mid + half};
  }
}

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
  const cv::Scalar minor_grid(242, 242, 242);
  cv::Rect last_label; // a label that would touch the previous one is left out
  auto room = [&](const cv::Rect &r) {
    const cv::Rect padded(r.x - 3, r.y - 2, r.width + 6, r.height + 4);
    if ((padded & last_label).area() > 0)
      return false;
    last_label = r;
    return true;
  };
  for (const auto &[t, s] : xt) {
    const int px = static_cast<int>(std::lround(to_pixel(t, y_.lo).x));
    if (s.empty()) { // a minor tick: a light line and a short mark
      cv::line(image, {px, box_.y}, {px, box_.y + box_.height - 1}, minor_grid, 1);
      cv::line(image, {px, box_.y + box_.height - 4}, {px, box_.y + box_.height - 1}, kInk, 1);
      continue;
    }
    cv::line(image, {px, box_.y}, {px, box_.y + box_.height - 1}, kGrid, 1);
    const cv::Point at(px - text_width(s, 0.4) / 2, box_.y + box_.height + 16);
    if (room({at.x, at.y - 10, text_width(s, 0.4), 14}))
      draw_text(image, s, at, 0.4, kInk);
  }
  for (const auto &[t, s] : yt) {
    const int py = static_cast<int>(std::lround(to_pixel(x_.lo, t).y));
    if (s.empty()) {
      cv::line(image, {box_.x, py}, {box_.x + box_.width - 1, py}, minor_grid, 1);
      cv::line(image, {box_.x, py}, {box_.x + 3, py}, kInk, 1);
      continue;
    }
    cv::line(image, {box_.x, py}, {box_.x + box_.width - 1, py}, kGrid, 1);
    const cv::Point at(box_.x - text_width(s, 0.4) - 6, py + 4);
    if (room({at.x, at.y - 10, text_width(s, 0.4), 14}))
      draw_text(image, s, at, 0.4, kInk);
  }
  cv::rectangle(image, box_, kInk, 1);
  // The title above the box, the x label under the ticks, the y label turned
  // along the left edge: none shares a line with another.
  const std::string t = fit_text(title, area_.width - 8, 0.55);
  const int tw = text_width(t, 0.55);
  draw_text(
      image, t,
      {std::clamp(box_.x + box_.width / 2 - tw / 2, area_.x + 4, area_.x + area_.width - 4 - tw),
       area_.y + 20},
      0.55, kInk);
  const std::string xl = fit_text(x_label, box_.width, 0.45);
  draw_text(image, xl,
            {box_.x + box_.width / 2 - text_width(xl, 0.45) / 2, box_.y + box_.height + 36}, 0.45,
            kInk);
  if (!y_label.empty())
    draw_vertical_text(image, fit_text(y_label, box_.height, 0.45), area_.x + 3,
                       box_.y + box_.height / 2, 0.45, kInk);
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
    draw_text(image, name, {top_left.x + 28, y}, 0.42, kInk);
    y += 18;
  }
}

Axes::Ticks log10_ticks(double lo, double hi) {
  // Decades labelled (and 2 and 5 while under 3 decades), the rest minor.
  Axes::Ticks ticks;
  const bool minor = hi - lo < 6;
  for (int k = static_cast<int>(std::floor(lo)) - 1; k <= static_cast<int>(std::floor(hi)); ++k)
    for (int m = 1; m <= 9; ++m) {
      const double v = std::log10(static_cast<double>(m)) + k;
      if (v < lo || v > hi)
        continue;
      const bool labelled = m == 1 || (hi - lo < 3 && (m == 2 || m == 5));
      if (!labelled && !minor)
        continue;
      std::string label;
      if (labelled)
        label = k >= -3 && k <= 4 ? fmt::format("{:g}", m * std::pow(10.0, k))
                                  : fmt::format("{}e{}", m, k);
      ticks.emplace_back(v, label);
    }
  return ticks;
}

cv::Rect legend_beside(cv::Mat &image, cv::Rect area,
                       const std::vector<std::pair<std::string, cv::Scalar>> &entries) {
  int width = 0;
  for (const auto &e : entries)
    width = std::max(width, text_width(e.first, 0.42));
  width = std::min(width, area.width / 3);
  std::vector<std::pair<std::string, cv::Scalar>> fitted;
  for (const auto &e : entries)
    fitted.emplace_back(fit_text(e.first, width, 0.42), e.second);
  const int column = width + 48;
  legend(image, {area.x + area.width - column + 10, area.y + 50}, fitted);
  return {area.x, area.y, area.width - column, area.height};
}

Range log10_range(const std::vector<double> &v) {
  double lo = INFINITY, hi = -INFINITY;
  for (double x : v)
    if (std::isfinite(x)) {
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  if (!(lo <= hi))
    return {-1, 1};
  return {std::floor(lo * 4) / 4 - 0.1, std::ceil(hi * 4) / 4 + 0.1};
}

std::string norm_name(const std::vector<std::string> &axes) {
  if (axes.size() == 1)
    return axes.front();
  return fmt::format("{}-D", axes.size());
}

} // namespace chaostrack::render
