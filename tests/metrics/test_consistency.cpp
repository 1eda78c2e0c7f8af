// Consistency metrics against closed forms: chi-square quantiles with 2
// degrees of freedom (-2 ln(1 - p)), NEES and log densities by hand.
#include "chaostrack/metrics/consistency.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace chaostrack::metrics;

namespace {

TEST(NeesInterval, MatchesTheChiSquareClosedFormForTwoDegrees) {
  // chi2 with 2 dof: quantile(p) = -2 ln(1 - p).
  const auto [lo, hi] = nees_interval(1, 2);
  EXPECT_NEAR(lo, -2 * std::log(0.975), 1e-12);
  EXPECT_NEAR(hi, -2 * std::log(0.025), 1e-12);
  const auto [lo2, hi2] = nees_interval(2, 1); // chi2(2) / 2
  EXPECT_NEAR(lo2, -std::log(0.975), 1e-12);
  EXPECT_NEAR(hi2, -std::log(0.025), 1e-12);
  EXPECT_NEAR(ellipsoid_radius_squared(2), -2 * std::log(0.05), 1e-12);
  // Many samples: the interval narrows around d as d +- 1.96 sqrt(2 d / N).
  const auto [lo3, hi3] = nees_interval(10000, 3);
  EXPECT_NEAR(lo3, 3 - 1.96 * std::sqrt(6.0 / 10000), 2e-3);
  EXPECT_NEAR(hi3, 3 + 1.96 * std::sqrt(6.0 / 10000), 2e-3);
  EXPECT_THROW(nees_interval(0, 3), std::invalid_argument);
  EXPECT_THROW(ellipsoid_radius_squared(0), std::invalid_argument);
}

// Two axes, three scored rows, by hand. P = diag(4, 1) (row 0), [[2, 1], [1, 2]]
// (row 1: P^-1 = [[2, -1], [-1, 2]] / 3, det 3), diag(1, 1) (row 2).
TEST(Consistency, NeesCoverageAndLogDensityByHand) {
  Eigen::MatrixXd prediction(4, 2), reference = Eigen::MatrixXd::Zero(4, 2), covariance(4, 4);
  prediction << 2, 1, 1, 1, 3, 0, 9, 9;
  covariance << 4, 0, 0, 1, 2, 1, 1, 2, 1, 0, 0, 1, 1, 0, 0, 1;
  const std::vector<bool> yes(4, true), valid = {true, true, true, false};
  MetricOptions o;
  o.block = 2;
  const auto m = evaluate_consistency(prediction, yes, covariance, yes, reference, valid, o);
  // NEES: row 0: 4/4 + 1/1 = 2; row 1: [1 1] P^-1 [1 1]^T = (2 - 2 + 2) / 3 = 2/3; row 2: 9.
  EXPECT_EQ(m.scored, 3u);
  EXPECT_NEAR(m.nees, (2 + 2.0 / 3 + 9) / 3, 1e-12);
  EXPECT_NEAR(m.coverage_95, 2.0 / 3, 1e-12); // 9 > 5.99
  const double log2pi = std::log(2 * 3.14159265358979323846);
  const double l0 = -0.5 * (2 * log2pi + std::log(4.0) + 2);
  const double l1 = -0.5 * (2 * log2pi + std::log(3.0) + 2.0 / 3);
  const double l2 = -0.5 * (2 * log2pi + 0 + 9);
  EXPECT_NEAR(m.log_density, (l0 + l1 + l2) / 3, 1e-12);
  const auto [lo, hi] = nees_interval(3, 2);
  EXPECT_EQ(m.nees_lower, lo);
  EXPECT_EQ(m.nees_upper, hi);
  ASSERT_EQ(m.block_nees.size(), 2u);
  EXPECT_NEAR(m.block_nees[0], (2 + 2.0 / 3) / 2, 1e-12);
  EXPECT_NEAR(m.block_nees[1], 9, 1e-12);
  const auto per = nees_per_sample(prediction, yes, covariance, yes, reference, valid);
  EXPECT_NEAR(per[1], 2.0 / 3, 1e-12);
  EXPECT_TRUE(std::isnan(per[3]));
}

TEST(Consistency, WarmupSingularAndMissingCovariancesAreLeftOut) {
  Eigen::MatrixXd prediction = Eigen::MatrixXd::Ones(3, 1), reference = Eigen::MatrixXd::Zero(3, 1);
  Eigen::MatrixXd covariance(3, 1);
  covariance << 1, 0, 4; // row 1 singular
  const std::vector<bool> yes(3, true);
  MetricOptions o;
  const auto all = evaluate_consistency(prediction, yes, covariance, yes, reference, yes, o);
  EXPECT_EQ(all.scored, 2u);
  EXPECT_EQ(all.singular, 1u);
  EXPECT_NEAR(all.nees, (1 + 0.25) / 2, 1e-12);
  o.warmup = 1;
  const auto late =
      evaluate_consistency(prediction, yes, covariance, {true, true, false}, reference, yes, o);
  EXPECT_EQ(late.scored, 0u); // row 0 warm-up, row 1 singular, row 2 without covariance
  EXPECT_EQ(late.nees, 0.0);
  EXPECT_THROW(
      evaluate_consistency(prediction, yes, Eigen::MatrixXd::Ones(3, 4), yes, reference, yes, o),
      std::invalid_argument);
  covariance(2, 0) = std::nan("");
  EXPECT_THROW(
      evaluate_consistency(prediction, yes, covariance, yes, reference, yes, MetricOptions{}),
      std::invalid_argument);
}

} // namespace

