#include "chaostrack/predictor/otp_ssct/embedding.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace chaostrack::predictor {

std::vector<double> average_mutual_information(const Eigen::Ref<const Eigen::VectorXd> &x,
                                               int max_lag, int bins) {
  const int n = static_cast<int>(x.size());
  if (max_lag < 1 || bins < 2 || n < max_lag + 2 * bins)
    throw std::invalid_argument(fmt::format(
        "mutual information needs max_lag >= 1, bins >= 2 and >= {} samples (got {}, {}, {})",
        max_lag + 2 * bins, max_lag, bins, n));
  if (!x.allFinite())
    throw std::invalid_argument("mutual information: the series holds NaN or Inf");
  const double lo = x.minCoeff(), hi = x.maxCoeff();
  std::vector<int> bin(n, 0);
  if (hi > lo)
    for (int i = 0; i < n; ++i)
      bin[i] = std::min(bins - 1, static_cast<int>((x[i] - lo) / (hi - lo) * bins));
  std::vector<double> ami(max_lag + 1, 0.0);
  std::vector<double> joint(bins * bins), pa(bins), pb(bins);
  for (int lag = 0; lag <= max_lag; ++lag) {
    std::fill(joint.begin(), joint.end(), 0.0);
    std::fill(pa.begin(), pa.end(), 0.0);
    std::fill(pb.begin(), pb.end(), 0.0);
    const int pairs = n - lag;
    for (int i = 0; i < pairs; ++i) {
      joint[bin[i] * bins + bin[i + lag]] += 1.0 / pairs;
      pa[bin[i]] += 1.0 / pairs;
      pb[bin[i + lag]] += 1.0 / pairs;
    }
    double I = 0;
    for (int a = 0; a < bins; ++a)
      for (int b = 0; b < bins; ++b)
        if (joint[a * bins + b] > 0)
          I += joint[a * bins + b] * std::log(joint[a * bins + b] / (pa[a] * pb[b]));
    ami[lag] = I;
  }
  return ami;
}

int select_delay(const Eigen::Ref<const Eigen::VectorXd> &x, int max_lag, int bins) {
  const auto I = average_mutual_information(x, max_lag, bins);
  for (int lag = 1; lag < max_lag; ++lag)
    if (I[lag] < I[lag - 1] && I[lag] <= I[lag + 1])
      return lag;
  for (int lag = 1; lag <= max_lag; ++lag)
    if (I[lag] < I[0] / std::exp(1.0))
      return lag;
  return max_lag;
}

CaoResult cao(const Eigen::Ref<const Eigen::VectorXd> &x, int tau, int max_dimension) {
  const int n = static_cast<int>(x.size());
  if (tau < 1 || max_dimension < 1 || n - max_dimension * tau < 10)
    throw std::invalid_argument(fmt::format(
        "Cao's method needs tau >= 1, dimension >= 1 and more samples (tau {}, d {}, n {})", tau,
        max_dimension, n));
  // E(d) and E*(d) for d = 1..max_dimension + 1, over the points that exist in d + 1.
  std::vector<double> E(max_dimension + 2, 0.0), Es(max_dimension + 2, 0.0);
  for (int d = 1; d <= max_dimension + 1; ++d) {
    const int points = n - d * tau; // each point also has its (d+1)-th coordinate
    double sum = 0, sum_star = 0;
    for (int i = 0; i < points; ++i) {
      double best = std::numeric_limits<double>::infinity();
      int nearest = -1;
      for (int j = 0; j < points; ++j) {
        if (j == i)
          continue;
        double dist = 0;
        for (int k = 0; k < d; ++k)
          dist = std::max(dist, std::abs(x[i + k * tau] - x[j + k * tau]));
        if (dist > 0 && dist < best) {
          best = dist;
          nearest = j;
        }
      }
      if (nearest < 0)
        continue;
      const double extra = std::abs(x[i + d * tau] - x[nearest + d * tau]);
      sum += std::max(best, extra) / best;
      sum_star += extra;
    }
    E[d] = sum / points;
    Es[d] = sum_star / points;
  }
  CaoResult r;
  for (int d = 1; d <= max_dimension; ++d) {
    r.E1.push_back(E[d] > 0 ? E[d + 1] / E[d] : 1.0);
    r.E2.push_back(Es[d] > 0 ? Es[d + 1] / Es[d] : 1.0);
  }
  return r;
}

int select_dimension(const Eigen::Ref<const Eigen::VectorXd> &x, int tau, int max_dimension,
                     double threshold) {
  const auto r = cao(x, tau, max_dimension);
  for (int d = 1; d <= max_dimension; ++d)
    if (r.E1[d - 1] >= threshold)
      return d;
  return max_dimension;
}

} // namespace chaostrack::predictor
