#pragma once
// Room calibration: the radius of a prediction region from the predictor's
// own past errors, by adaptive conformal inference (Gibbs and Candes,
// "Adaptive conformal inference under distribution shift", NeurIPS 2021).
// Each outcome's nonconformity score s_t (e.g. a squared Mahalanobis
// distance of the error) is compared with the current radius; a miss,
// err_t = 1{s_t > radius}, moves the working level by their Eq. (2),
//   alpha_{t+1} = alpha_t + gamma (alpha - err_t),
// and the radius is the empirical 1 - alpha_t quantile of the last `window`
// scores (+inf for alpha_t <= 0, -inf, nothing covered, for alpha_t >= 1).
// Whatever the scores, the long-run miss rate then obeys their Prop. 4.1:
//   |(1/T) sum err_t - alpha| <= (max(alpha_1, 1 - alpha_1) + gamma) / (gamma T).
#include <cstddef>
#include <deque>
#include <vector>

namespace chaostrack::predictor {

class AdaptiveConformal {
public:
  // coverage = 1 - alpha in (0, 1); gamma > 0 the step; window >= 1 the
  // scores the quantile is taken over. Throws std::invalid_argument naming
  // the offending value.
  AdaptiveConformal(double coverage, double gamma, int window);
  // The region's radius on the score scale now: +inf before any score.
  double radius() const;
  // The outcome of the region radius() gave: returns whether it missed, then
  // updates the level and keeps the score.
  bool update(double score);
  double level() const { return alpha_t_; } // alpha_t
  long outcomes() const { return outcomes_; }
  long misses() const { return misses_; }

private:
  double alpha_, gamma_;
  std::size_t window_;
  double alpha_t_;
  std::deque<double> scores_;  // the last `window`, oldest first
  std::vector<double> sorted_; // the same, ascending
  long outcomes_ = 0, misses_ = 0;
};

} // namespace chaostrack::predictor
