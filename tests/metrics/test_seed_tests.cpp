// Tests across seeds against closed forms: the paired t test of log RMSE
// ratios (Student's t with 2 degrees of freedom has a closed-form CDF), the
// exact signed-rank distribution by counting, Holm's adjustment by hand.
#include "chaostrack/metrics/seed_tests.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

using namespace chaostrack::metrics;

TEST(SeedTests, PairedTOnLogRatiosMatchesTheClosedForm) {
  // Log ratios ln 2, ln 2, ln 4: mean 4 ln2 / 3, sd ln2 / sqrt(3).
  const auto t = seed_test({2, 4, 8}, {1, 2, 2});
  ASSERT_TRUE(t);
  const double mean = 4 * std::log(2.0) / 3, sd = std::log(2.0) / std::sqrt(3.0);
  const double stat = mean / (sd / std::sqrt(3.0)); // 4
  EXPECT_NEAR(t->mean_log_ratio, mean, 1e-14);
  EXPECT_NEAR(t->t_statistic, stat, 1e-12);
  // Two degrees of freedom: two-sided p = 1 - |t| / sqrt(2 + t^2).
  EXPECT_NEAR(t->t_p_value, 1 - stat / std::sqrt(2 + stat * stat), 1e-12);
  EXPECT_NEAR(t->rmse_ratio, std::sqrt((4 + 16 + 64) / 9.0), 1e-14);
  EXPECT_EQ(t->seeds, 3u);
  EXPECT_EQ(seed_verdict(*t), "too few seeds to tell (3 < 5)");
}

TEST(SeedTests, SignedRankIsExactByCountingAndNormalWithTies) {
  EXPECT_DOUBLE_EQ(wilcoxon_exact_p(15, 5), 2.0 / 32); // all 5 positive: one subset of 32
  EXPECT_DOUBLE_EQ(wilcoxon_exact_p(21, 6), 2.0 / 64);
  EXPECT_DOUBLE_EQ(wilcoxon_exact_p(1, 5), 2 * 2.0 / 32); // {} and {1}
  EXPECT_DOUBLE_EQ(wilcoxon_exact_p(7.5, 5), 1.0);        // the middle
  // Ratios 2, 3, 1/4, 5, 6, 7: ranks of |log| 1, 2, 3, 4, 5, 6; W+ = 18.
  const auto t = seed_test({2, 3, 1, 5, 6, 7}, {1, 1, 4, 1, 1, 1});
  EXPECT_EQ(t->wilcoxon_statistic, 18);
  EXPECT_TRUE(t->wilcoxon_exact);
  EXPECT_DOUBLE_EQ(t->wilcoxon_p_value, wilcoxon_exact_p(18, 6));
  // Ties (three ratios of 2, two of 1/2: midranks): the normal with the
  // tie term sum(t^3 - t) / 48 = (24 + 6) / 48 and continuity correction.
  const auto tied = seed_test({2, 2, 2, 1, 1}, {1, 1, 1, 2, 2});
  EXPECT_FALSE(tied->wilcoxon_exact);
  // |log| all equal: midrank 3 each; W+ = 9; mean 7.5; var 5 * 6 * 11 / 24 - 120 / 48.
  EXPECT_DOUBLE_EQ(tied->wilcoxon_statistic, 9);
  const double z = (9 - 7.5 - 0.5) / std::sqrt(13.75 - 2.5);
  EXPECT_NEAR(tied->wilcoxon_p_value, std::erfc(z / std::sqrt(2.0)), 1e-12);
}

TEST(SeedTests, TheBootstrapIsSeededAndBracketsThePooledRatio) {
  const std::vector<double> a = {1.1, 0.9, 1.3, 1.2, 1.0, 1.4, 0.95, 1.05},
                            b = {1.0, 1.0, 1.0, 1.1, 0.9, 1.2, 1.0, 1.0};
  const auto one = seed_test(a, b, 11), again = seed_test(a, b, 11), other = seed_test(a, b, 12);
  EXPECT_EQ(one->ratio_lower, again->ratio_lower);
  EXPECT_EQ(one->ratio_upper, again->ratio_upper);
  EXPECT_NE(one->ratio_lower, other->ratio_lower);
  EXPECT_LT(one->ratio_lower, one->rmse_ratio);
  EXPECT_GT(one->ratio_upper, one->rmse_ratio);
  // Every seed the same ratio (the seeds did not vary the data): the interval
  // is that ratio, and no verdict.
  const auto same = seed_test({2, 4, 6, 8, 10}, {1, 2, 3, 4, 5});
  EXPECT_NEAR(same->ratio_lower, 2, 1e-14);
  EXPECT_NEAR(same->ratio_upper, 2, 1e-14);
  EXPECT_TRUE(same->identical);
  EXPECT_EQ(seed_verdict(*same),
            "the same ratio in every run (the runs do not vary them): no test");
}

