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
  EXPECT_NEAR(dm->uncorrected, 2.5 / std::sqrt(1.5625 / 4), 1e-12); // 4
  // HLN: DM* = 4 sqrt((4 + 1 - 2) / 4) = 2 sqrt(3), against t with 3 degrees
  // of freedom, whose two-sided p at x sqrt(3) is 1 - (2 / pi) (x / (1 + x^2)
  // + atan x): here x = 2.
  EXPECT_NEAR(dm->statistic, 2 * std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(dm->p_value, 1 - 2 / M_PI * (0.4 + std::atan(2.0)), 1e-12);
  // At h = 2: factor (4 + 1 - 4 + 2 / 4) / 4 = 3 / 8.
  EXPECT_NEAR(diebold_mariano({{1, 2, 3, 4}}, 1, 2)->statistic, 4 * std::sqrt(3.0 / 8), 1e-12);
  EXPECT_EQ(dm->samples, 4u);
  // Two runs: lags only within a run, gamma_1 = (0.75 + 0.75) / 4.
  const auto runs = diebold_mariano({{1, 2}, {3, 4}}, 1);
  EXPECT_NEAR(runs->uncorrected, 2.5 / std::sqrt((1.25 + 0.375) / 4), 1e-12);
  EXPECT_EQ(newey_west_lags(100, 1), 4);
  EXPECT_EQ(newey_west_lags(100, 25), 24);
  EXPECT_FALSE(diebold_mariano({{3, 3, 3}}, 2).has_value()); // no variance: no test
  EXPECT_FALSE(diebold_mariano({{3}}, 0).has_value());
  EXPECT_THROW(diebold_mariano({{1, NAN}}, 0), std::invalid_argument);
  EXPECT_THROW(diebold_mariano({{1, 2}}, 0, 0), std::invalid_argument);
  EXPECT_EQ(p_value_text(0.00312), "p = 0.0031");
  EXPECT_EQ(p_value_text(0.0), "p < 1e-16"); // erfc underflows: not "p = 0"
}

TEST(DieboldMariano, CopiesOfOneRunTestAsOneRun) {
  // Ten runs that are copies of {1, 2, 3, 4} (the runs do not vary): the
  // statistic of the one run, not of 40 samples.
  const std::vector<std::vector<double>> copies(10, {1, 2, 3, 4});
  const auto one = diebold_mariano({{1, 2, 3, 4}}, 1), ten = diebold_mariano(copies, 1);
  ASSERT_TRUE(ten.has_value());
  EXPECT_EQ(ten->samples, 4u);
  EXPECT_EQ(ten->copies, 9u);
  EXPECT_EQ(ten->statistic, one->statistic);
  EXPECT_EQ(ten->p_value, one->p_value);
  // A run that differs by 1e-9 relative is a run of its own.
  auto differ = copies;
  differ[3][2] *= 1 + 1e-9;
  EXPECT_EQ(diebold_mariano(differ, 1)->copies, 8u);
  // Constant differentials up to rounding: no test.
  EXPECT_FALSE(diebold_mariano({{0.1 + 0.2, 0.3, 0.3, 0.1 + 0.2}}, 0).has_value());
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

TEST(DieboldMariano, TheSmallSampleCorrectionKeepsTheSizeOfShortRuns) {
  // Equal accuracy, 4-step differentials (MA(3)), 40 samples, lags h - 1:
  // the normal reference rejects far more than 5 % of 4000 replications
  // (Harvey, Leybourne and Newbold 1997, Table 1: about 11 % at T = 32,
  // h = 4); the corrected statistic against t(T - 1) rejects fewer.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0, 1);
  const int T = 40, h = 4, R = 4000;
  int corrected = 0, normal = 0;
  for (int r = 0; r < R; ++r) {
    std::vector<double> e(T + h - 1), d(T);
    for (auto &v : e)
      v = g(rng);
    for (int t = 0; t < T; ++t)
      d[t] = e[t] + e[t + 1] + e[t + 2] + e[t + 3];
    const auto dm = diebold_mariano({d}, h - 1, h);
    corrected += dm->p_value < 0.05;
    normal += std::erfc(std::abs(dm->uncorrected) / std::sqrt(2.0)) < 0.05;
  }
  RecordProperty("rejections", std::to_string(corrected) + " corrected, " + std::to_string(normal) +
                                   " normal, of " + std::to_string(R));
  EXPECT_GT(normal, 0.09 * R) << normal;
  EXPECT_LT(corrected, normal - 0.02 * R) << corrected << " against " << normal;
}
