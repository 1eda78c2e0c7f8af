// BOA and ML-Poly (online_aggregation.hpp) against opera's formulas worked
// by hand over two outcomes.
#include "chaostrack/predictor/online_aggregation.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace chaostrack::predictor;

TEST(OnlineAggregation, BoaTwoUpdatesByHand) {
  BernsteinAggregation boa(3);
  for (double w : boa.weights())
    EXPECT_DOUBLE_EQ(w, 1.0 / 3);
  // Expert 2 asleep (regret 0) keeps the prior's share while it has none.
  boa.update({1.0, -0.5, 0.0});
  double e0 = 2.2, e1 = 2.2 * 0.25;
  double R0 = 1.0 - 1.0 / std::sqrt(e0), R1 = -0.5 - 0.25 / std::sqrt(e1);
  auto logw = [](double e, double R) { return -0.5 * std::log(e) + R / std::sqrt(e); };
  double a = std::exp(logw(e0, R0)), b = std::exp(logw(e1, R1));
  EXPECT_NEAR(boa.weights()[0], (2.0 / 3) * a / (a + b), 1e-14);
  EXPECT_NEAR(boa.weights()[1], (2.0 / 3) * b / (a + b), 1e-14);
  EXPECT_NEAR(boa.weights()[2], 1.0 / 3, 1e-14);
  boa.update({-0.2, 0.4, 0.3});
  e0 += 2.2 * 0.04, e1 += 2.2 * 0.16;
  const double e2 = 2.2 * 0.09;
  R0 += -0.2 - 0.04 / std::sqrt(e0);
  R1 += 0.4 - 0.16 / std::sqrt(e1);
  const double R2 = 0.3 - 0.09 / std::sqrt(e2);
  a = std::exp(logw(e0, R0)), b = std::exp(logw(e1, R1));
  const double c = std::exp(logw(e2, R2));
  EXPECT_NEAR(boa.weights()[0], a / (a + b + c), 1e-14);
  EXPECT_NEAR(boa.weights()[1], b / (a + b + c), 1e-14);
  EXPECT_NEAR(boa.weights()[2], c / (a + b + c), 1e-14);
}

TEST(OnlineAggregation, MlPolyTwoUpdatesByHand) {
  PolynomialAggregation poly(2);
  // No expert with positive regret: uniform.
  poly.update({-1.0, -2.0});
  EXPECT_DOUBLE_EQ(poly.weights()[0], 0.5);
  EXPECT_DOUBLE_EQ(poly.weights()[1], 0.5);
  // R = (2, -1.5); B: 4 then 9; eta^-1 = (1 + 4) + (9 + 5), (4 + 4) + (0.25 + 5).
  poly.update({3.0, 0.5});
  const double eta0 = 1 / (std::exp(-700.0) + 1 + 4 + 9 + 5);
  EXPECT_NEAR(poly.weights()[0], 1.0, 1e-15); // the only one with positive regret
  EXPECT_NEAR(poly.weights()[1], 0.0, 1e-15);
  poly.update({-1.0, 2.0}); // R = (1, 0.5), B stays 9
  const double eta0b = 1 / (1 / eta0 + 1);
  const double eta1 = 1 / (1 / (1 / (std::exp(-700.0) + 4 + 4 + 0.25 + 5)) + 4);
  const double w0 = eta0b * 1, w1 = eta1 * 0.5;
  EXPECT_NEAR(poly.weights()[0], w0 / (w0 + w1), 1e-14);
  EXPECT_NEAR(poly.weights()[1], w1 / (w0 + w1), 1e-14);
}
