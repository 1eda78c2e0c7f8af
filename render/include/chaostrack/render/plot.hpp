#pragma once
// A small off-screen plotting layer on OpenCV (core + imgproc): data-to-pixel
// axes with readable ticks, labels, a title, several series, a legend, and a
// fixed colour per predictor.
#include <opencv2/core.hpp>

#include <string>
#include <utility>
#include <vector>

namespace chaostrack::render {

struct Range {
  double lo = 0, hi = 1;
};

// "Nice" tick values (1, 2, 5 x 10^k steps) covering [lo, hi], about `target` of them.
std::vector<double> nice_ticks(double lo, double hi, int target = 6);
// The range of the finite values, padded by 5 % (a constant range is widened).
Range data_range(const std::vector<double> &values, const std::vector<bool> *valid = nullptr);
Range merge(Range a, Range b);

// Widens the shorter of x and y so that, in `box` (an Axes' plot box), a unit
// is as many pixels across as up: a circle is round.
void equal_aspect(Range &x, Range &y, const cv::Rect &box);

// BGR colours: truth black, measurements grey, predictor i a fixed palette entry.
cv::Scalar truth_colour();
cv::Scalar measurement_colour();
cv::Scalar predictor_colour(std::size_t index);

class Axes {
public:
  // `area` is the whole panel; the plot box leaves room for ticks and labels.
  Axes(cv::Rect area, Range x, Range y);
  cv::Point2d to_pixel(double x, double y) const;
  const cv::Rect &box() const { return box_; }
  Range x_range() const { return x_; }
  Range y_range() const { return y_; }

  void frame(cv::Mat &image, const std::string &title, const std::string &x_label,
             const std::string &y_label) const; // grid, ticks, labels, title
  // The same with given tick positions and labels (e.g. a log axis).
  using Ticks = std::vector<std::pair<double, std::string>>;
  void frame(cv::Mat &image, const std::string &title, const std::string &x_label,
             const std::string &y_label, const Ticks &x_ticks, const Ticks &y_ticks) const;
  // The area between lo and hi over x, filled with `colour` at opacity alpha.
  void band(cv::Mat &image, const std::vector<double> &x, const std::vector<double> &lo,
            const std::vector<double> &hi, const cv::Scalar &colour, double alpha = 0.2) const;
  // A polyline through the valid points; invalid points break the line.
  void line(cv::Mat &image, const std::vector<double> &x, const std::vector<double> &y,
            const cv::Scalar &colour, int thickness = 1, const std::vector<bool> *valid = nullptr,
            std::size_t count = static_cast<std::size_t>(-1)) const;
  void points(cv::Mat &image, const std::vector<double> &x, const std::vector<double> &y,
              const cv::Scalar &colour, int radius = 2, const std::vector<bool> *valid = nullptr,
              std::size_t count = static_cast<std::size_t>(-1)) const;
  void bar(cv::Mat &image, double x_centre, double width, double value,
           const cv::Scalar &colour) const;

private:
  cv::Rect area_, box_;
  Range x_, y_;
};

// Ticks of a log10 axis over [lo, hi] (in log10 units): labelled 1, 2, 5 x
// 10^k while the range spans under 3 decades, else the decades, in data units
// ("0.01", "1e-5"); the other 1..9 x 10^k as minor ticks (empty labels: a
// light grid line and a short mark) while it spans under 6 decades.
Axes::Ticks log10_ticks(double lo, double hi);
// The range of finite log10 values, out to the next quarter decade and
// padded by 0.1 ({-1, 1} if none is finite).
Range log10_range(const std::vector<double> &log10_values);

// Draws the legend in a column at the right of `area` (outside the data) and
// returns the rest of `area`, for the axes.
cv::Rect legend_beside(cv::Mat &image, cv::Rect area,
                       const std::vector<std::pair<std::string, cv::Scalar>> &entries);

// Every text the render room draws goes through draw_text (the origin is the
// baseline's left end, as for cv::putText); it returns the box it covers.
cv::Rect draw_text(cv::Mat &image, const std::string &text, cv::Point origin, double scale,
                   const cv::Scalar &colour, int thickness = 1);
// Rotated a quarter turn (read bottom to top), its box's left edge at x and
// its middle at y_centre.
cv::Rect draw_vertical_text(cv::Mat &image, const std::string &text, int x, int y_centre,
                            double scale, const cv::Scalar &colour);
int text_width(const std::string &text, double scale, int thickness = 1);
// What an error is the norm over: "3-D" for x, y, z; the axis itself ("x")
// for a one-axis run (a Lorenz coordinate, a 1-D track).
std::string norm_name(const std::vector<std::string> &axes);

// `text`, shortened with ".." until it is at most `width` pixels wide.
std::string fit_text(const std::string &text, int width, double scale, int thickness = 1);

// While one exists, the boxes of the texts this thread draws are recorded
// (tests check that they fit the image and do not overlap).
class TextBoxRecorder {
public:
  TextBoxRecorder();
  ~TextBoxRecorder();
  TextBoxRecorder(const TextBoxRecorder &) = delete;
  TextBoxRecorder &operator=(const TextBoxRecorder &) = delete;
  struct Entry {
    cv::Rect box;
    std::string text;
  };
  const std::vector<Entry> &boxes() const { return boxes_; }
  void add(const cv::Rect &box, const std::string &text) { boxes_.push_back({box, text}); }

private:
  std::vector<Entry> boxes_;
  TextBoxRecorder *previous_;
};

// A legend box: a line of each colour and its name, one entry per row.
void legend(cv::Mat &image, cv::Point top_left,
            const std::vector<std::pair<std::string, cv::Scalar>> &entries);
std::string format_tick(double value, double step);

} // namespace chaostrack::render
