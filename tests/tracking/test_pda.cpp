// The PDA update: the Kalman update where it must be, closed forms in one
// dimension, and the weights against the hypotheses' densities by hand.
#include "chaostrack/predictor/filters/kalman.hpp"
#include "chaostrack/predictor/tracking/pda.hpp"

#include <Eigen/LU>

#include <gtest/gtest.h>

#include <cmath>

using namespace chaostrack::predictor::tracking;

TEST(Pda, WithPdOneNoClutterAndOneDetectionItIsTheKalmanUpdate) {
  // A CV state [x, vx, y, vy], position measured.
  Eigen::VectorXd x(4);
  x << 10, 2, -5, 1;
  Eigen::MatrixXd P(4, 4);
  P << 4, 1, 0, 0, 1, 2, 0, 0, 0, 0, 3, 0.5, 0, 0, 0.5, 1;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(2, 4);
  H(0, 0) = H(1, 2) = 1;
  const Eigen::MatrixXd R = 0.5 * Eigen::MatrixXd::Identity(2, 2);
  Eigen::VectorXd z(2);
  z << 11.5, -4;
  const auto u = pda_update(x, P, H, R, {z}, {1, 1, 0});
  const Eigen::MatrixXd S = H * P * H.transpose() + R;
  const Eigen::MatrixXd K = P * H.transpose() * S.inverse();
  const Eigen::VectorXd kx = x + K * (z - H * x);
  const Eigen::MatrixXd kP = (Eigen::MatrixXd::Identity(4, 4) - K * H) * P;
  EXPECT_LT((u.state - kx).norm(), 1e-12);
  EXPECT_LT((u.covariance - kP).norm(), 1e-12);
  EXPECT_EQ(u.beta_none, 0);
  EXPECT_DOUBLE_EQ(u.beta[0], 1);
}

TEST(Pda, AKalmanFiltersAssociatedStepIsThePdaOfItsPredictedState) {
  // Two filters fed alike; at t = 5 one coasts (its state is then the
  // prediction), the other takes three detections with their weights.
  using chaostrack::predictor::ConstantVelocityKalman;
  ConstantVelocityKalman a({0.7, 2.0}), b({0.7, 2.0});
  for (int k = 0; k < 5; ++k) {
    a.step(k, 3.0 * k + (k % 2 ? 0.4 : -0.3), k + 1);
    b.step(k, 3.0 * k + (k % 2 ? 0.4 : -0.3), k + 1);
  }
  b.step(5, std::nullopt, 6);
  const std::vector<double> values{14.2, 15.9, 17.5}, beta{0.5, 0.3, 0.05};
  const auto next = a.step_associated(5, values, beta, 0.15, 6);
  std::vector<Eigen::VectorXd> z;
  for (double v : values)
    z.push_back(Eigen::VectorXd::Constant(1, v));
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(1, 2);
  H(0, 0) = 1;
  const auto u = pda_combine(b.state(), b.covariance(), H, Eigen::MatrixXd::Constant(1, 1, 4.0), z,
                             beta, 0.15);
  EXPECT_LT((a.state() - u.state).norm(), 1e-12);
  EXPECT_LT((a.covariance() - u.covariance).norm(), 1e-12);
  ASSERT_TRUE(next && a.estimate());
  EXPECT_DOUBLE_EQ(*a.estimate(), a.state()[0]);
  EXPECT_NEAR(*next, u.state[0] + u.state[1], 1e-12); // one second on
}

TEST(Pda, TwoDetectionsAboutThePredictionSpreadTheCovarianceByTheClosedForm) {
  // 1-D, P = 1, H = 1, R = 1: S = 2, K = 1/2. Detections at x +- a, Pd 1, no
  // clutter: beta 1/2 each, the mean stays, and P+ = (1 - K S K) + K^2 a^2 =
  // 1/2 + a^2 / 4.
  const Eigen::VectorXd x = Eigen::VectorXd::Constant(1, 3.0);
  const Eigen::MatrixXd P = Eigen::MatrixXd::Identity(1, 1), H = P, R = P;
  const double a = 1.2;
  const auto u = pda_update(
      x, P, H, R, {Eigen::VectorXd::Constant(1, 3 + a), Eigen::VectorXd::Constant(1, 3 - a)},
      {1, 1, 0});
  EXPECT_NEAR(u.state[0], 3, 1e-15);
  EXPECT_NEAR(u.covariance(0, 0), 0.5 + a * a / 4, 1e-14);
  EXPECT_NEAR(u.beta[0], 0.5, 1e-15);
  // With clutter and Pd 0.9: the weights by hand. N(nu; 0, 2) at nu = 0.5 and
  // nu = -2; lambda 0.1, Pg 0.99.
  const double n1 = std::exp(-0.25 / 4) / std::sqrt(4 * M_PI),
               n2 = std::exp(-4.0 / 4) / std::sqrt(4 * M_PI);
  const double none = 0.1 * (1 - 0.9 * 0.99), total = none + 0.9 * (n1 + n2);
  const auto c =
      pda_update(x, P, H, R, {Eigen::VectorXd::Constant(1, 3.5), Eigen::VectorXd::Constant(1, 1.0)},
                 {0.9, 0.99, 0.1});
  EXPECT_NEAR(c.beta_none, none / total, 1e-14);
  EXPECT_NEAR(c.beta[0], 0.9 * n1 / total, 1e-14);
  EXPECT_NEAR(c.beta[1], 0.9 * n2 / total, 1e-14);
  const double nu = c.beta[0] * 0.5 + c.beta[1] * -2.0;
  EXPECT_NEAR(c.state[0], 3 + 0.5 * nu, 1e-14);
  const double spread = c.beta[0] * 0.25 + c.beta[1] * 4.0 - nu * nu;
  EXPECT_NEAR(c.covariance(0, 0), c.beta_none * 1 + (1 - c.beta_none) * 0.5 + 0.25 * spread, 1e-14);
  // No detection: nothing learnt.
  const auto empty = pda_update(x, P, H, R, {}, {0.9, 0.99, 0.1});
  EXPECT_EQ(empty.state, x);
  EXPECT_EQ(empty.covariance, P);
  EXPECT_EQ(empty.beta_none, 1);
}

TEST(Pda, BadParametersAndShapesAreRefused) {
  const Eigen::VectorXd x = Eigen::VectorXd::Zero(2);
  const Eigen::MatrixXd P = Eigen::MatrixXd::Identity(2, 2);
  EXPECT_THROW(pda_update(x, P, P, P, {}, {0, 1, 0}), std::invalid_argument);
  EXPECT_THROW(pda_update(x, P, P, P, {}, {0.9, 1.5, 0}), std::invalid_argument);
  EXPECT_THROW(pda_update(x, P, P, P, {}, {0.9, 1, -1}), std::invalid_argument);
  EXPECT_THROW(pda_update(x, P, Eigen::MatrixXd::Identity(3, 3), P, {}, {}), std::invalid_argument);
  EXPECT_THROW(pda_update(x, P, P, P, {Eigen::VectorXd::Zero(3)}, {}), std::invalid_argument);
  EXPECT_THROW(pda_update(x, -P, P, 0 * P, {}, {}), std::invalid_argument); // S not positive
}
