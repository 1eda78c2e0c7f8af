// The Diebold-Mariano test by hand, and its size under the null with
// autocorrelated loss differentials (with and without Newey-West).
#include "chaostrack/metrics/diebold_mariano.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace chaostrack::metrics;

TEST(DieboldMariano, HandComputedWithOneLag) {
  // d = 1..4: mean 2.5, gamma_0 = 1.25, gamma_1 = 0.3125, V = 1.25 + 2 (1/2) 0.3125.
  const auto dm = diebold_mariano({{1, 2, 3, 4}}, 1);
  ASSERT_TRUE(dm.has_value());
  EXPECT_DOUBLE_EQ(dm->mean_differential, 2.5);
  EXPECT_NEAR(dm->statistic, 2.5 / std::sqrt(1.5625 / 4), 1e-12);
  EXPECT_NEAR(dm->p_value, std::erfc(4.0 / std::sqrt(2.0)), 1e-15);
  EXPECT_EQ(dm->samples, 4u);
  // Two runs: lags only within a run, gamma_1 = (0.75 + 0.75) / 4.
  const auto runs = diebold_mariano({{1, 2}, {3, 4}}, 1);
  EXPECT_NEAR(runs->statistic, 2.5 / std::sqrt((1.25 + 0.375) / 4), 1e-12);
  EXPECT_EQ(newey_west_lags(100, 1), 4);
  EXPECT_EQ(newey_west_lags(100, 25), 24);
  EXPECT_FALSE(diebold_mariano({{3, 3, 3}}, 2).has_value()); // no variance: no test
  EXPECT_FALSE(diebold_mariano({{3}}, 0).has_value());
  EXPECT_THROW(diebold_mariano({{1, NAN}}, 0), std::invalid_argument);
  EXPECT_EQ(p_value_text(0.00312), "p = 0.0031");
  EXPECT_EQ(p_value_text(0.0), "p < 1e-16"); // erfc underflows: not "p = 0"
}

TEST(DieboldMariano, NeweyWestKeepsTheSizeUnderAutocorrelation) {
  // Equal accuracy, AR(1) differentials (phi 0.5): the 5 % test must reject
  // about 5 % of 2000 replications with Newey-West, far more without it.
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g(0, 1);
  const int T = 300, R = 2000, L = newey_west_lags(T, 1);
  int with = 0, without = 0;
  for (int r = 0; r < R; ++r) {
    std::vector<double> d(T);
    double x = g(rng);
    for (auto &v : d)
      v = x = 0.5 * x + g(rng);
    with += diebold_mariano({d}, L)->p_value < 0.05;
    without += diebold_mariano({d}, 0)->p_value < 0.05;
  }
  // The Bartlett weights with L = 5 recover 2.34 of the long-run variance
  // 3 gamma_0 (1 + 2 sum (1 - k/6) 0.5^k against (1 + phi) / (1 - phi)), so
  // the test rejects at |DM| > 1.96 sqrt(2.34 / 3) = 1.73: 8.3 % expected, a
  // little more with the estimate's noise (binomial sd 0.6 % here). Without
  // lags it sees a third of the variance: |DM| > 1.13, 26 %.
  EXPECT_LT(with, 0.12 * R) << with << " without " << without;
  EXPECT_GT(with, 0.05 * R) << with;
  EXPECT_GT(without, 0.22 * R) << without;
}
