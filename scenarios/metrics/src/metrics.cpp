#include "chaostrack/metrics/metrics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace chaostrack::metrics {
namespace {

double percentile(const std::vector<double> &sorted, double q) {
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

} // namespace

void MetricOptions::validate() const {
  if (warmup < 0)
    throw std::invalid_argument(fmt::format("metrics warmup must be >= 0, got {}", warmup));
  if (!std::isfinite(threshold) || threshold < 0)
    throw std::invalid_argument(fmt::format("metrics threshold must be >= 0, got {}", threshold));
  if (block < 1)
    throw std::invalid_argument(fmt::format("metrics block must be >= 1, got {}", block));
  if (!std::isfinite(mape_floor) || mape_floor < 0)
    throw std::invalid_argument(fmt::format("metrics mape_floor must be >= 0, got {}", mape_floor));
}

PredictionMetrics evaluate(const Eigen::MatrixXd &prediction, const std::vector<bool> &predicted,
                           const Eigen::MatrixXd &reference,
                           const std::vector<bool> &reference_valid, const MetricOptions &options) {
  options.validate();
  const Eigen::Index n = reference.rows(), d = reference.cols();
  if (prediction.rows() != n || prediction.cols() != d ||
      static_cast<Eigen::Index>(predicted.size()) != n ||
      static_cast<Eigen::Index>(reference_valid.size()) != n)
    throw std::invalid_argument(fmt::format(
        "metrics: prediction {}x{} ({} flags) and reference {}x{} ({} flags) do not match",
        prediction.rows(), prediction.cols(), predicted.size(), n, d, reference_valid.size()));

  std::vector<Eigen::Index> rows;
  for (Eigen::Index k = options.warmup; k < n; ++k)
    if (predicted[k] && reference_valid[k]) {
      if (!prediction.row(k).allFinite() || !reference.row(k).allFinite())
        throw std::invalid_argument(fmt::format("metrics: non-finite value at sample {}", k));
      rows.push_back(k);
    }

  PredictionMetrics m;
  m.scored = rows.size();
  m.axes.resize(d);
  m.block_mae_axis.resize(d);
  if (rows.empty())
    return m;
  const double count = static_cast<double>(rows.size());
  double sum_sq_3d = 0;
  std::size_t above = 0;
  std::vector<double> block_sum_axis(d, 0.0);
  double block_sum = 0;
  int in_block = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Eigen::VectorXd e = (prediction.row(rows[i]) - reference.row(rows[i])).transpose();
    const double plain = e.norm();
    const double norm = std::isfinite(plain) ? plain : e.stableNorm(); // where squares overflow
    sum_sq_3d += e.squaredNorm();
    m.max_error_3d = std::max(m.max_error_3d, norm);
    above += norm > options.threshold;
    block_sum += norm;
    for (Eigen::Index a = 0; a < d; ++a)
      block_sum_axis[a] += std::abs(e[a]);
    if (++in_block == options.block || i + 1 == rows.size()) {
      m.block_mae_3d.push_back(block_sum / in_block);
      for (Eigen::Index a = 0; a < d; ++a) {
        m.block_mae_axis[a].push_back(block_sum_axis[a] / in_block);
        block_sum_axis[a] = 0;
      }
      block_sum = 0;
      in_block = 0;
    }
  }
  // A result of infinity would be written as null: say why instead.
  if (!std::isfinite(sum_sq_3d))
    throw std::invalid_argument(fmt::format(
        "metrics: the squared errors overflow (largest error {:.3g} m): a prediction or reference "
        "beyond the range the metrics can score",
        m.max_error_3d));
  m.rmse_3d = std::sqrt(sum_sq_3d / count);
  m.fraction_above = static_cast<double>(above) / count;

  for (Eigen::Index a = 0; a < d; ++a) {
    double sse = 0, sae = 0, mean = 0, ape = 0;
    std::size_t ape_count = 0;
    for (auto k : rows)
      mean += reference(k, a);
    mean /= count;
    double sst = 0;
    for (auto k : rows) {
      const double y = reference(k, a), e = prediction(k, a) - y;
      sse += e * e;
      sae += std::abs(e);
      sst += (y - mean) * (y - mean);
      if (std::abs(y) >= options.mape_floor && std::abs(y) > 0) {
        ape += std::abs(e) / std::abs(y);
        ++ape_count;
      }
    }
    auto &am = m.axes[a];
    am.mse = sse / count;
    am.rmse = std::sqrt(am.mse);
    am.mae = sae / count;
    if (ape_count > 0)
      am.mape = ape / static_cast<double>(ape_count);
    if (sst > 0)
      am.r2 = 1.0 - sse / sst;
  }
  return m;
}

TimingSummary summarise_times(std::vector<double> samples) {
  TimingSummary s;
  if (samples.empty())
    return s;
  std::sort(samples.begin(), samples.end());
  s.median = percentile(samples, 0.5);
  s.p95 = percentile(samples, 0.95);
  s.max = samples.back();
  double sum = 0;
  for (double x : samples)
    sum += x;
  s.mean = sum / static_cast<double>(samples.size());
  return s;
}

} // namespace chaostrack::metrics
