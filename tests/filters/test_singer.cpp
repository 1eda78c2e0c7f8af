// The Singer and current-statistical filters against Singer's (1970) closed
// forms for F and Q, their limits, and exact tracks.
#include "chaostrack/predictor/filters/kalman.hpp"
#include "chaostrack/predictor/filters/singer.hpp"

#include "eigen_test_helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace chaostrack::predictor;

namespace {

// Singer's F and Q / q (q = 2 alpha sigma^2), as printed in Singer (1970).
Eigen::Matrix3d singer_F(double T, double a) {
  const double e = std::exp(-a * T);
  Eigen::Matrix3d F;
  F << 1, T, (a * T - 1 + e) / (a * a), 0, 1, (1 - e) / a, 0, 0, e;
  return F;
}

Eigen::Matrix3d singer_Q1(double T, double a) {
  const double e = std::exp(-a * T), e2 = std::exp(-2 * a * T), aT = a * T;
  Eigen::Matrix3d Q;
  Q(0, 0) =
      (1 - e2 + 2 * aT + 2 * aT * aT * aT / 3 - 2 * aT * aT - 4 * aT * e) / (2 * std::pow(a, 5));
  Q(0, 1) = (e2 + 1 - 2 * e + 2 * aT * e - 2 * aT + aT * aT) / (2 * std::pow(a, 4));
  Q(0, 2) = (1 - e2 - 2 * aT * e) / (2 * std::pow(a, 3));
  Q(1, 1) = (4 * e - 3 - e2 + 2 * aT) / (2 * std::pow(a, 3));
  Q(1, 2) = (e2 + 1 - 2 * e) / (2 * a * a);
  Q(2, 2) = (1 - e2) / (2 * a);
  Q(1, 0) = Q(0, 1);
  Q(2, 0) = Q(0, 2);
  Q(2, 1) = Q(1, 2);
  return Q;
}

} // namespace

TEST(Singer, TransitionAndProcessNoiseAreSingersClosedForms) {
  for (const double alpha : {0.1, 0.5, 2.0})
    for (const double T : {0.1, 1.0}) {
      SCOPED_TRACE(::testing::Message() << "alpha " << alpha << " T " << T);
      EXPECT_EIGEN_NEAR(SingerFilter::transition(T, alpha), singer_F(T, alpha), 1e-13);
      const Eigen::Matrix3d Q = SingerFilter::process_covariance(T, alpha, 3.0);
      const Eigen::Matrix3d expected = 3.0 * singer_Q1(T, alpha);
      EXPECT_EIGEN_NEAR(Q, expected, 1e-9 * expected.cwiseAbs().maxCoeff());
    }
}

TEST(Singer, LongTimeConstantIsConstantAccelerationWithWhiteJerk) {
  // tau -> infinity: F -> the constant-acceleration transition and Q / q ->
  // the white-jerk matrix (T^5/20, T^4/8, T^3/6; T^3/3, T^2/2; T).
  const double T = 0.5, alpha = 1e-9;
  EXPECT_EIGEN_NEAR(SingerFilter::transition(T, alpha), ConstantAccelerationKalman::transition(T),
                    1e-9);
  Eigen::Matrix3d jerk;
  jerk << std::pow(T, 5) / 20, std::pow(T, 4) / 8, std::pow(T, 3) / 6, std::pow(T, 4) / 8,
      std::pow(T, 3) / 3, T * T / 2, std::pow(T, 3) / 6, T * T / 2, T;
  EXPECT_EIGEN_NEAR(SingerFilter::process_covariance(T, alpha, 1.0), jerk, 1e-9);
}

