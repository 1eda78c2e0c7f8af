#pragma once
// The metrics room: scores any predictor's one-step predictions against a
// reference; it knows nothing of predictors (target chaostrack::metrics).
// Consistency of a predicted covariance (Bar-Shalom, Li, Kirubarajan,
// "Estimation with Applications to Tracking and Navigation", Section 5.4):
// the normalised estimation error squared e^T P^-1 e (NEES), its average
// against the chi-square interval, the fraction of references inside the
// predicted 95 % ellipsoid, and the mean log predictive density.
#include "chaostrack/metrics/metrics.hpp"

#include <Eigen/Core>

#include <utility>
#include <vector>

namespace chaostrack::metrics {

struct ConsistencyMetrics {
  std::size_t scored = 0;   // samples with a prediction, its covariance and a valid reference
  std::size_t singular = 0; // of those, left out: the covariance is not positive definite
  double nees = 0;          // average e^T P^-1 e over the scored samples
  // The two-sided 95 % interval of that average for `scored` independent
  // samples: chi2_{d N}(0.025) / N and chi2_{d N}(0.975) / N. Errors at a
  // horizon > 1 overlap in time and are not independent: read it as a guide.
  double nees_lower = 0, nees_upper = 0;
  double coverage_95 = 0;         // fraction with e^T P^-1 e <= chi2_d(0.95)
  double log_density = 0;         // mean log N(reference; prediction, P)
  std::vector<double> block_nees; // average NEES per block of scored samples
};

// The two-sided interval [chi2_{dN}((1 - level) / 2), chi2_{dN}((1 + level) / 2)] / N
// of the average of N independent chi-square(d) values. Needs N, d >= 1.
std::pair<double, double> nees_interval(std::size_t samples, int dimension, double level = 0.95);
// chi2_d(level): the squared radius of the `level` ellipsoid in d dimensions.
double ellipsoid_radius_squared(int dimension, double level = 0.95);

// `covariance` row k holds the d x d covariance of prediction row k (column
// by column), meaningful where covariance_valid[k]. Scores the rows from
// options.warmup on with a prediction, a covariance and a valid reference.
// Throws std::invalid_argument on mismatched sizes or non-finite values.
ConsistencyMetrics
evaluate_consistency(const Eigen::MatrixXd &prediction, const std::vector<bool> &predicted,
                     const Eigen::MatrixXd &covariance, const std::vector<bool> &covariance_valid,
                     const Eigen::MatrixXd &reference, const std::vector<bool> &reference_valid,
                     const MetricOptions &options);

// e^T P^-1 e per row (NaN where not scored), for plots.
std::vector<double> nees_per_sample(const Eigen::MatrixXd &prediction,
                                    const std::vector<bool> &predicted,
                                    const Eigen::MatrixXd &covariance,
                                    const std::vector<bool> &covariance_valid,
                                    const Eigen::MatrixXd &reference,
                                    const std::vector<bool> &reference_valid, int warmup = 0);

} // namespace chaostrack::metrics
