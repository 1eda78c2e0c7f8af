#include "chaostrack/predictor/calibration/adaptive_conformal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace chaostrack::predictor {

AdaptiveConformal::AdaptiveConformal(double coverage, double gamma, int window)
    : alpha_(1 - coverage), gamma_(gamma), window_(static_cast<std::size_t>(std::max(window, 0))),
      alpha_t_(1 - coverage) {
  if (!(coverage > 0 && coverage < 1))
    throw std::invalid_argument(fmt::format("coverage must be in (0, 1), got {}", coverage));
  if (!(gamma > 0) || !std::isfinite(gamma))
    throw std::invalid_argument(fmt::format("gamma must be > 0, got {}", gamma));
  if (window < 1)
    throw std::invalid_argument(fmt::format("window must be >= 1, got {}", window));
}

double AdaptiveConformal::radius() const {
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (alpha_t_ >= 1)
    return -inf; // the empty region: every outcome a miss, so alpha_t falls again
  if (alpha_t_ <= 0 || scores_.empty())
    return inf;
  // The ceil((1 - alpha_t)(n + 1))-th smallest of n scores (split conformal's
  // finite-sample quantile); beyond the n-th, the whole space.
  const std::size_t n = scores_.size();
  const double rank = std::ceil((1 - alpha_t_) * static_cast<double>(n + 1));
  if (rank > static_cast<double>(n))
    return inf;
  return sorted_[static_cast<std::size_t>(std::max(rank, 1.0)) - 1];
}

bool AdaptiveConformal::update(double score) {
  const bool miss = !(score <= radius()); // a NaN score is a miss
  ++outcomes_;
  misses_ += miss ? 1 : 0;
  alpha_t_ += gamma_ * (alpha_ - (miss ? 1.0 : 0.0));
  if (std::isfinite(score)) { // the window in arrival order, and sorted beside it
    scores_.push_back(score);
    sorted_.insert(std::upper_bound(sorted_.begin(), sorted_.end(), score), score);
    if (scores_.size() > window_) {
      sorted_.erase(std::lower_bound(sorted_.begin(), sorted_.end(), scores_.front()));
      scores_.pop_front();
    }
  }
  return miss;
}

} // namespace chaostrack::predictor
