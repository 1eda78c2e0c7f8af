#include "chaostrack/predictor/calibration/adaptive_conformal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace chaostrack::predictor {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

void check_coverage(double coverage) {
  if (!(coverage > 0 && coverage < 1))
    throw std::invalid_argument(fmt::format("coverage must be in (0, 1), got {}", coverage));
}
void check_window(int window) {
  if (window < 1)
    throw std::invalid_argument(fmt::format("window must be >= 1, got {}", window));
}
// The k-th smallest of `v` (1 <= k <= n; v reordered). Near the top, as a
// 95 % region's is, the n - k + 1 largest are kept in a small sorted array:
// one predictable comparison for most values, cheaper than nth_element.
double kth_smallest(std::vector<double> &v, std::size_t k) {
  const std::size_t n = v.size(), m = n - k + 1;
  if (m > 16) {
    const auto at = v.begin() + static_cast<std::ptrdiff_t>(k - 1);
    std::nth_element(v.begin(), at, v.end());
    return *at;
  }
  double top[16]; // ascending: top[0] the smallest of the m largest so far
  std::size_t held = 0;
  for (const double x : v) {
    if (held < m) { // filling: an insertion sort
      std::size_t i = held++;
      for (; i > 0 && top[i - 1] > x; --i)
        top[i] = top[i - 1];
      top[i] = x;
    } else if (x > top[0]) { // in: the smallest out, x in its place
      std::size_t i = 0;
      for (; i + 1 < m && top[i + 1] < x; ++i)
        top[i] = top[i + 1];
      top[i] = x;
    }
  }
  return top[0];
}

} // namespace

void ScoreWindow::add(double score) {
  if (!std::isfinite(score))
    return;
  scores_.push_back(score);
  sorted_.insert(std::upper_bound(sorted_.begin(), sorted_.end(), score), score);
  if (scores_.size() > window_) {
    sorted_.erase(std::lower_bound(sorted_.begin(), sorted_.end(), scores_.front()));
    scores_.pop_front();
  }
}

double ScoreWindow::quantile(double level) const {
  if (level <= 0)
    return -kInf;
  const std::size_t n = sorted_.size();
  const double rank = std::ceil(level * static_cast<double>(n + 1));
  if (n == 0 || rank > static_cast<double>(n))
    return kInf;
  return sorted_[static_cast<std::size_t>(std::max(rank, 1.0)) - 1];
}

AdaptiveConformal::AdaptiveConformal(double coverage, double gamma, int window)
    : alpha_(1 - coverage), gamma_(gamma), alpha_t_(1 - coverage),
      scores_(static_cast<std::size_t>(std::max(window, 0))) {
  check_coverage(coverage);
  if (!(gamma > 0) || !std::isfinite(gamma))
    throw std::invalid_argument(fmt::format("gamma must be > 0, got {}", gamma));
  check_window(window);
}

double AdaptiveConformal::radius() const {
  if (alpha_t_ >= 1)
    return -kInf; // the empty region: every outcome a miss, so alpha_t falls again
  if (alpha_t_ <= 0)
    return kInf;
  return scores_.quantile(1 - alpha_t_);
}

bool AdaptiveConformal::update(double score) {
  const bool miss = !(score <= radius()); // a NaN score is a miss
  ++outcomes_;
  misses_ += miss ? 1 : 0;
  alpha_t_ += gamma_ * (alpha_ - (miss ? 1.0 : 0.0)); // Eq. (2)
  scores_.add(score);
  return miss;
}

std::vector<double> aggregated_gammas() {
  return {0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2};
}

