#include "chaostrack/predictor/otp_ssct/spatiotemporal.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace chaostrack::predictor {

std::vector<int> significant_points(const Eigen::Ref<const Eigen::VectorXd> &w, double rho,
                                    int sigma, double floor) {
  std::vector<int> points;
  significant_points(w, rho, sigma, floor, points);
  return points;
}

void significant_points(const Eigen::Ref<const Eigen::VectorXd> &w, double rho, int sigma,
                        double floor, std::vector<int> &points) {
  if (sigma < 1 || !(rho >= 0) || !(floor > 0))
    throw std::invalid_argument(
        fmt::format("significant points need sigma >= 1, rho >= 0, floor > 0 (got {}, {}, {})",
                    sigma, rho, floor));
  points.clear();
  int i = 0;
  for (int j = sigma; j < w.size(); ++j) {
    if (j - i < sigma)
      continue;
    const double scale = std::max(std::abs(w[j] + w[i]) / 2.0, floor);
    if (std::abs(w[j] - w[i]) / scale >= rho) {
      points.push_back(j);
      i = j;
    }
  }
}

void recency(int length, Eigen::Ref<Eigen::VectorXd> a) {
  if (length < 1 || a.size() < length)
    throw std::invalid_argument(fmt::format("spatiotemporal features: length {}", length));
  for (int l = 0; l < length; ++l) {
    const double position = length > 1 ? static_cast<double>(l) / (length - 1) : 1.0;
    a[l] = 1.0 / (1.0 + std::exp(-10.0 * position + 5.0));
  }
}

void spatiotemporal_features(const Eigen::Ref<const Eigen::VectorXd> &a,
                             const std::vector<int> &points, Eigen::Ref<Eigen::VectorXd> out) {
  const auto length = a.size();
  if (out.size() < length)
    throw std::invalid_argument(fmt::format("spatiotemporal features: length {}", length));
  const double Q = static_cast<double>(points.size());
  std::size_t q = 0; // significant points passed so far
  for (Eigen::Index l = 0; l < length; ++l) {
    while (q < points.size() && l >= points[q])
      ++q;
    out[l] = q == points.size() ? a[l] : (q + 1) * a[l] / (Q + 1);
  }
}

void spatiotemporal_features(int length, const std::vector<int> &points,
                             Eigen::Ref<Eigen::VectorXd> out) {
  Eigen::VectorXd a(std::max(length, 1));
  recency(length, a);
  spatiotemporal_features(a.head(length), points, out);
}

void spatiotemporal_weights(const VolterraStructure &model,
                            const Eigen::Ref<const Eigen::VectorXd> &partial, int first_point,
                            int count, Eigen::Ref<Eigen::VectorXd> beta) {
  if (first_point < model.span() || first_point + count > partial.size() || beta.size() < count)
    throw std::invalid_argument(
        fmt::format("spatiotemporal weights: phase points {}..{} outside a window of {}",
                    first_point, first_point + count - 1, partial.size()));
  double total = 0;
  for (int l = 0; l < count; ++l) {
    const int n = first_point + l;
    double b = 0;
    for (int i = 0; i < model.memory(); ++i) {
      const double d = partial[n - i * model.delay()];
      double power = 1.0;
      for (int k = 1; k <= model.order(); ++k) {
        power *= d;
        b += power;
      }
    }
    beta[l] = b;
    total += b;
  }
  if (!(total > 0))
    beta.head(count).setConstant(1.0 / count);
  else
    beta.head(count) /= total;
}

} // namespace chaostrack::predictor
