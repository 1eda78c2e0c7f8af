#include "chaostrack/predictor/online_aggregation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace chaostrack::predictor {

BernsteinAggregation::BernsteinAggregation(std::size_t experts)
    : weights_(experts, 1.0 / static_cast<double>(experts)), eta_inv2_(experts, 0.0),
      regularised_regret_(experts, 0.0), log_w_(experts, 0.0) {}

void BernsteinAggregation::update(const std::vector<double> &regret) {
  const std::size_t K = weights_.size();
  double top = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < K; ++k) {
    const double r = regret[k];
    eta_inv2_[k] += 2.2 * r * r;
    if (eta_inv2_[k] > 0) {
      regularised_regret_[k] += r - r * r / std::sqrt(eta_inv2_[k]);
      // w_k proportional to eta_k exp(eta_k R_k), eta_k = eta_inv2_k^(-1/2).
      log_w_[k] = -0.5 * std::log(eta_inv2_[k]) + regularised_regret_[k] / std::sqrt(eta_inv2_[k]);
      top = std::max(top, log_w_[k]);
    }
  }
  if (!std::isfinite(top))
    return;
  // Experts without regret yet keep the prior's share (opera's BOA).
  double active = 0, sum = 0;
  for (std::size_t k = 0; k < K; ++k)
    if (eta_inv2_[k] > 0) {
      active += 1.0 / static_cast<double>(K);
      sum += std::exp(log_w_[k] - top);
    }
  for (std::size_t k = 0; k < K; ++k)
    weights_[k] =
        eta_inv2_[k] > 0 ? active * std::exp(log_w_[k] - top) / sum : 1.0 / static_cast<double>(K);
}

PolynomialAggregation::PolynomialAggregation(std::size_t experts)
    : weights_(experts, 1.0 / static_cast<double>(experts)),
      eta_(experts, std::exp(700.0)), // opera's start: as good as infinite
      regret_(experts, 0.0) {}

void PolynomialAggregation::update(const std::vector<double> &regret) {
  const std::size_t K = weights_.size();
  double largest = largest_;
  for (std::size_t k = 0; k < K; ++k) {
    regret_[k] += regret[k];
    largest = std::max(largest, regret[k] * regret[k]);
  }
  for (std::size_t k = 0; k < K; ++k)
    eta_[k] = 1 / (1 / eta_[k] + regret[k] * regret[k] + largest - largest_);
  largest_ = largest;
  double sum = 0;
  for (std::size_t k = 0; k < K; ++k)
    sum += eta_[k] * std::max(regret_[k], 0.0);
  for (std::size_t k = 0; k < K; ++k)
    weights_[k] =
        sum > 0 ? eta_[k] * std::max(regret_[k], 0.0) / sum : 1.0 / static_cast<double>(K);
}

} // namespace chaostrack::predictor
