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
  // One run's errors are correlated in time (strongly at long horizons), so
  // N of them weigh as N / tau independent ones: tau, the integrated
  // autocorrelation time of the NEES series, by Geyer's (1992) initial
  // positive sequence estimator; effective_samples = N / tau, in [1, N].
  double autocorrelation_time = 1, effective_samples = 0;
  // The two-sided 95 % interval of the average for effective_samples
  // independent chi-square(d) values: chi2_{d Ne}(0.025) / Ne and
  // chi2_{d Ne}(0.975) / Ne (the chi-square with the mean and variance,
  // 2d / Ne, of a consistent predictor's average).
  double nees_lower = 0, nees_upper = 0;
  double coverage_95 = 0; // fraction with e^T P^-1 e <= chi2_d(0.95)
  double log_density = 0; // mean log N(reference; prediction, P)
  // The region's size: the mean over the scored samples of the geometric
  // mean of the 95 % ellipsoid's semi-axes, sqrt(chi2_d(0.95)) det(P)^(1/2d),
  // in the reference's unit. Coverage without it rewards a useless region.
  double sharpness_95 = 0;
  // A proper score that punishes width as well as misses: the interval score
  // (Gneiting and Raftery 2007, JASA 102, Eq. 43) of each axis' central 95 %
  // interval mean_a +- z sqrt(P_aa), z = Phi^-1(0.975), summed over the axes:
  // (u - l) + (2 / alpha) (distance of the reference outside [l, u]), alpha
  // 0.05; the mean over the scored samples, in the reference's unit. Lower
  // is better.
  double interval_score = 0;
  std::vector<double> block_nees; // average NEES per block of scored samples
};

// The two-sided interval [chi2_{dN}((1 - level) / 2), chi2_{dN}((1 + level) / 2)] / N
// of the average of N independent chi-square(d) values. Needs N, d >= 1.
std::pair<double, double> nees_interval(double samples, int dimension, double level = 0.95);
// Geyer's initial positive sequence estimate of the integrated
// autocorrelation time 1 + 2 sum_k rho_k of a series (1 if it is constant or
// shorter than 2): the sums of adjacent autocorrelations are added while
// positive, each at most the one before (the initial monotone sequence).
double integrated_autocorrelation_time(const std::vector<double> &series);

// The Monte Carlo consistency test (Bar-Shalom, Li and Kirubarajan 2001,
// Section 5.4.2): at each time step k the average NEES over the M runs,
// against the band [chi2_{M d}(0.025), chi2_{M d}(0.975)] / M of M
// independent chi-square(d) values, runs being independent.
struct MonteCarloNees {
  std::vector<double> anees;   // per step, NaN where no run scored
  std::vector<int> runs;       // per step: how many runs scored it
  int full_runs = 0;           // M: the runs of the experiment
  double lower = 0, upper = 0; // the band for M runs
  std::size_t steps = 0;       // steps that every run scored
  double inside = 0;           // of those, the fraction with ANEES inside the band
};
// `nees[r][k]`: run r's NEES at step k, NaN where not scored (nees_per_sample);
// every run the same length. Throws std::invalid_argument otherwise.
MonteCarloNees monte_carlo_nees(const std::vector<std::vector<double>> &nees, int dimension,
                                double level = 0.95);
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

// The interval score above of one sample: error e = prediction - reference,
// covariance P (its diagonal is used), alpha = 1 - level.
double interval_score(const Eigen::VectorXd &error, const Eigen::MatrixXd &covariance,
                      double level = 0.95);

// e^T P^-1 e per row (NaN where not scored), for plots.
std::vector<double> nees_per_sample(const Eigen::MatrixXd &prediction,
                                    const std::vector<bool> &predicted,
                                    const Eigen::MatrixXd &covariance,
                                    const std::vector<bool> &covariance_valid,
                                    const Eigen::MatrixXd &reference,
                                    const std::vector<bool> &reference_valid, int warmup = 0);

} // namespace chaostrack::metrics
