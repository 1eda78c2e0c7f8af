#pragma once
// The frames of the error video, one per sample, drawn on request (so a test
// can draw any frame alone). Layout, top band: the overview (top view, equal
// aspect, the whole track) and the follow view (a window that moves with the
// target, scaled to the largest current miss); bottom band: the side view
// (altitude against time), the 3-D error trace and the running RMSE list,
// under which, for a predictor that weighs components (a mixture's members,
// an IMM's modes), a bar of each component's weight after the sample.
#include "chaostrack/render/plot.hpp"
#include "chaostrack/scenarios/run/runner.hpp"

#include <opencv2/core.hpp>

#include <optional>
#include <vector>

namespace chaostrack::render {

class VideoFrames {
public:
  VideoFrames(const scenarios::RunResult &result, cv::Size size);
  std::size_t count() const { return result_.series.size(); }
  // Frame k: the run after sample k, with each predictor's prediction of k + 1.
  void draw(std::size_t k, cv::Mat &frame);

  struct Layout {
    cv::Rect overview, follow, side, trace, rmse; // side is empty for one axis
    cv::Rect weights;                             // empty without components
  };
  const Layout &layout() const { return layout_; }
  const Axes &overview() const { return *overview_; }
  // The RMSE list's value for predictor p at frame k: the 3-D RMSE of its
  // next-sample predictions over the scored samples up to k (NaN before the
  // first); at the last frame, metrics.json's rmse_3d at horizon 1.
  double running_rmse(std::size_t p, std::size_t k) const { return running_rmse_[p][k]; }

  // The follow view of frame k: centred on the true position at k + 1,
  // `half_width` metres from the centre to the edge of its square box (a
  // 1-2-5 step, so the scale does not flicker), chosen so the largest miss
  // is at most 60 % of it; at least 5 cm.
  struct FollowWindow {
    double centre_x = 0, centre_y = 0, half_width = 1, pixels_per_metre = 1;
    cv::Rect box; // the square plot box in the frame
    cv::Point2d to_pixel(double x, double y) const;
  };
  FollowWindow follow_window(std::size_t k) const;

private:
  void advance_layer(std::size_t k);
  void draw_overview(cv::Mat &frame, std::size_t k) const;
  void draw_follow(cv::Mat &frame, std::size_t k) const;
  void draw_side(cv::Mat &frame, std::size_t k) const;
  void draw_trace(cv::Mat &frame, std::size_t k) const;
  void draw_rmse(cv::Mat &frame, std::size_t k) const;
  void draw_weights(cv::Mat &frame, std::size_t k) const;
  int row_height() const;
  std::size_t target(std::size_t k) const { return k + 1 < count() ? k + 1 : k; }

  const scenarios::RunResult &result_;
  cv::Size size_;
  bool planar_;
  Layout layout_;
  std::optional<Axes> overview_, side_;
  // What changes only by growing (the overview's and the side view's true
  // track so far) on what never changes (their axes and the whole track):
  // kept between frames, so a frame draws only what is new.
  cv::Mat background_, layer_;
  std::size_t layer_upto_ = 0;
  double text_scale_;
  std::vector<std::vector<double>> error_;        // [p][k] 3-D error of the next-sample prediction
  std::vector<std::vector<double>> running_rmse_; // [p][k] over the scored samples up to k
  Range error_range_;                             // log10 m, for the whole video
};

} // namespace chaostrack::render