ConformalLevels::ConformalLevels(double coverage, std::vector<double> gammas, Rule rule)
    : coverage_(coverage), rule_(rule), gammas_(std::move(gammas)),
      aggregation_(std::max<std::size_t>(gammas_.size(), 1)) {
  check_coverage(coverage);
  if (gammas_.empty())
    throw std::invalid_argument("conformal levels need at least one gamma");
  for (double g : gammas_)
    if (!(g > 0) || !std::isfinite(g))
      throw std::invalid_argument(fmt::format("gamma must be > 0, got {}", g));
  if (rule_ == Rule::quantile_tracking && gammas_.size() != 1)
    throw std::invalid_argument(
        fmt::format("quantile tracking takes one gamma, got {}", gammas_.size()));
  const std::size_t K = gammas_.size();
  levels_.assign(K, 1 - coverage);
  regret_.assign(K, 0.0);
}

double ConformalLevels::radius(std::vector<double> &scores, std::vector<double> &radii) {
  const std::size_t n = scores.size(), K = gammas_.size();
  radii.resize(K);
  if (rule_ == Rule::quantile_tracking) {
    if (n == 0) {
      radii[0] = 0;
      return kInf;
    }
    if (!started_) { // split conformal's finite-sample quantile of the first scores
      const double rank = std::ceil(coverage_ * static_cast<double>(n + 1));
      quantile_ = rank > static_cast<double>(n)
                      ? *std::max_element(scores.begin(), scores.end())
                      : kth_smallest(scores, static_cast<std::size_t>(std::max(rank, 1.0)));
      started_ = true;
    }
    radii[0] = gammas_[0] * *std::max_element(scores.begin(), scores.end()); // eta_t
    return quantile_;
  }
  for (std::size_t k = 0; k < K; ++k) {
    const double level = 1 - levels_[k];
    const double rank = std::ceil(level * static_cast<double>(n + 1));
    if (levels_[k] >= 1)
      radii[k] = -kInf;
    else if (levels_[k] <= 0 || n == 0 || rank > static_cast<double>(n))
      radii[k] = kInf;
    else // the ceil((1 - alpha_t)(n + 1))-th smallest, as ScoreWindow::quantile
      radii[k] = kth_smallest(scores, static_cast<std::size_t>(std::max(rank, 1.0)));
  }
  if (K == 1)
    return radii[0];
  const double largest = n == 0 ? 0.0 : *std::max_element(scores.begin(), scores.end());
  double r = 0;
  for (std::size_t k = 0; k < K; ++k)
    r += aggregation_.weights()[k] * (radii[k] == kInf    ? 2 * largest
                                      : radii[k] == -kInf ? 0.0
                                                          : radii[k]);
  return n == 0 ? kInf : r;
}

bool ConformalLevels::update(double score, const std::vector<double> &radii, double radius) {
  const bool miss = !(score <= radius); // a NaN score is a miss
  ++outcomes_;
  misses_ += miss ? 1 : 0;
  if (rule_ == Rule::quantile_tracking) {
    if (started_ && std::isfinite(radius)) // q_{t+1} = q_t + eta_t (err_t - alpha), kept >= 0
      quantile_ = std::max(0.0, quantile_ + radii[0] * ((miss ? 1.0 : 0.0) - (1 - coverage_)));
    return miss;
  }
  const std::size_t K = gammas_.size();
  if (K > 1 && std::isfinite(radius) && std::isfinite(score)) {
    // The pinball loss rho_tau(s - r), tau = coverage, linearised at the
    // aggregate (the gradient trick): expert k's instantaneous regret is
    // r_k = g (aggregate - radius_k), g = 1{s < aggregate} - tau.
    double largest = 0;
    for (double r : radii)
      if (std::isfinite(r))
        largest = std::max(largest, r);
    const double g = (score < radius ? 1.0 : 0.0) - coverage_;
    for (std::size_t k = 0; k < K; ++k) {
      const double rk = radii[k] == kInf    ? std::max(2 * largest, radius)
                        : radii[k] == -kInf ? 0.0
                                            : radii[k];
      regret_[k] = g * (radius - rk);
    }
    aggregation_.update(regret_);
  }
  for (std::size_t k = 0; k < K; ++k) // each expert's own outcome, Eq. (2)
    levels_[k] += gammas_[k] * ((1 - coverage_) - (score <= radii[k] ? 0.0 : 1.0));
  return miss;
}

} // namespace chaostrack::predictor
