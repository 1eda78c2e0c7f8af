// The OTP-SSCT predictor (Algorithm 1) and its residual compensation.
#include "chaostrack/predictor/factory.hpp"
#include "chaostrack/predictor/otp_ssct/otp_ssct.hpp"
#include "chaostrack/predictor/otp_ssct/residual_compensator.hpp"

#include "eigen_test_helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace chaostrack::predictor;

namespace {

TEST(ResidualCompensator, RemovesASystematicBias) {
  // Errors that are a linear function of the features are predicted exactly.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXd X(30, 3);
  for (int i = 0; i < X.size(); ++i)
    X.data()[i] = u(rng);
  X.col(0).setOnes(); // a constant feature carries a bias
  Eigen::Vector3d theta(0.5, -0.2, 0.1);
  const Eigen::VectorXd e = X * theta;
  ResidualCompensator c(1e-12);
  ASSERT_TRUE(c.fit(X, e));
  EXPECT_EIGEN_NEAR(c.theta(), theta, 1e-9);
  Eigen::RowVector3d newest(1.0, 0.3, -0.4);
  EXPECT_NEAR(c.correction(newest), newest.dot(theta), 1e-9);
  // Too few rows: no fit, no correction.
  EXPECT_FALSE(c.fit(X.topRows(3), e.head(3)));
  EXPECT_EQ(c.correction(newest), 0.0);
}

// x(n+1) = 0.6 x(n) - 0.3 x(n-2) + 0.1 x(n) x(n-2) + 0.05 x(n-2)^2, a Volterra
// model with m = 2, tau = 2, p = 2, started from a fixed history.
Eigen::VectorXd volterra_series(int n) {
  Eigen::VectorXd x(n);
  x[0] = 0.9;
  x[1] = -0.4;
  x[2] = 0.7;
  for (int k = 2; k + 1 < n; ++k)
    x[k + 1] = 0.6 * x[k] - 0.3 * x[k - 2] + 0.1 * x[k] * x[k - 2] + 0.05 * x[k - 2] * x[k - 2] +
               0.5 * std::sin(0.7 * k); // an input keeps it from decaying
  return x;
}

TEST(OtpSsct, PredictsExactlyASeriesFromAKnownVolterraModel) {
  // A pure Volterra recursion (m 2, tau 2, p 2, constant): predicted exactly.
  Eigen::VectorXd x(120);
  x[0] = 0.5;
  x[1] = -0.2;
  x[2] = 0.3;
  for (int k = 2; k + 1 < x.size(); ++k)
    x[k + 1] =
        1.1 * x[k] - 0.45 * x[k - 2] + 0.2 * x[k] * x[k - 2] - 0.1 * x[k - 2] * x[k - 2] + 0.05;
  OtpSsctOptions o;
  o.exact = true;
  o.delay = 2;
  o.memory = 2;
  o.order = 2;
  o.constant = true;
  o.window = 20;
  OtpSsctPredictor p(o);
  int predicted = 0;
  for (int k = 0; k + 1 < x.size(); ++k) {
    const auto next = p.step(0.1 * k, x[k], 0.1 * (k + 1));
    if (k + 1 < 20) {
      EXPECT_FALSE(next.has_value()) << "no prediction before the first window";
      continue;
    }
    ASSERT_TRUE(next.has_value());
    EXPECT_NEAR(*next, x[k + 1], 1e-8 * (1 + std::abs(x[k + 1]))) << "k = " << k;
    ++predicted;
  }
  EXPECT_EQ(predicted, 100);
  EXPECT_EQ(p.fallbacks(), 0);
  EXPECT_EQ(p.structure()->kernel_count(), 6);
}

TEST(OtpSsct, MissingSamplesShortSeriesAndNeverNaN) {
  const Eigen::VectorXd x = volterra_series(80);
  for (bool exact : {true, false}) {
    OtpSsctOptions o;
    o.exact = exact;
    o.delay = 1;
    o.memory = 2;
    o.window = 20;
    o.pso.iterations = 50;
    OtpSsctPredictor p(o);
    EXPECT_FALSE(p.step(0.0, std::nullopt, 0.1).has_value()); // nothing yet
    for (int k = 0; k + 1 < x.size(); ++k) {
      const bool missing = k % 7 == 3;
      const auto next =
          p.step(0.1 * k, missing ? std::nullopt : std::optional<double>(x[k]), 0.1 * (k + 1));
      if (next) {
        EXPECT_TRUE(std::isfinite(*next));
      }
    }
    EXPECT_GT(p.identifications(), 50);
  }
  // A series shorter than the first window gives no prediction at all.
  OtpSsctOptions o;
  o.window = 30;
  OtpSsctPredictor p(o);
  for (int k = 0; k < 29; ++k)
    EXPECT_FALSE(p.step(k, x[k], k + 1).has_value());
}

TEST(OtpSsct, WildIdentificationFallsBackToConstantVelocity) {
  // A jump of 1e6 inside the window makes any fitted model extrapolate wildly.
  OtpSsctOptions o;
  o.exact = true;
  o.delay = 1;
  o.memory = 3;
  o.window = 20;
  o.dynamic_window = false;
  OtpSsctPredictor p(o);
  std::optional<double> last;
  for (int k = 0; k < 40; ++k) {
    const double v = k == 30 ? 1e6 : std::sin(0.3 * k);
    last = p.step(k, v, k + 1);
    if (last) {
      EXPECT_TRUE(std::isfinite(*last));
    }
  }
  EXPECT_TRUE(last.has_value());
}

TEST(OtpSsct, FactoryParametersAndBadValues) {
  Parameters params;
  params.set("tau", std::vector<double>{5, 6, 6});
  params.set("m", 2.0);
  params.set("window", 20.0);
  EXPECT_NO_THROW(make_predictor({"otp-ssct", "", params}, 3));
  EXPECT_NO_THROW(make_predictor({"otp-ssct-wls", "", params}, 3));
  params.set("tau", 2.5);
  EXPECT_THROW(make_predictor({"otp-ssct", "", params}, 3), ParameterError);
  params.set("tau", 1.0);
  params.set("window", 2.0);
  EXPECT_THROW(make_predictor({"otp-ssct", "", params}, 3), std::invalid_argument);
  OtpSsctOptions o;
  o.order = 0;
  EXPECT_THROW(OtpSsctPredictor{o}, std::invalid_argument);
  o = {};
  o.pso.population = 1;
  EXPECT_THROW(OtpSsctPredictor{o}, std::invalid_argument);
}

} // namespace