TEST(Singer, ShortTimeConstantMakesTheAccelerationWhite) {
  // tau -> 0: the acceleration forgets itself within a step; its effect on
  // the velocity is (1 - e^{-aT}) / a -> 1 / a, and Q33 -> q / (2 a) = sigma^2.
  const double T = 1.0, alpha = 1e3;
  const Eigen::Matrix3d F = SingerFilter::transition(T, alpha);
  EXPECT_NEAR(F(2, 2), 0.0, 1e-12);
  EXPECT_NEAR(F(1, 2), 1 / alpha, 1e-12);
  EXPECT_NEAR(F(0, 2), (alpha * T - 1) / (alpha * alpha), 1e-12);
  const double sigma2 = 4.0;
  EXPECT_NEAR(SingerFilter::process_covariance(T, alpha, 2 * alpha * sigma2)(2, 2), sigma2, 1e-9);
}

TEST(Singer, ManeuverVarianceIsSingersRule) {
  SingerParameters p;
  p.max_acceleration = 30;
  p.p_max = 0.1;
  p.p_zero = 0.4;
  EXPECT_DOUBLE_EQ(p.maneuver_variance(), 900 * (1 + 0.4 - 0.4) / 3);
  p.p_max = 0.7;
  EXPECT_THROW(p.validate(), ParameterError); // 0.7 + 0.4 > 1
  p = {};
  p.tau = 0;
  EXPECT_THROW(SingerFilter{p}, ParameterError);
}

TEST(Singer, PredictionDecaysTheAccelerationByTheModel) {
  // Three exact samples of x = t^2 start the filter at p, v, a = 4, 4, 2 (t = 2).
  SingerParameters p;
  p.tau = 5;
  SingerFilter f(p);
  EXPECT_FALSE(f.step(0, 0.0, 1).has_value());
  EXPECT_FALSE(f.step(1, 1.0, 2).has_value());
  const double alpha = 0.2, T = 1, e = std::exp(-alpha * T);
  const double expected = 4 + 4 * T + (alpha * T - 1 + e) / (alpha * alpha) * 2;
  EXPECT_NEAR(*f.step(2, 4.0, 3), expected, 1e-12);
  EXPECT_EIGEN_NEAR(f.state(), Eigen::Vector3d(4, 4, 2), 1e-12);
}

TEST(CurrentStatistical, PredictsAConstantAccelerationTruthExactly) {
  // About the current mean, the prediction is the constant-acceleration
  // extrapolation: a noiseless parabola gives zero innovations.
  SingerParameters p;
  p.max_acceleration = 10;
  SingerFilter f(p, SingerFilter::Model::current_statistical);
  const auto x = [](double t) { return 3 - 2 * t + 0.75 * t * t; };
  for (int k = 0; k < 60; ++k) {
    const auto prediction = f.step(0.5 * k, x(0.5 * k), 0.5 * (k + 1));
    if (k >= 2) {
      EXPECT_NEAR(*prediction, x(0.5 * (k + 1)), 1e-9 * (1 + std::abs(x(0.5 * (k + 1)))));
    }
  }
  // The adaptive sd: sqrt((4 - pi) / pi) (A_max - |a|) with a = 1.5.
  const auto counters = f.counters();
  EXPECT_NEAR(counters.back().second, std::sqrt((4 - M_PI) / M_PI) * (10 - 1.5), 1e-9);
}

TEST(CurrentStatistical, VarianceIsSingersCovarianceWithTheAdaptiveSigma) {
  SingerParameters p;
  p.tau = 4;
  p.max_acceleration = 6;
  SingerFilter f(p, SingerFilter::Model::current_statistical);
  const double dt = 0.25;
  f.step(0, 1.0, dt);
  f.step(dt, 1.1, 2 * dt);
  f.step(2 * dt, 1.3, 3 * dt); // initialised: a = 1.6
  const Eigen::Matrix3d P = f.covariance();
  const double a = std::abs(f.state()[2]);
  const double sigma2 = (4 - M_PI) / M_PI * (6 - a) * (6 - a);
  const Eigen::Matrix3d F = singer_F(dt, 0.25);
  const Eigen::Matrix3d predicted = F * P * F.transpose() + 2 * 0.25 * sigma2 * singer_Q1(dt, 0.25);
  EXPECT_NEAR(*f.variance(), predicted(0, 0), 1e-12);
}
