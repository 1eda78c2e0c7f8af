// Adaptive conformal inference against its closed forms: Gibbs and Candes'
// Prop. 4.1 bound on the long-run miss rate, at every T and for any scores
// (i.i.d., shifting, adversarial); the finite-sample quantile by hand; bad
// settings named.
#include "chaostrack/predictor/calibration/adaptive_conformal.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

using chaostrack::predictor::AdaptiveConformal;

namespace {

// Runs the scores through and checks the bound after every outcome.
void expect_prop_4_1(const std::vector<double> &scores, double coverage, double gamma, int window) {
  AdaptiveConformal a(coverage, gamma, window);
  const double alpha = 1 - coverage;
  const double slack = std::max(alpha, 1 - alpha) + gamma;
  long misses = 0;
  for (std::size_t t = 0; t < scores.size(); ++t) {
    misses += a.update(scores[t]) ? 1 : 0;
    const double T = static_cast<double>(t + 1);
    ASSERT_LE(std::abs(misses / T - alpha), slack / (gamma * T) + 1e-12) << "T = " << T;
  }
  EXPECT_EQ(a.misses(), misses);
}

} // namespace

TEST(AdaptiveConformal, TheQuantileIsTheFiniteSampleOneByHand) {
  // alpha_t stays 0.3 to 1e-8, and (1 - alpha_t)(n + 1) is never near an integer.
  AdaptiveConformal a(0.7, 1e-9, 10);
  EXPECT_EQ(a.radius(), std::numeric_limits<double>::infinity()); // nothing seen: all of it
  for (double s : {5.0, 1.0, 4.0})
    a.update(s);
  // n = 3: ceil(0.7 * 4 = 2.8), the 3rd smallest of {1, 4, 5}.
  EXPECT_EQ(a.radius(), 5.0);
  a.update(2.0); // n = 4: ceil(0.7 * 5 = 3.5), the 4th smallest of {1, 2, 4, 5}
  EXPECT_EQ(a.radius(), 5.0);
  for (double s : {3.0, 6.0, 7.0})
    a.update(s); // n = 7: ceil(0.7 * 8 = 5.6), the 6th smallest of {1, ..., 7}
  EXPECT_EQ(a.radius(), 6.0);
  // A window of 3 forgets the oldest: the 3rd smallest of the last three.
  AdaptiveConformal b(0.7, 1e-9, 3);
  for (double s : {1.0, 2.0, 3.0, 100.0})
    b.update(s);
  EXPECT_EQ(b.radius(), 100.0); // {2, 3, 100}
  for (double s : {0.5, 1.0, 2.0})
    b.update(s);
  EXPECT_EQ(b.radius(), 2.0); // {0.5, 1, 2}: 100 is gone
}

TEST(AdaptiveConformal, TheLevelMovesByGammaTimesAlphaMinusTheMiss) {
  AdaptiveConformal a(0.9, 0.01, 50);
  EXPECT_DOUBLE_EQ(a.level(), 0.1);
  EXPECT_FALSE(a.update(1.0)); // radius +inf: covered, alpha_t += 0.01 * 0.1
  EXPECT_DOUBLE_EQ(a.level(), 0.101);
  for (int i = 0; i < 20; ++i)
    a.update(1.0);
  const double before = a.level();
  EXPECT_TRUE(a.update(1e9)); // far outside: a miss, alpha_t += 0.01 * (0.1 - 1)
  EXPECT_DOUBLE_EQ(a.level(), before - 0.009);
}

TEST(AdaptiveConformal, TheMissRateObeysProposition41WhateverTheScores) {
  std::mt19937_64 rng(11);
  std::exponential_distribution<double> exp1(1.0);
  std::vector<double> iid(3000), shift(3000), adversary(3000);
  for (std::size_t t = 0; t < iid.size(); ++t) {
    iid[t] = exp1(rng);
    shift[t] = exp1(rng) * (t < 1500 ? 1.0 : 20.0); // the errors grow twentyfold
    adversary[t] = (t / 50) % 2 ? 1e6 : 1e-6;       // bursts of huge and tiny misses
  }
  for (const auto &scores : {iid, shift, adversary})
    for (const double gamma : {0.005, 0.05})
      expect_prop_4_1(scores, 0.95, gamma, 200);
  // On i.i.d. scores the coverage is near its target at once: 95 % +- 1 %.
  AdaptiveConformal a(0.95, 0.005, 200);
  for (double s : iid)
    a.update(s);
  EXPECT_NEAR(1.0 - static_cast<double>(a.misses()) / a.outcomes(), 0.95, 0.01);
}

TEST(AdaptiveConformal, BadSettingsNameTheValue) {
  const auto message = [](double c, double g, int w) {
    try {
      AdaptiveConformal(c, g, w);
    } catch (const std::invalid_argument &e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(message(1.0, 0.01, 10), "coverage must be in (0, 1), got 1");
  EXPECT_EQ(message(0.9, 0.0, 10), "gamma must be > 0, got 0");
  EXPECT_EQ(message(0.9, 0.01, 0), "window must be >= 1, got 0");
}
