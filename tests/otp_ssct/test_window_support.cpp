// Late samples in a window: the grid offset of a late sample, the
// stand-ins refilled around it and the continuation after it, against hand
// computations and an independent least-squares fit; a window predictor fed
// every sample late still predicts a straight line exactly.
#include "chaostrack/predictor/otp_ssct/robust_otp_ssct.hpp"
#include "chaostrack/predictor/otp_ssct/window_support.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <random>
#include <vector>

using namespace chaostrack::predictor;

TEST(LateOffset, CountsSamplesBackOnTheGridOnly) {
  EXPECT_EQ(late_offset(10.0, 10.2, 10.0), 0);
  EXPECT_EQ(late_offset(10.0, 10.2, 9.4), 3);
  EXPECT_FALSE(late_offset(10.0, 10.2, 9.5));  // between samples
  EXPECT_FALSE(late_offset(10.0, 10.2, 10.2)); // newer than the last step
  EXPECT_FALSE(late_offset(10.0, 10.0, 9.0));  // no grid (no step yet)
  EXPECT_FALSE(late_offset(0.0, 1e-9, -1.0));  // 1e9 samples back
}

TEST(Standins, RefilledBetweenObservedSamplesAndContinuedAfterTheNewest) {
  // Observed 0, 1, 2 at indices 0..2; stand-ins (9) at 3..5; 4 arrives at 4:
  // index 3 is interpolated (3), index 5 continues at the slope of the
  // observed (exactly 1 on this line): 5.
  std::vector<double> v = {0, 1, 2, 9, 9, 9};
  std::vector<char> o = {1, 1, 1, 0, 1, 0};
  v[4] = 4;
  refill_standins(
      4, 6, o.data(), [&](int i) { return v[i]; }, [&](int i, double x) { v[i] = x; });
  EXPECT_EQ(v, (std::vector<double>{0, 1, 2, 3, 4, 5}));
  // Between two observed on both sides: both gaps are straight lines.
  v = {0, 9, 9, 6, 9, 2};
  o = {1, 0, 0, 1, 0, 1};
  refill_standins(
      3, 6, o.data(), [&](int i) { return v[i]; }, [&](int i, double x) { v[i] = x; });
  EXPECT_EQ(v, (std::vector<double>{0, 2, 4, 6, 4, 2}));
}

TEST(Standins, TheContinuationIsTheLeastSquaresLineThroughTheNewestObserved) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0, 1);
  std::vector<double> v(20);
  std::vector<char> o(20, 1);
  for (int i = 0; i < 20; ++i)
    v[i] = 3 + 0.7 * i + noise(rng);
  o[19] = o[16] = 0; // stand-ins at 16 and 19 are skipped
  // Independently: the line through the newest kSlopeSamples observed, by QR.
  Eigen::MatrixXd A(kSlopeSamples, 2);
  Eigen::VectorXd b(kSlopeSamples);
  int row = 0, newest = -1;
  for (int i = 19; i >= 0 && row < kSlopeSamples; --i)
    if (o[i]) {
      newest = newest < 0 ? i : newest;
      A.row(row) << 1.0, i;
      b[row++] = v[i];
    }
  const Eigen::Vector2d line = A.colPivHouseholderQr().solve(b);
  const double expected = v[newest] + line[1] * (20 - newest);
  EXPECT_NEAR(continue_series(20, o.data(), [&](int i) { return v[i]; }), expected, 1e-12);
  // One observed sample: held.
  std::vector<char> one(20, 0);
  one[7] = 1;
  EXPECT_EQ(continue_series(20, one.data(), [&](int i) { return v[i]; }), v[7]);
}

TEST(WindowHistory, ALateSampleFillsItsStandinOnce) {
  WindowHistory h;
  EXPECT_TRUE(h.insert(2, 5.0)); // empty: starts the history, 3 slots
  EXPECT_EQ(h.values, (std::vector<double>{5, 5, 5}));
  EXPECT_EQ(h.observed, (std::vector<char>{1, 0, 0}));
  EXPECT_FALSE(h.insert(2, 6.0)); // observed now
  EXPECT_FALSE(h.insert(3, 6.0)); // not kept
  EXPECT_TRUE(h.insert(0, 7.0));  // the newest: the one between becomes 6
  EXPECT_EQ(h.values, (std::vector<double>{5, 6, 7}));
  EXPECT_FALSE(h.insert(0, std::nan("")));
}

// A constant delay of 2 samples: at every step the newest 2 samples are
// stand-ins, filled as they arrive. On a line the stand-ins are exact, so
// the robust OTP-SSCT still predicts the next sample exactly.
TEST(WindowPredictor, EverySampleTwoStepsLateStillPredictsALine) {
  RobustOtpSsctPredictor p(RobustOtpSsctOptions{});
  const auto x = [](int i) { return 100 - 7.5 * i; };
  int predicted = 0;
  for (int i = 0; i < 80; ++i) {
    if (i >= 2) {
      ASSERT_TRUE(p.insert(0.5 * (i - 2), x(i - 2))) << "sample " << i - 2;
    }
    const auto prediction = p.step(0.5 * i, std::nullopt, 0.5 * (i + 1));
    if (prediction) {
      EXPECT_NEAR(*prediction, x(i + 1), 1e-6) << "step " << i;
      ++predicted;
    }
  }
  EXPECT_GT(predicted, 40);
}
