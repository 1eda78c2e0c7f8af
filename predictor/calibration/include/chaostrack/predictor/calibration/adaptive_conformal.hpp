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
#include "chaostrack/predictor/online_aggregation.hpp"

#include <cstddef>
#include <deque>
#include <vector>

namespace chaostrack::predictor {

// The last `window` scores, in arrival order and sorted beside them.
class ScoreWindow {
public:
  explicit ScoreWindow(std::size_t window) : window_(window) {}
  void add(double score); // a non-finite score is not kept
  std::size_t size() const { return sorted_.size(); }
  // The ceil(level (n + 1))-th smallest of the n scores, split conformal's
  // finite-sample quantile: +inf past the n-th (or with none), -inf at a
  // level <= 0.
  double quantile(double level) const;
  double largest() const { return sorted_.empty() ? 0.0 : sorted_.back(); }

private:
  std::size_t window_;
  std::deque<double> scores_;
  std::vector<double> sorted_;
};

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
  // A score kept for the quantile without an outcome (no region was given:
  // a calibration set before the first region); the level stays.
  void add_score(double score) { scores_.add(score); }
  std::size_t scores() const { return scores_.size(); }
  double largest_score() const { return scores_.largest(); }
  double level() const { return alpha_t_; } // alpha_t
  long outcomes() const { return outcomes_; }
  long misses() const { return misses_; }

private:
  double alpha_, gamma_;
  double alpha_t_;
  ScoreWindow scores_;
  long outcomes_ = 0, misses_ = 0;
};

// The radius of a region over scores recomputed at each step (Gibbs and
// Candes' S_t: the calibration scores under the current score function), by
// one of three rules:
// - quantile tracking, the P part of conformal PID control (Angelopoulos,
//   Candes and Tibshirani, "Conformal PID control for time series
//   prediction", NeurIPS 2023, Sec. 2.1): the radius itself moves,
//     q_{t+1} = q_t + eta_t (err_t - alpha),  eta_t = gamma B_t,
//   B_t the largest of the kept scores (their adaptive step), started at
//   split conformal's quantile of the first scores. Bounded: it never
//   becomes the whole space, and their Prop. 1 bounds the long-run miss
//   rate, |(1/T) sum err_t - alpha| <= (B + eta) / (eta T) for scores in
//   [0, B].
// - ACI, one gamma (the level alpha_t moves by Eq. 2, with Prop. 4.1's
//   guarantee; its radius is the whole space whenever alpha_t <= 0);
// - AgACI, several (Zaffran, Feron, Goude, Josse and Dieuleveut, "Adaptive
//   conformal predictions for time series", ICML 2022, Sec. 5): one ACI
//   expert per gamma, their radii aggregated online by Bernstein online
//   aggregation (Wintenberger 2017, with opera's adaptive learning rates and
//   the gradient trick) on the pinball loss at level 1 - alpha. For the
//   aggregation an expert's infinite radius counts as twice the largest
//   score (a region covering them all), as the paper bounds infinite
//   intervals. AgACI has no guarantee; its experts' gamma is learnt.
class ConformalLevels {
public:
  enum class Rule { quantile_tracking, aci };
  // Throws std::invalid_argument naming a coverage outside (0, 1), no gamma
  // or a gamma <= 0, or quantile tracking with more than one gamma.
  ConformalLevels(double coverage, std::vector<double> gammas, Rule rule = Rule::aci);
  std::size_t experts() const { return gammas_.size(); }
  // Each expert's radius over `scores` (reordered in place) into `radii`,
  // and the region's: the one expert's (+-inf possible for ACI), or the
  // aggregate. Quantile tracking's radius is q_t (finite once started; +inf
  // with no score), and `radii` holds its step eta_t.
  double radius(std::vector<double> &scores, std::vector<double> &radii);
  // The outcome `score` of a region issued with `radii` and `radius`: each
  // expert's level moves by Eq. (2), and with several their weights; or the
  // tracked quantile moves. Returns whether the region missed.
  bool update(double score, const std::vector<double> &radii, double radius);
  const std::vector<double> &levels() const { return levels_; }
  const std::vector<double> &weights() const { return aggregation_.weights(); }
  long outcomes() const { return outcomes_; }
  long misses() const { return misses_; }

private:
  double coverage_;
  Rule rule_;
  std::vector<double> gammas_, levels_; // each expert's gamma and alpha_t
  BernsteinAggregation aggregation_;    // over the experts
  std::vector<double> regret_;
  double quantile_ = 0; // quantile tracking's q_t
  bool started_ = false;
  long outcomes_ = 0, misses_ = 0;
};

// AgACI's default experts: eight gammas from 0.001 to 0.2.
std::vector<double> aggregated_gammas();

} // namespace chaostrack::predictor