TEST(SeedTests, CopiesUpToRoundingAreNoTestButRunsThatDifferBy1e9Are) {
  // Table 4's deterministic baselines: 50 copies of 0.3 / 0.0384. The mean of
  // the log ratios rounds, leaving a variance of about 1e-30 and, before the
  // guard, p = 0 ("worse, p < 1e-16").
  const std::vector<double> a(50, 0.3), b(50, 0.0384);
  const auto copies = seed_test(a, b);
  ASSERT_TRUE(copies);
  EXPECT_TRUE(copies->identical);
  EXPECT_EQ(copies->t_p_value, 1);
  EXPECT_EQ(copies->wilcoxon_p_value, 1);
  EXPECT_NEAR(copies->rmse_ratio, 0.3 / 0.0384, 1e-12);
  EXPECT_EQ(copies->ratio_lower, copies->rmse_ratio);
  EXPECT_EQ(copies->ratio_upper, copies->rmse_ratio);
  EXPECT_EQ(seed_verdict(*copies).rfind("the same ratio in every run", 0), 0u);
  // Runs that differ by 1e-9 relative are runs that differ: a test, and with
  // A's ratio larger in every run, "worse".
  std::vector<double> near(a);
  for (std::size_t i = 0; i < near.size(); ++i)
    near[i] *= 1 + 1e-9 * static_cast<double>(i % 7 + 1);
  const auto differ = seed_test(near, b);
  EXPECT_FALSE(differ->identical);
  EXPECT_LT(differ->t_p_value, 1e-10);
  EXPECT_LT(differ->wilcoxon_p_value, 1e-8); // tied ranks: the normal approximation
  EXPECT_EQ(seed_verdict(*differ), "worse");
}

TEST(SeedTests, HolmAdjustsStepDownAndVerdictsUseIt) {
  const auto adjusted = holm_adjust({0.01, 0.04, 0.03});
  ASSERT_EQ(adjusted.size(), 3u);
  EXPECT_DOUBLE_EQ(adjusted[0], 0.03); // 3 x 0.01
  EXPECT_DOUBLE_EQ(adjusted[2], 0.06); // 2 x 0.03
  EXPECT_DOUBLE_EQ(adjusted[1], 0.06); // max(0.06, 1 x 0.04)
  EXPECT_TRUE(holm_adjust({}).empty());
  SeedTest t;
  t.seeds = 6;
  t.mean_log_ratio = -0.2;
  t.holm_p_value = 0.01;
  EXPECT_EQ(seed_verdict(t), "better");
  t.holm_p_value = 0.2;
  EXPECT_EQ(seed_verdict(t), "indistinguishable at 5 %");
}

TEST(SeedTests, BadInputIsRefused) {
  EXPECT_FALSE(seed_test({1}, {2}));
  EXPECT_THROW(seed_test({1, 2}, {1}), std::invalid_argument);
  EXPECT_THROW(seed_test({1, 0}, {1, 1}), std::invalid_argument);
  EXPECT_THROW(seed_test({1, NAN}, {1, 1}), std::invalid_argument);
  EXPECT_THROW(wilcoxon_exact_p(3, 0), std::invalid_argument);
}

// The sign test by hand: 5 of 6 pairs lower, P(X >= 5) = 7 / 64 for X ~
// binomial(6, 1/2), two-sided 14 / 64; ties left out of n.
TEST(SignTest, ExactBinomialByHand) {
  const auto t = chaostrack::metrics::sign_test({1, 2, 3, 4, 5, 6, 7}, {2, 3, 4, 5, 6, 5, 7});
  EXPECT_EQ(t.pairs, 7u);
  EXPECT_EQ(t.lower, 5u);
  EXPECT_EQ(t.higher, 1u);
  EXPECT_NEAR(t.p_value, 14.0 / 64.0, 1e-15);
  EXPECT_EQ(chaostrack::metrics::sign_verdict(t),
            "cannot tell at 5 %: lower in 5 of 7 seeds, higher in 1 (sign test p = 0.219)");
  const auto all = chaostrack::metrics::sign_test({1, 1, 1, 1, 1, 1}, {2, 2, 2, 2, 2, 2});
  EXPECT_NEAR(all.p_value, 2.0 / 64.0, 1e-15);
  EXPECT_EQ(chaostrack::metrics::sign_verdict(all).rfind("better: lower in 6 of 6", 0), 0u);
  const auto worse = chaostrack::metrics::sign_test({2, 2, 2, 2, 2, 2}, {1, 1, 1, 1, 1, 1});
  EXPECT_EQ(chaostrack::metrics::sign_verdict(worse).rfind("worse: lower in 0 of 6", 0), 0u);
  EXPECT_EQ(chaostrack::metrics::sign_verdict(chaostrack::metrics::sign_test({1, 2}, {2, 3})),
            "too few seeds to tell (2 < 5)");
  EXPECT_THROW(chaostrack::metrics::sign_test({1}, {1, 2}), std::invalid_argument);
}
