// The robust OTP-SSCT: its prediction recomputed from the window by hand
// (normalisation, increments, features, the ridge at its chosen lambda), and
// its limits: a line exactly, a random walk no worse than persistence.
#include "chaostrack/predictor/otp_ssct/robust_otp_ssct.hpp"
#include "chaostrack/predictor/parameters.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace chaostrack::predictor;

namespace {
RobustOtpSsctOptions fixed_window(int window) {
  RobustOtpSsctOptions o;
  o.window = window;
  o.dynamic_window = false;
  o.delay = 1;
  o.memory = 2;
  return o;
}
} // namespace

TEST(RobustOtpSsct, PredictionIsTheRidgeOnIncrementsRecomputedByHand) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0, 0.3);
  std::vector<double> x;
  for (int i = 0; i < 80; ++i)
    x.push_back(50 * std::sin(0.07 * i) + 2.0 * i + g(rng));
  const int W = 30;
  RobustOtpSsctPredictor p(fixed_window(W));
  for (int i = 0; i < 80; ++i) {
    const auto prediction = p.step(i, x[i], i + 1);
    if (i < W - 1) {
      EXPECT_FALSE(prediction.has_value());
      continue;
    }
    ASSERT_TRUE(prediction.has_value());
    if (i % 17 != 0)
      continue;
    const VolterraStructure &s = *p.structure();
    // The window, centred on its mean and scaled by its largest deviation.
    Eigen::VectorXd raw(W);
    for (int k = 0; k < W; ++k)
      raw[k] = x[i - W + 1 + k];
    const double centre = raw.mean(), scale = (raw.array() - centre).abs().maxCoeff();
    const Eigen::VectorXd z = (raw.array() - centre) / scale;
    Eigen::VectorXd u = Eigen::VectorXd::Zero(W);
    for (int k = 1; k < W; ++k)
      u[k] = z[k] - z[k - 1];
    const double us = u.cwiseAbs().maxCoeff();
    u /= us;
    // Rows: phase points of increments ending at 2..W-2 (the longest span,
    // memory 2 and one sample for the increment), targets the next increment.
    const int first = 2, rows = W - 1 - first, D = s.kernel_count();
    Eigen::MatrixXd X(rows, D);
    Eigen::VectorXd y(rows);
    for (int r = 0; r < rows; ++r) {
      Eigen::RowVectorXd row(D);
      s.features(u, first + r, row);
      X.row(r) = row;
      y[r] = u[first + r + 1];
    }
    const double lambda = p.last_fit().lambda;
    const Eigen::VectorXd h = (X.transpose() * X + lambda * Eigen::MatrixXd::Identity(D, D))
                                  .ldlt()
                                  .solve(X.transpose() * y);
    Eigen::RowVectorXd newest(D);
    s.features(u, W - 1, newest);
    const double expected = centre + scale * (z[W - 1] + us * newest.dot(h));
    EXPECT_NEAR(*prediction, expected, 1e-9 * scale) << "step " << i;
  }
}

TEST(RobustOtpSsct, AStraightLineIsPredictedExactly) {
  RobustOtpSsctPredictor p(RobustOtpSsctOptions{});
  for (int i = 0; i < 60; ++i) {
    const auto prediction = p.step(0.5 * i, 100 - 7.5 * i, 0.5 * (i + 1));
    if (prediction) {
      EXPECT_NEAR(*prediction, 100 - 7.5 * (i + 1), 1e-6) << "step " << i;
    }
  }
  ScalarForecast f;
  ASSERT_TRUE(p.forecast({30.0, 32.0}, f));
  EXPECT_NEAR(f.mean[0], 100 - 7.5 * 60, 1e-6);
  EXPECT_NEAR(f.mean[1], 100 - 7.5 * 64, 1e-5);
}

TEST(RobustOtpSsct, ARandomWalkShrinksToPersistence) {
  // Increments are independent: nothing beats persistence, and the ridge
  // must not do much worse (1.01-1.03 times over seeds 11-13; with the
  // paper's window of 20 and its dynamic shrinking to 10, 1.05-1.33).
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0, 1);
  double x = 0, ours = 0, persistence = 0;
  RobustOtpSsctPredictor p(RobustOtpSsctOptions{});
  std::optional<double> prediction;
  int scored = 0;
  for (int i = 0; i < 1500; ++i) {
    const double next = x + g(rng);
    if (prediction) {
      ours += std::pow(*prediction - next, 2);
      persistence += std::pow(x - next, 2);
      ++scored;
    }
    x = next;
    prediction = p.step(i, x, i + 1);
  }
  ASSERT_GT(scored, 1400);
  EXPECT_LT(std::sqrt(ours / persistence), 1.05);
}

TEST(RobustOtpSsct, MissingSamplesAndOutliersGiveFiniteBoundedPredictions) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0, 1);
  RobustOtpSsctPredictor p(RobustOtpSsctOptions{});
  for (int i = 0; i < 300; ++i) {
    std::optional<double> value = 30.0 * i + g(rng) + (i % 37 == 0 ? 200.0 : 0.0);
    if (i % 11 == 4 || (i > 150 && i < 156))
      value.reset();
    const auto prediction = p.step(i, value, i + 1);
    if (prediction) {
      EXPECT_TRUE(std::isfinite(*prediction));
      EXPECT_LT(std::abs(*prediction - 30.0 * (i + 1)), 400.0) << "step " << i;
    }
  }
}

TEST(RobustOtpSsct, BadOptionsAreRefusedNamingTheKey) {
  RobustOtpSsctOptions o;
  o.order = 5;
  try {
    RobustOtpSsctPredictor p(o);
    FAIL() << "order 5 accepted";
  } catch (const ParameterError &e) {
    EXPECT_EQ(e.key(), "order");
  }
  o = {};
  o.reselect = -1;
  EXPECT_THROW(RobustOtpSsctPredictor{o}, ParameterError);
}
