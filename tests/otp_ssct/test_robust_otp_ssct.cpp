// The robust OTP-SSCT: its prediction recomputed from the window by hand
// (normalisation, increments, features, the ridge at its chosen lambda), and
// its limits: a line exactly, a random walk no worse than persistence.
#include "chaostrack/predictor/otp_ssct/robust_otp_ssct.hpp"
#include "chaostrack/predictor/parameters.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <optional>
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

TEST(RobustOtpSsct, TheDirectFitOfALinearRecurrenceIsExactAtEveryHorizon) {
  // Increments u(n + 1) = 0.9 u(n): x(n + h) - x(n) = u(n) (0.9 + ... + 0.9^h)
  // is linear in the newest increment, so each horizon's own ridge (memory 1
  // or more, with the constant) reproduces it.
  RobustOtpSsctOptions o = fixed_window(30);
  o.forecast = RobustOtpSsctOptions::Forecast::direct;
  RobustOtpSsctPredictor p(o);
  std::vector<double> x = {0.0};
  double u = 10;
  for (int i = 1; i < 60; ++i, u *= 0.9)
    x.push_back(x.back() + u);
  for (int i = 0; i < 45; ++i)
    p.step(i, x[static_cast<std::size_t>(i)], i + 1);
  ScalarForecast f;
  ASSERT_TRUE(p.forecast({45, 48, 52}, f));
  EXPECT_NEAR(f.mean[0], x[45], 1e-6);
  EXPECT_NEAR(f.mean[1], x[48], 1e-6);
  EXPECT_NEAR(f.mean[2], x[52], 1e-6);
  double direct = 0;
  for (const auto &[key, value] : p.counters())
    if (key == "direct_fits")
      direct = value;
  EXPECT_EQ(direct, 2); // 4 and 8 samples ahead, each its own fit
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

namespace {
double counter(const RobustOtpSsctPredictor &p, const std::string &name) {
  for (const auto &[key, value] : p.counters())
    if (key == name)
      return value;
  return -1;
}
// A line of slope 2 with N(0, 0.3^2) noise, `change(i)` added.
std::vector<double> noisy_line(const std::function<double(int)> &change) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0, 0.3);
  std::vector<double> x;
  for (int i = 0; i < 80; ++i)
    x.push_back(2.0 * i + change(i) + g(rng));
  return x;
}
} // namespace

// An outlier of 30 m (40 sd of the bends) at sample 60 is taken as missing:
// the prediction made after it is within 2 m of the line (without the gate
// it starts from the outlier, 30 m off), and it stays rejected (the next
// sample bends back by -2 o).
TEST(RobustOtpSsct, TheOutlierGateRejectsALoneOutlier) {
  const auto x = noisy_line([](int i) { return i == 60 ? 30.0 : 0.0; });
  for (const double gate : {0.0, 3.0}) {
    auto o = fixed_window(30);
    o.outlier_gate = gate;
    RobustOtpSsctPredictor p(o);
    std::optional<double> after;
    for (int i = 0; i <= 70; ++i) {
      const auto prediction = p.step(i, x[i], i + 1);
      if (i == 60)
        after = prediction;
    }
    ASSERT_TRUE(after.has_value());
    if (gate > 0) {
      EXPECT_NEAR(*after, 2.0 * 61, 2.0);
      EXPECT_EQ(counter(p, "rejected"), 1);
    } else {
      EXPECT_GT(std::abs(*after - 2.0 * 61), 20.0);
      EXPECT_EQ(counter(p, "rejected"), 0);
    }
  }
}

// A step in velocity (slope 2 to 8 after sample 60) bends the track once,
// like an outlier, but the next sample does not bend back: the rejected
// sample is put back (no rejection left) and the predictor follows the new
// line. After a gap the first sample back is never rejected: the stand-ins
// before it are the predictor's own guesses.
TEST(RobustOtpSsct, TheOutlierGateKeepsAManeuverAndTheSampleAfterAGap) {
  const auto x = noisy_line([](int i) { return i > 60 ? 6.0 * (i - 60) : 0.0; });
  auto o = fixed_window(30);
  o.outlier_gate = 3;
  RobustOtpSsctPredictor p(o);
  double rejected_at_61 = -1;
  std::optional<double> last;
  for (int i = 0; i <= 70; ++i) {
    last = p.step(i, x[i], i + 1);
    if (i == 61)
      rejected_at_61 = counter(p, "rejected");
  }
  EXPECT_EQ(rejected_at_61, 1); // held at first
  EXPECT_EQ(counter(p, "rejected"), 0);
  ASSERT_TRUE(last.has_value());
  EXPECT_NEAR(*last, 2.0 * 71 + 6.0 * 11, 3.0);

  const auto jump = noisy_line([](int i) { return i > 50 ? 6.0 * (i - 50) : 0.0; });
  RobustOtpSsctPredictor q(o);
  for (int i = 0; i <= 53; ++i) {
    q.step(i, i >= 50 && i <= 52 ? std::nullopt : std::optional<double>(jump[i]), i + 1);
  }
  EXPECT_EQ(counter(q, "rejected"), 0); // after sample 53, the first back
}
