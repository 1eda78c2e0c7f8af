// Significant points, spatiotemporal features and weights (Eqs. 15-17, 22).
#include "chaostrack/predictor/otp_ssct/spatiotemporal.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace chaostrack::predictor;

namespace {

TEST(SignificantPoints, ConstructedSeries) {
  // 10 10 10 12 12 12 12 15 15 15: relative changes 2/11 at j = 3, then 3/13.5 at 7.
  Eigen::VectorXd x(10);
  x << 10, 10, 10, 12, 12, 12, 12, 15, 15, 15;
  EXPECT_EQ(significant_points(x, 0.15, 1, 1e-9), (std::vector<int>{3, 7}));
  // sigma 5: from 0 the first j >= 5 with a change >= 0.15 is 5 (12 vs 10), then 10+ is out.
  EXPECT_EQ(significant_points(x, 0.15, 5, 1e-9), (std::vector<int>{5}));
  // A threshold above every change: none.
  EXPECT_TRUE(significant_points(x, 0.5, 1, 1e-9).empty());
  // Near zero the floor keeps the ratio bounded.
  Eigen::VectorXd z(4);
  z << 1e-12, -1e-12, 1e-12, -1e-12;
  EXPECT_TRUE(significant_points(z, 0.5, 1, 1e-3).empty());
  EXPECT_THROW(significant_points(x, 0.1, 0, 1e-9), std::invalid_argument);
}

TEST(SpatiotemporalFeatures, StepUpAtEachSignificantPointAndRiseWithRecency) {
  Eigen::VectorXd f(9);
  spatiotemporal_features(9, {3, 6}, f);
  const auto a = [](int l) { return 1 / (1 + std::exp(-10.0 * l / 8 + 5)); };
  EXPECT_NEAR(f[0], a(0) / 3, 1e-15);
  EXPECT_NEAR(f[2], a(2) / 3, 1e-15);
  EXPECT_NEAR(f[3], 2 * a(3) / 3, 1e-15);
  EXPECT_NEAR(f[8], a(8), 1e-15);
  EXPECT_NEAR(a(0), 0.0067, 1e-4); // READING-NOTES: from ~0.007 ...
  EXPECT_NEAR(a(8), 0.9933, 1e-4); // ... to ~0.993
  for (int l = 1; l < 9; ++l)
    EXPECT_GT(f[l], f[l - 1]);
}

TEST(SpatiotemporalWeights, SumToOneAndFollowEquation22) {
  const VolterraStructure s(2, 2, 2); // phase point n uses samples n and n - 2
  Eigen::VectorXd d(7);
  d << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7;
  Eigen::VectorXd beta(4);
  spatiotemporal_weights(s, d, 2, 4, beta);
  EXPECT_NEAR(beta.sum(), 1.0, 1e-15);
  const auto b = [&](int n) { return d[n] + d[n - 2] + d[n] * d[n] + d[n - 2] * d[n - 2]; };
  const double total = b(2) + b(3) + b(4) + b(5);
  for (int l = 0; l < 4; ++l)
    EXPECT_NEAR(beta[l], b(2 + l) / total, 1e-15);
  EXPECT_THROW(spatiotemporal_weights(s, d, 1, 4, beta), std::invalid_argument);
}

} // namespace
