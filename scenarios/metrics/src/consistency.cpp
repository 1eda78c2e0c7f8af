#include "chaostrack/metrics/consistency.hpp"

#include <Eigen/Cholesky>
#include <boost/math/distributions/chi_squared.hpp>
#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace chaostrack::metrics {
namespace {

constexpr double kLog2Pi = 1.83787706640934548356; // log(2 pi)

void check_sizes(const Eigen::MatrixXd &prediction, const std::vector<bool> &predicted,
                 const Eigen::MatrixXd &covariance, const std::vector<bool> &covariance_valid,
                 const Eigen::MatrixXd &reference, const std::vector<bool> &reference_valid) {
  const Eigen::Index n = reference.rows(), d = reference.cols();
  const auto flags = [n](const std::vector<bool> &f) {
    return static_cast<Eigen::Index>(f.size()) == n;
  };
  if (prediction.rows() != n || prediction.cols() != d || covariance.rows() != n ||
      covariance.cols() != d * d || !flags(predicted) || !flags(covariance_valid) ||
      !flags(reference_valid))
    throw std::invalid_argument(fmt::format(
        "consistency: prediction {}x{}, covariance {}x{} and reference {}x{} (or their flags) "
        "do not match",
        prediction.rows(), prediction.cols(), covariance.rows(), covariance.cols(), n, d));
}

// e^T P^-1 e and log det P of row k; false if P is not positive definite.
bool normalised_error(const Eigen::MatrixXd &prediction, const Eigen::MatrixXd &covariance,
                      const Eigen::MatrixXd &reference, Eigen::Index k, double &nees,
                      double &log_det) {
  const Eigen::Index d = reference.cols();
  if (!prediction.row(k).allFinite() || !reference.row(k).allFinite() ||
      !covariance.row(k).allFinite())
    throw std::invalid_argument(fmt::format("consistency: non-finite value at sample {}", k));
  Eigen::MatrixXd P(d, d);
  for (Eigen::Index j = 0; j < d; ++j)
    for (Eigen::Index i = 0; i < d; ++i)
      P(i, j) = covariance(k, j * d + i);
  const Eigen::LLT<Eigen::MatrixXd> llt(P);
  if (llt.info() != Eigen::Success)
    return false;
  const Eigen::VectorXd e = (prediction.row(k) - reference.row(k)).transpose();
  const Eigen::VectorXd w = llt.matrixL().solve(e);
  nees = w.squaredNorm();
  log_det = 2 * llt.matrixLLT().diagonal().array().log().sum();
  return std::isfinite(nees) && std::isfinite(log_det);
}

} // namespace

std::pair<double, double> nees_interval(std::size_t samples, int dimension, double level) {
  if (samples < 1 || dimension < 1 || !(level > 0 && level < 1))
    throw std::invalid_argument(fmt::format("nees_interval needs N >= 1, d >= 1 and a level in "
                                            "(0, 1), got N = {}, d = {}, level = {}",
                                            samples, dimension, level));
  const double n = static_cast<double>(samples);
  const boost::math::chi_squared chi2(n * dimension);
  return {boost::math::quantile(chi2, (1 - level) / 2) / n,
          boost::math::quantile(chi2, (1 + level) / 2) / n};
}

double ellipsoid_radius_squared(int dimension, double level) {
  if (dimension < 1 || !(level > 0 && level < 1))
    throw std::invalid_argument(fmt::format(
        "ellipsoid needs d >= 1 and a level in (0, 1), got d = {}, level = {}", dimension, level));
  return boost::math::quantile(boost::math::chi_squared(dimension), level);
}

ConsistencyMetrics
evaluate_consistency(const Eigen::MatrixXd &prediction, const std::vector<bool> &predicted,
                     const Eigen::MatrixXd &covariance, const std::vector<bool> &covariance_valid,
                     const Eigen::MatrixXd &reference, const std::vector<bool> &reference_valid,
                     const MetricOptions &options) {
  options.validate();
  check_sizes(prediction, predicted, covariance, covariance_valid, reference, reference_valid);
  const Eigen::Index n = reference.rows();
  const int d = static_cast<int>(reference.cols());
  const double radius2 = ellipsoid_radius_squared(d);
  ConsistencyMetrics m;
  double sum = 0, sum_log = 0, block_sum = 0;
  std::size_t inside = 0;
  int in_block = 0;
  for (Eigen::Index k = options.warmup; k < n; ++k) {
    if (!predicted[k] || !covariance_valid[k] || !reference_valid[k])
      continue;
    double q = 0, log_det = 0;
    if (!normalised_error(prediction, covariance, reference, k, q, log_det)) {
      ++m.singular;
      continue;
    }
    ++m.scored;
    sum += q;
    sum_log += -0.5 * (d * kLog2Pi + log_det + q);
    inside += q <= radius2;
    block_sum += q;
    if (++in_block == options.block) {
      m.block_nees.push_back(block_sum / in_block);
      block_sum = 0;
      in_block = 0;
    }
  }
  if (in_block > 0)
    m.block_nees.push_back(block_sum / in_block);
  if (m.scored == 0)
    return m;
  const double count = static_cast<double>(m.scored);
  m.nees = sum / count;
  m.log_density = sum_log / count;
  m.coverage_95 = static_cast<double>(inside) / count;
  std::tie(m.nees_lower, m.nees_upper) = nees_interval(m.scored, d);
  return m;
}

std::vector<double> nees_per_sample(const Eigen::MatrixXd &prediction,
                                    const std::vector<bool> &predicted,
                                    const Eigen::MatrixXd &covariance,
                                    const std::vector<bool> &covariance_valid,
                                    const Eigen::MatrixXd &reference,
                                    const std::vector<bool> &reference_valid, int warmup) {
  check_sizes(prediction, predicted, covariance, covariance_valid, reference, reference_valid);
  std::vector<double> out(reference.rows(), std::numeric_limits<double>::quiet_NaN());
  for (Eigen::Index k = std::max(warmup, 0); k < reference.rows(); ++k) {
    double q = 0, log_det = 0;
    if (predicted[k] && covariance_valid[k] && reference_valid[k] &&
        normalised_error(prediction, covariance, reference, k, q, log_det))
      out[k] = q;
  }
  return out;
}

} // namespace chaostrack::metrics
