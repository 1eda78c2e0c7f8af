// Metrics against hand computations on small vectors.
#include "chaostrack/metrics/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace chaostrack::metrics;

namespace {

TEST(Metrics, HandComputedSingleAxis) {
  // reference 1 2 3 4, prediction 1.5 2 2 4: errors 0.5 0 -1 0.
  Eigen::MatrixXd ref(4, 1), pred(4, 1);
  ref << 1, 2, 3, 4;
  pred << 1.5, 2, 2, 4;
  MetricOptions o;
  o.threshold = 0.4;
  o.block = 3;
  const auto m = evaluate(pred, {true, true, true, true}, ref, {true, true, true, true}, o);
  ASSERT_EQ(m.scored, 4u);
  const auto &a = m.axes[0];
  EXPECT_DOUBLE_EQ(a.mse, (0.25 + 0 + 1 + 0) / 4);
  EXPECT_DOUBLE_EQ(a.rmse, std::sqrt(1.25 / 4));
  EXPECT_DOUBLE_EQ(a.mae, 1.5 / 4);
  EXPECT_DOUBLE_EQ(*a.mape, (0.5 / 1 + 0 + 1.0 / 3 + 0) / 4);
  // R2 = 1 - SSE/SST, SST about the mean 2.5: 2.25 + 0.25 + 0.25 + 2.25 = 5.
  EXPECT_DOUBLE_EQ(*a.r2, 1 - 1.25 / 5);
  EXPECT_DOUBLE_EQ(m.rmse_3d, std::sqrt(1.25 / 4));
  EXPECT_DOUBLE_EQ(m.max_error_3d, 1.0);
  EXPECT_DOUBLE_EQ(m.fraction_above, 0.5);
  ASSERT_EQ(m.block_mae_3d.size(), 2u); // blocks of 3, then 1
  EXPECT_DOUBLE_EQ(m.block_mae_3d[0], 0.5);
  EXPECT_DOUBLE_EQ(m.block_mae_3d[1], 0.0);
}

TEST(Metrics, ThreeAxesWarmupAndMissingSamples) {
  Eigen::MatrixXd ref = Eigen::MatrixXd::Zero(5, 3), pred = Eigen::MatrixXd::Zero(5, 3);
  ref.row(0) << 9, 9, 9;
  pred.row(0) << 0, 0, 0; // inside the warm-up: ignored
  ref.row(1) << 10, 0, 0;
  pred.row(1) << 13, 4, 0; // |e| = 5
  ref.row(2) << 1, 1, 1;
  pred.row(2) << 100, 100, 100; // no prediction flagged: ignored
  ref.row(3) << 2, 2, 2;
  pred.row(3) << 2, 2, 3; // |e| = 1
  ref.row(4) << 7, 7, 7;
  pred.row(4) << 0, 0, 0; // reference missing: ignored
  MetricOptions o;
  o.warmup = 1;
  const auto m =
      evaluate(pred, {true, true, false, true, true}, ref, {true, true, true, true, false}, o);
  ASSERT_EQ(m.scored, 2u);
  EXPECT_DOUBLE_EQ(m.rmse_3d, std::sqrt((25.0 + 1.0) / 2));
  EXPECT_DOUBLE_EQ(m.max_error_3d, 5.0);
  EXPECT_DOUBLE_EQ(m.axes[0].mse, 9.0 / 2);
  EXPECT_DOUBLE_EQ(m.axes[1].mse, 16.0 / 2);
  EXPECT_DOUBLE_EQ(m.axes[2].mse, 1.0 / 2);
  EXPECT_DOUBLE_EQ(m.fraction_above, 0.5); // threshold 1: 5 > 1, 1 is not > 1
  // MAPE leaves out |reference| below the floor (axis y at row 1 is 0).
  EXPECT_DOUBLE_EQ(*m.axes[1].mape, (0.0 / 2) / 1);
  EXPECT_DOUBLE_EQ(*m.axes[0].mape, (3.0 / 10 + 0.0) / 2);
}

TEST(Metrics, UndefinedValuesAreAbsentNotNaN) {
  Eigen::MatrixXd ref = Eigen::MatrixXd::Constant(3, 1, 5.0), pred(3, 1);
  pred << 5, 6, 4;
  const auto m = evaluate(pred, {true, true, true}, ref, {true, true, true}, {});
  EXPECT_FALSE(m.axes[0].r2.has_value()); // constant reference: R2 undefined
  Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(3, 1);
  EXPECT_FALSE(evaluate(pred, {true, true, true}, zero, {true, true, true}, {}).axes[0].mape);
  const auto none = evaluate(pred, {false, false, false}, ref, {true, true, true}, {});
  EXPECT_EQ(none.scored, 0u);
  EXPECT_EQ(none.rmse_3d, 0.0);
}

TEST(Metrics, MapeLeavesOutReferencesBelowItsFloor) {
  // reference 0 2 4 (0 is below mape_floor), every error 1: MAPE averages
  // 1/2 and 1/4 over the two samples it can divide by, (0.5 + 0.25) / 2.
  Eigen::MatrixXd ref(3, 1), pred(3, 1);
  ref << 0, 2, 4;
  pred << 1, 3, 5;
  const auto m = evaluate(pred, {true, true, true}, ref, {true, true, true}, {});
  ASSERT_TRUE(m.axes[0].mape.has_value());
  EXPECT_DOUBLE_EQ(*m.axes[0].mape, 0.375);
  EXPECT_DOUBLE_EQ(m.axes[0].mae, 1.0); // every sample counts for the others
}

TEST(Metrics, BadInputThrows) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(3, 1), b = Eigen::MatrixXd::Zero(2, 1);
  EXPECT_THROW(evaluate(a, {true, true, true}, b, {true, true}, {}), std::invalid_argument);
  a(1, 0) = std::nan("");
  EXPECT_THROW(evaluate(a, {true, true, true}, a, {true, true, true}, {}), std::invalid_argument);
  MetricOptions o;
  o.block = 0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  // Finite values whose squared errors overflow: an error, not an infinite RMSE.
  Eigen::MatrixXd huge = Eigen::MatrixXd::Zero(3, 1);
  huge(2, 0) = 1e200;
  try {
    evaluate(huge, {true, true, true}, Eigen::MatrixXd::Zero(3, 1), {true, true, true}, {});
    FAIL() << "no error";
  } catch (const std::invalid_argument &e) {
    EXPECT_EQ(std::string(e.what()).substr(0, 63),
              "metrics: the squared errors overflow (largest error 1e+200 m): ");
  }
}

TEST(Metrics, TimingPercentiles) {
  const auto s = summarise_times({5, 1, 4, 2, 3});
  EXPECT_DOUBLE_EQ(s.median, 3.0);
  EXPECT_DOUBLE_EQ(s.p95, 4.8); // type 7: 4 + 0.8 (5 - 4)
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  EXPECT_DOUBLE_EQ(s.max, 5.0);
}

} // namespace
