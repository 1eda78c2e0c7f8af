#include "chaostrack/metrics/consistency.hpp"

#include <Eigen/Cholesky>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <tuple>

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
// `P` gets row k's covariance.
bool normalised_error(const Eigen::MatrixXd &prediction, const Eigen::MatrixXd &covariance,
                      const Eigen::MatrixXd &reference, Eigen::Index k, double &nees,
                      double &log_det, Eigen::MatrixXd &P) {
  const Eigen::Index d = reference.cols();
  if (!prediction.row(k).allFinite() || !reference.row(k).allFinite() ||
      !covariance.row(k).allFinite())
    throw std::invalid_argument(fmt::format("consistency: non-finite value at sample {}", k));
  P.resize(d, d);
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

double interval_score(const Eigen::VectorXd &error, const Eigen::MatrixXd &covariance,
                      double level) {
  const double alpha = 1 - level;
  const double z = boost::math::quantile(boost::math::normal(), 1 - alpha / 2);
  double score = 0;
  for (Eigen::Index a = 0; a < error.size(); ++a) {
    const double half = z * std::sqrt(std::max(covariance(a, a), 0.0));
    score += 2 * half + (2 / alpha) * std::max(0.0, std::abs(error(a)) - half);
  }
  return score;
}

std::pair<double, double> nees_interval(double samples, int dimension, double level) {
  if (!(samples >= 1) || !std::isfinite(samples) || dimension < 1 || !(level > 0 && level < 1))
    throw std::invalid_argument(fmt::format("nees_interval needs N >= 1, d >= 1 and a level in "
                                            "(0, 1), got N = {}, d = {}, level = {}",
                                            samples, dimension, level));
  const double n = samples;
  const boost::math::chi_squared chi2(n * dimension);
  return {boost::math::quantile(chi2, (1 - level) / 2) / n,
          boost::math::quantile(chi2, (1 + level) / 2) / n};
}

double integrated_autocorrelation_time(const std::vector<double> &x) {
  const std::size_t n = x.size();
  if (n < 2)
    return 1;
  double mean = 0;
  for (double v : x)
    mean += v;
  mean /= static_cast<double>(n);
  const auto gamma = [&](std::size_t k) {
    double g = 0;
    for (std::size_t t = k; t < n; ++t)
      g += (x[t] - mean) * (x[t - k] - mean);
    return g / static_cast<double>(n);
  };
  const double g0 = gamma(0);
  if (!(g0 > 0))
    return 1;
  double tau = -1, previous = INFINITY;
  for (std::size_t m = 0; 2 * m + 1 < n; ++m) {
    const double pair = (gamma(2 * m) + gamma(2 * m + 1)) / g0;
    if (!(pair > 0))
      break;
    previous = std::min(previous, pair);
    tau += 2 * previous;
  }
  return std::max(tau, 1.0 / static_cast<double>(n));
}

MonteCarloNees monte_carlo_nees(const std::vector<std::vector<double>> &nees, int dimension,
                                double level) {
  MonteCarloNees mc;
  mc.full_runs = static_cast<int>(nees.size());
  if (nees.empty())
    return mc;
  const std::size_t steps = nees[0].size();
  for (const auto &run : nees)
    if (run.size() != steps)
      throw std::invalid_argument(
          fmt::format("Monte Carlo NEES: runs of {} and {} steps; every run needs the same", steps,
                      run.size()));
  std::tie(mc.lower, mc.upper) = nees_interval(static_cast<double>(nees.size()), dimension, level);
  mc.anees.assign(steps, std::numeric_limits<double>::quiet_NaN());
  mc.runs.assign(steps, 0);
  std::size_t inside = 0;
  for (std::size_t k = 0; k < steps; ++k) {
    double sum = 0;
    for (const auto &run : nees)
      if (!std::isnan(run[k])) {
        sum += run[k];
        ++mc.runs[k];
      }
    if (mc.runs[k] == 0)
      continue;
    mc.anees[k] = sum / mc.runs[k];
    if (mc.runs[k] == mc.full_runs) {
      ++mc.steps;
      inside += mc.anees[k] >= mc.lower && mc.anees[k] <= mc.upper;
    }
  }
  if (mc.steps > 0)
    mc.inside = static_cast<double>(inside) / static_cast<double>(mc.steps);
  return mc;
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
  double sum = 0, sum_log = 0, block_sum = 0, sum_sharpness = 0, sum_score = 0;
  std::size_t inside = 0;
  Eigen::MatrixXd P;
  std::vector<double> series; // the scored NEES in time order
  int in_block = 0;
  for (Eigen::Index k = options.warmup; k < n; ++k) {
    if (!predicted[k] || !covariance_valid[k] || !reference_valid[k])
      continue;
    double q = 0, log_det = 0;
    if (!normalised_error(prediction, covariance, reference, k, q, log_det, P)) {
      ++m.singular;
      continue;
    }
    ++m.scored;
    // det(P)^(1/2d) = exp(log det P / 2d): the geometric mean of sqrt(eigenvalues).
    sum_sharpness += std::sqrt(radius2) * std::exp(log_det / (2.0 * d));
    sum_score += interval_score((prediction.row(k) - reference.row(k)).transpose(), P);
    series.push_back(q);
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
  m.sharpness_95 = sum_sharpness / count;
  m.interval_score = sum_score / count;
  m.autocorrelation_time = integrated_autocorrelation_time(series);
  m.effective_samples = std::clamp(count / m.autocorrelation_time, 1.0, count);
  std::tie(m.nees_lower, m.nees_upper) = nees_interval(m.effective_samples, d);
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
  Eigen::MatrixXd P;
  for (Eigen::Index k = std::max(warmup, 0); k < reference.rows(); ++k) {
    double q = 0, log_det = 0;
    if (predicted[k] && covariance_valid[k] && reference_valid[k] &&
        normalised_error(prediction, covariance, reference, k, q, log_det, P))
      out[k] = q;
  }
  return out;
}

} // namespace chaostrack::metrics
