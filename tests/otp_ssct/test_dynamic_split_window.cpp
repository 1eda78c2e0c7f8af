// DTW (Eq. 5) and the window-length rule (Eqs. 6-13).
#include "chaostrack/predictor/otp_ssct/dynamic_split_window.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace chaostrack::predictor;

namespace {

Eigen::VectorXd v(std::initializer_list<double> values) {
  Eigen::VectorXd out(values.size());
  int i = 0;
  for (double x : values)
    out[i++] = x;
  return out;
}

TEST(Dtw, HandComputedSmallCases) {
  EXPECT_DOUBLE_EQ(dtw_distance(v({1, 2, 3}), v({1, 2, 3})), 0.0);
  // [0, 1] vs [0, 0, 1]: the warp repeats 0, cost 0.
  EXPECT_DOUBLE_EQ(dtw_distance(v({0, 1}), v({0, 0, 1})), 0.0);
  // [0] vs [1, 2]: path (1,1), (1,2): 1 + 4 = 5.
  EXPECT_DOUBLE_EQ(dtw_distance(v({0}), v({1, 2})), std::sqrt(5.0));
  // [1, 3] vs [2, 2]: best path diagonal: 1 + 1 = 2.
  EXPECT_DOUBLE_EQ(dtw_distance(v({1, 3}), v({2, 2})), std::sqrt(2.0));
  // [0, 2, 0] vs [1, 1]: p(1,1)=1, p(2,1)=1+1=2, p(1,2)=1+1=2, p(2,2)=1+1=2,
  // p(3,1)=2+1=3, p(3,2)=1+min(2,2,3)=3.
  EXPECT_DOUBLE_EQ(dtw_distance(v({0, 2, 0}), v({1, 1})), std::sqrt(3.0));
}

TEST(Dtw, IsSymmetric) {
  const Eigen::VectorXd a = v({0.3, -1, 2, 5, 4.5}), b = v({1, 1, 3, -2});
  EXPECT_DOUBLE_EQ(dtw_distance(a, b), dtw_distance(b, a));
  EXPECT_THROW(dtw_distance(Eigen::VectorXd(), b), std::invalid_argument);
}

TEST(WindowRule, LengthFollowsRVAndRE) {
  WindowRule r;
  r.base = 20;
  r.min_length = 10;
  r.max_length = 40;
  r.delta = 0.2;
  r.epsilon = 0.3;
  EXPECT_EQ(r.length(0.1, 0.1), 20);   // both below their thresholds: w
  EXPECT_EQ(r.length(0.5, 0.1), 25);   // 20 + 0.5 * 10
  EXPECT_EQ(r.length(0.1, -0.4), 16);  // 20 - 0.4 * 10
  EXPECT_EQ(r.length(0.5, 0.5), 30);   // 20 + (0.5 + 0.5) * 10
  EXPECT_EQ(r.length(-3.0, 0.0), 10);  // clamped below
  EXPECT_EQ(r.length(10.0, 10.0), 40); // clamped above
  EXPECT_EQ(r.length(0.26, 0.0), 23);  // 22.6 rounds to 23
  WindowRule bad = r;
  bad.min_length = 30;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(DynamicSplitWindow, AdjustsOnlyWhenTheShapeChanges) {
  WindowRule r;
  r.base = 10;
  r.min_length = 6;
  r.max_length = 30;
  DynamicSplitWindow w(r, 0.0); // data-driven threshold
  Eigen::VectorXd series(60);
  for (int i = 0; i < 60; ++i)
    series[i] = i < 30 ? 0.1 * i : 3.0 + 2.0 * std::sin(0.9 * (i - 30)); // a new maneuver at 30
  const Eigen::VectorXd errors = Eigen::VectorXd::Constant(60, 0.1);
  w.reset(series.head(10), errors.head(10));
  EXPECT_NEAR(w.threshold(), 3 * std::sqrt(10.0) * 0.1, 1e-12);
  for (int k = 10; k < 28; ++k) // steady motion: the shape does not change
    EXPECT_EQ(w.update(series.head(k + 1), errors.head(k + 1)), 10) << k;
  EXPECT_EQ(w.adjustments(), 0);
  int k = 28;
  for (; k < 60 && w.adjustments() == 0; ++k)
    w.update(series.head(k + 1), errors.head(k + 1));
  EXPECT_EQ(w.adjustments(), 1);
  EXPECT_LT(k, 45); // the maneuver was noticed
  EXPECT_GT(w.last_distance(), w.threshold());
  EXPECT_GT(w.length(), 10); // more volatile: a longer window (R_V > 0)
  // Read literally (no centring), the drift alone triggers adjustments.
  r.centre = false;
  DynamicSplitWindow literal(r, 0.0);
  literal.reset(series.head(10), errors.head(10));
  for (int j = 10; j < 28; ++j)
    literal.update(series.head(j + 1), errors.head(j + 1));
  EXPECT_GT(literal.adjustments(), 0);
}

} // namespace