// Geyer's initial positive sequence by hand, and its value on AR(1).
TEST(AutocorrelationTime, MatchesAHandComputationAndTheAr1ClosedForm) {
  // 1, 2, 3, 4: gamma = 1.25, 0.3125, -0.375, -0.5625; the first pair sum
  // 1 + 0.25 is positive, the next (-0.3 - 0.45) is not: tau = -1 + 2 x 1.25.
  EXPECT_NEAR(integrated_autocorrelation_time({1, 2, 3, 4}), 1.5, 1e-12);
  EXPECT_EQ(integrated_autocorrelation_time({5, 5, 5}), 1.0); // constant
  EXPECT_EQ(integrated_autocorrelation_time({5}), 1.0);
  // AR(1) with phi = 0.6: tau = (1 + phi) / (1 - phi) = 4.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0, 1);
  std::vector<double> x(50000);
  double v = 0;
  for (auto &e : x)
    e = v = 0.6 * v + g(rng);
  EXPECT_NEAR(integrated_autocorrelation_time(x), 4.0, 0.3);
}

// The Monte Carlo band of M runs by hand (d = 1: chi2(2) / 2 for two runs).
TEST(MonteCarloNees, AveragesEachStepOverTheRunsAgainstTheBand) {
  const double nan = std::nan("");
  const auto mc = monte_carlo_nees({{1, nan, 9}, {2, 3, 0.01}}, 1);
  EXPECT_EQ(mc.full_runs, 2);
  EXPECT_NEAR(mc.lower, -std::log(0.975), 1e-12);
  EXPECT_NEAR(mc.upper, -std::log(0.025), 1e-12);
  EXPECT_EQ(mc.anees[0], 1.5);
  EXPECT_EQ(mc.anees[1], 3); // one run scored it: averaged, not tested
  EXPECT_EQ(mc.runs[1], 1);
  EXPECT_NEAR(mc.anees[2], 4.505, 1e-12);
  EXPECT_EQ(mc.steps, 2u);
  EXPECT_EQ(mc.inside, 0.5); // 1.5 inside [0.025, 3.69], 4.505 above
  EXPECT_THROW(monte_carlo_nees({{1, 2}, {1}}, 1), std::invalid_argument);
}

// The interval score (Gneiting and Raftery 2007, Eq. 43) by hand: each
// axis' width 2 z sd plus 2 / alpha times the miss beyond the interval.
TEST(Consistency, IntervalScoreAndSharpnessByHand) {
  const double z = 1.959963984540054; // Phi^-1(0.975)
  Eigen::Vector2d e(2.5, -5.0);
  const Eigen::Matrix2d P = Eigen::Vector2d(1.0, 4.0).asDiagonal();
  const double expected = (2 * z + 40 * (2.5 - z)) + (4 * z + 40 * (5.0 - 2 * z));
  EXPECT_NEAR(chaostrack::metrics::interval_score(e, P), expected, 1e-12);
  e << 0.5, 1.0; // inside both: the widths alone
  EXPECT_NEAR(chaostrack::metrics::interval_score(e, P), 6 * z, 1e-12);
  // Sharpness: sqrt(chi2_2(0.95)) det(P)^(1/4) = sqrt(5.991465) * sqrt(2).
  Eigen::MatrixXd prediction(1, 2), reference = Eigen::MatrixXd::Zero(1, 2), covariance(1, 4);
  prediction << 0.5, 1.0;
  covariance << 1, 0, 0, 4;
  const auto m = chaostrack::metrics::evaluate_consistency(prediction, {true}, covariance, {true},
                                                           reference, {true}, {});
  EXPECT_NEAR(m.sharpness_95, std::sqrt(5.991464547107979) * std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(m.interval_score, 6 * z, 1e-12);
}
