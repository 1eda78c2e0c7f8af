// Reference predictors against closed forms: persistence, the constant-
// velocity and constant-acceleration Kalman filters.
#include "chaostrack/predictor/filters/kalman.hpp"
#include "chaostrack/predictor/filters/persistence.hpp"
#include "chaostrack/predictor/predictor.hpp"

#include "eigen_test_helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <random>

using namespace chaostrack::predictor;

namespace {

TEST(Persistence, PredictsTheLastValidValue) {
  PersistencePredictor p;
  EXPECT_FALSE(p.step(0.0, std::nullopt, 1.0).has_value());
  EXPECT_EQ(p.step(1.0, 3.5, 2.0), 3.5);
  EXPECT_EQ(p.step(2.0, std::nullopt, 3.0), 3.5);
  EXPECT_EQ(p.step(3.0, -1.0, 4.0), -1.0);
}

TEST(ConstantVelocityKalman, PredictsAConstantVelocityTruthExactly) {
  ConstantVelocityKalman f({0.5, 0.3});
  EXPECT_FALSE(f.step(0.0, 2.0, 0.2).has_value()); // needs two samples
  for (int k = 1; k < 100; ++k) {
    const double t = 0.2 * k, t_next = 0.2 * (k + 1);
    const auto p = f.step(t, 2.0 + 3.0 * t, t_next);
    ASSERT_TRUE(p.has_value());
    EXPECT_NEAR(*p, 2.0 + 3.0 * t_next, 1e-10) << "k = " << k;
  }
}

TEST(ConstantAccelerationKalman, PredictsAConstantAccelerationTruthExactly) {
  ConstantAccelerationKalman f({0.1, 0.5});
  const auto truth = [](double t) { return 1.0 - 2.0 * t + 0.75 * t * t; };
  EXPECT_FALSE(f.step(0.0, truth(0.0), 0.1).has_value());
  EXPECT_FALSE(f.step(0.1, truth(0.1), 0.2).has_value());
  for (int k = 2; k < 200; ++k) {
    const double t = 0.1 * k, t_next = 0.1 * (k + 1);
    const auto p = f.step(t, truth(t), t_next);
    ASSERT_TRUE(p.has_value());
    EXPECT_NEAR(*p, truth(t_next), 1e-8) << "k = " << k;
  }
}

TEST(ConstantVelocityKalman, SteadyStateGainIsTheAlphaBetaClosedForm) {
  // Kalata's alpha-beta filter for the discrete white-noise acceleration model:
  // lambda = sigma_w dt^2 / sigma_v, r = (4 + lambda - sqrt(8 lambda + lambda^2)) / 4,
  // alpha = 1 - r^2, beta = 2 (2 - alpha) - 4 sqrt(1 - alpha); K = [alpha, beta / dt].
  for (const auto &[sigma_w, sigma_v, dt] :
       {std::tuple{1.0, 1.0, 0.2}, std::tuple{5.0, 0.5, 0.1}, std::tuple{0.2, 3.0, 1.0}}) {
    ConstantVelocityKalman f({sigma_w, sigma_v});
    const double z = 0.0; // the gain does not depend on the data
    for (int k = 0; k < 2000; ++k)
      f.step(k * dt, z, (k + 1) * dt);
    const double lambda = sigma_w * dt * dt / sigma_v;
    const double r = (4 + lambda - std::sqrt(8 * lambda + lambda * lambda)) / 4;
    const double alpha = 1 - r * r;
    const double beta = 2 * (2 - alpha) - 4 * std::sqrt(1 - alpha);
    EXPECT_EIGEN_NEAR(f.gain(), Eigen::Vector2d(alpha, beta / dt), 1e-9)
        << "sigma_w " << sigma_w << " sigma_v " << sigma_v << " dt " << dt;
  }
}

namespace {

// The steady-state predicted covariance P- of a kinematic filter of order N,
// by iterating the Riccati equation P- = F (P- - P- H^T H P- / (H P- H^T + r^2)) F^T + Q
// written here from the model (Bar-Shalom 6.3): Q = q^2 G G^T,
// G = [dt^2/2, dt] (CV) or [dt^2/2, dt, 1] (CA).
template <int N> Eigen::Matrix<double, N, N> riccati(double q, double r, double dt) {
  using M = Eigen::Matrix<double, N, N>;
  M F = M::Identity();
  F(0, 1) = dt;
  Eigen::Matrix<double, N, 1> G;
  if constexpr (N == 3) {
    F(0, 2) = dt * dt / 2;
    F(1, 2) = dt;
    G << dt * dt / 2, dt, 1;
  } else {
    G << dt * dt / 2, dt;
  }
  M P = M::Identity() * 1e3;
  for (int k = 0; k < 20000; ++k) {
    const M updated = P - P.col(0) * P.row(0) / (P(0, 0) + r * r);
    P = F * updated * F.transpose() + q * q * G * G.transpose();
  }
  return P;
}

// Truth of the filter's own model (white-noise acceleration for CV, Wiener-
// process acceleration for CA), measured with noise r; returns the mean
// squared one-step prediction error of the filter against the truth.
template <int N> double one_step_mse(double q, double r, double dt, int steps) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> unit;
  Eigen::Matrix<double, N, 1> x = Eigen::Matrix<double, N, 1>::Zero(), G;
  if constexpr (N == 3)
    G << dt * dt / 2, dt, 1;
  else
    G << dt * dt / 2, dt;
  const auto F = KinematicKalmanFilter<N>::transition(dt);
  KinematicKalmanFilter<N> f({q, r});
  double ss = 0;
  int n = 0;
  std::optional<double> pending;
  for (int k = 0; k < steps; ++k) {
    if (pending && k > 200) { // past the start-up transient
      ss += (*pending - x[0]) * (*pending - x[0]);
      ++n;
    }
    pending = f.step(k * dt, x[0] + r * unit(rng), (k + 1) * dt);
    x = F * x + G * (q * unit(rng));
  }
  return ss / n;
}

} // namespace

TEST(KinematicKalman, SteadyStateCovarianceAndGainAreTheRiccatiSolution) {
  // CV: the alpha-beta closed form too, P+ = [alpha, beta/dt; beta/dt,
  // beta (alpha - beta/2) / (1 - alpha) / dt^2] r^2 (Bar-Shalom 6.5.3).
  const double q = 1.5, r = 2.0, dt = 0.2;
  ConstantVelocityKalman cv({q, r});
  ConstantAccelerationKalman ca({q, r});
  for (int k = 0; k < 3000; ++k) {
    cv.step(k * dt, 0.0, (k + 1) * dt);
    ca.step(k * dt, 0.0, (k + 1) * dt);
  }
  const double lambda = q * dt * dt / r;
  const double rr = (4 + lambda - std::sqrt(8 * lambda + lambda * lambda)) / 4;
  const double alpha = 1 - rr * rr, beta = 2 * (2 - alpha) - 4 * std::sqrt(1 - alpha);
  Eigen::Matrix2d updated;
  updated << alpha, beta / dt, beta / dt, beta * (alpha - beta / 2) / (1 - alpha) / (dt * dt);
  EXPECT_EIGEN_NEAR(cv.covariance(), updated * r * r, 1e-9);
  const auto Pcv = riccati<2>(q, r, dt);
  const auto Pca = riccati<3>(q, r, dt);
  EXPECT_EIGEN_NEAR(cv.gain(), Eigen::Vector2d(Pcv.col(0) / (Pcv(0, 0) + r * r)), 1e-9);
  EXPECT_EIGEN_NEAR(ca.gain(), Eigen::Vector3d(Pca.col(0) / (Pca(0, 0) + r * r)), 1e-9);
}

TEST(KinematicKalman, OneStepErrorOnItsOwnModelIsThePredictedVariance) {
  // On a truth drawn from the filter's own model, the one-step error has
  // variance P-(0, 0) of the steady state. 60000 steps: the sample mean of
  // e^2 has a relative sd of about sqrt(2 tau / N) < 2 % for the errors'
  // correlation time tau of a few steps; tolerance 8 % (4 sd).
  const double q = 1.5, r = 2.0, dt = 0.2;
  const double cv = one_step_mse<2>(q, r, dt, 60000), ca = one_step_mse<3>(q, r, dt, 60000);
  const double want_cv = riccati<2>(q, r, dt)(0, 0);
  const double want_ca = riccati<3>(q, r, dt)(0, 0);
  EXPECT_NEAR(cv / want_cv, 1.0, 0.08) << cv << " vs " << want_cv;
  EXPECT_NEAR(ca / want_ca, 1.0, 0.08) << ca << " vs " << want_ca;
}

TEST(ConstantVelocityKalman, MissingSamplesArePredictedThrough) {
  ConstantVelocityKalman f({0.01, 0.1});
  f.step(0.0, 0.0, 1.0);
  f.step(1.0, 4.0, 2.0);
  // Missing at t = 2 and 3: the prediction keeps the constant velocity.
  EXPECT_NEAR(*f.step(2.0, std::nullopt, 3.0), 12.0, 1e-9);
  EXPECT_NEAR(*f.step(3.0, std::nullopt, 4.0), 16.0, 1e-9);
  // Irregular steps use the true elapsed time.
  EXPECT_NEAR(*f.step(4.5, 18.0, 5.0), 20.0, 1e-9);
  EXPECT_GT(f.covariance()(0, 0), 0.0);
}

TEST(KalmanParameters, BadValuesThrowNamingThem) {
  EXPECT_THROW(ConstantVelocityKalman({-1.0, 1.0}), std::invalid_argument);
  EXPECT_THROW(ConstantVelocityKalman({1.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(ConstantAccelerationKalman({std::nan(""), 1.0}), std::invalid_argument);
  try {
    ConstantAccelerationKalman({1.0, -2.0});
    FAIL();
  } catch (const std::invalid_argument &e) {
    EXPECT_NE(std::string(e.what()).find("-2"), std::string::npos) << e.what();
  }
}

TEST(PerAxisPredictor, ComposesAxesAndPredictsOnlyWhenAllCan) {
  std::vector<std::unique_ptr<ScalarPredictor>> axes;
  axes.push_back(std::make_unique<PersistencePredictor>());
  axes.push_back(std::make_unique<ConstantVelocityKalman>(KalmanParameters{1.0, 1.0}));
  PerAxisPredictor p(std::move(axes));
  EXPECT_EQ(p.dimension(), 2);
  EXPECT_EQ(p.step(0.0, Eigen::Vector2d(1, 0), true, 1.0), nullptr); // CV needs two
  const Eigen::VectorXd *q = p.step(1.0, Eigen::Vector2d(2, 5), true, 2.0);
  ASSERT_NE(q, nullptr);
  EXPECT_EIGEN_NEAR(*q, Eigen::Vector2d(2, 10), 1e-9);
  EXPECT_THROW(p.step(2.0, Eigen::Vector3d(1, 2, 3), true, 3.0), std::invalid_argument);
  EXPECT_THROW(PerAxisPredictor({}), std::invalid_argument);
}

} // namespace

namespace {

// Horizons by hand: h steps of F = [1 dt; 0 1], Q = q^2 [dt^4/4 dt^3/2; dt^3/2 dt^2]
// from the filter's estimate: mean (F^h x)_0, variance (F^h P F^hT + sum_j F^j Q F^jT)_00.
TEST(ConstantVelocityKalman, ForecastsPropagateTheModelSampleBySample) {
  const double q = 0.7, r = 0.5, dt = 0.2;
  ConstantVelocityKalman f({q, r}), twin({q, r});
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, r);
  std::optional<double> next;
  double t = 0;
  for (int k = 0; k < 30; ++k) {
    t = k * dt;
    const double z = 1.0 + 4.0 * t + noise(rng);
    next = f.step(t, z, t + dt);
    twin.step(t, z, t + dt);
  }
  ASSERT_TRUE(next.has_value());
  ScalarForecast out;
  const std::vector<int> horizons = {1, 5, 25};
  std::vector<double> times;
  for (int h : horizons)
    times.push_back(t + h * dt);
  ASSERT_TRUE(f.forecast(times, out));
  ASSERT_EQ(out.mean.size(), 3u);
  ASSERT_EQ(out.variance.size(), 3u);
  Eigen::Matrix2d F, Q;
  F << 1, dt, 0, 1;
  Q << std::pow(dt, 4) / 4, std::pow(dt, 3) / 2, std::pow(dt, 3) / 2, dt * dt;
  Q *= q * q;
  for (std::size_t i = 0; i < horizons.size(); ++i) {
    Eigen::Vector2d x = f.state();
    Eigen::Matrix2d P = f.covariance();
    for (int s = 0; s < horizons[i]; ++s) {
      x = F * x;
      P = F * P * F.transpose() + Q;
    }
    EXPECT_NEAR(out.mean[i], x[0], 1e-9 * (1 + std::abs(x[0]))) << "h " << horizons[i];
    EXPECT_NEAR(out.variance[i], P(0, 0), 1e-12 * P(0, 0)) << "h " << horizons[i];
  }
  EXPECT_EQ(out.mean[0], *next); // horizon 1 is the step's own
  EXPECT_EQ(out.variance[0], *f.variance());
  // Forecasting changed nothing: the next step is the twin's, bit for bit.
  EXPECT_EQ(f.step(t + dt, 2.0, t + 2 * dt), twin.step(t + dt, 2.0, t + 2 * dt));
}

TEST(ConstantAccelerationKalman, ForecastOfAParabolaIsExact) {
  ConstantAccelerationKalman f({0.1, 0.5});
  const auto truth = [](double t) { return 1.0 - 2.0 * t + 0.75 * t * t; };
  for (int k = 0; k < 50; ++k)
    f.step(0.1 * k, truth(0.1 * k), 0.1 * (k + 1));
  ScalarForecast out;
  ASSERT_TRUE(f.forecast({4.9 + 0.1, 4.9 + 1.0, 4.9 + 3.0}, out));
  EXPECT_NEAR(out.mean[0], truth(5.0), 1e-8);
  EXPECT_NEAR(out.mean[1], truth(5.9), 1e-7);
  EXPECT_NEAR(out.mean[2], truth(7.9), 1e-6);
  EXPECT_LT(out.variance[0], out.variance[1]);
  EXPECT_LT(out.variance[1], out.variance[2]);
}

TEST(Persistence, HoldsTheLastValueAtEveryHorizonWithoutAVariance) {
  PersistencePredictor p;
  ScalarForecast out;
  p.step(0.0, std::nullopt, 1.0);
  EXPECT_FALSE(p.forecast({2.0}, out)); // nothing to hold yet
  p.step(1.0, 3.5, 2.0);
  p.step(2.0, std::nullopt, 3.0);
  ASSERT_TRUE(p.forecast({3.0, 7.0}, out));
  EXPECT_EQ(out.mean, (std::vector<double>{3.5, 3.5}));
  EXPECT_TRUE(out.variance.empty());
  EXPECT_FALSE(p.variance().has_value());
}

TEST(PerAxisPredictor, CombinesTheAxesVariancesIntoADiagonalCovariance) {
  std::vector<std::unique_ptr<ScalarPredictor>> axes;
  axes.push_back(std::make_unique<ConstantVelocityKalman>(KalmanParameters{1.0, 1.0}));
  axes.push_back(std::make_unique<ConstantVelocityKalman>(KalmanParameters{2.0, 0.5}));
  PerAxisPredictor p(std::move(axes));
  ConstantVelocityKalman x({1.0, 1.0}), y({2.0, 0.5});
  Eigen::Vector2d z;
  for (int k = 0; k < 10; ++k) {
    z << k, 2.0 * k;
    p.step(k, z, true, k + 1);
    x.step(k, z[0], k + 1);
    y.step(k, z[1], k + 1);
  }
  ASSERT_NE(p.covariance(), nullptr);
  Eigen::Matrix2d expected = Eigen::Matrix2d::Zero();
  expected.diagonal() << *x.variance(), *y.variance();
  EXPECT_EIGEN_NEAR(*p.covariance(), expected, 0.0);
  Forecast f;
  ASSERT_TRUE(p.forecast({10.0, 13.0}, f));
  ScalarForecast fx, fy;
  x.forecast({10.0, 13.0}, fx);
  y.forecast({10.0, 13.0}, fy);
  ASSERT_EQ(f.covariance.size(), 2u);
  EXPECT_EQ(f.mean(0, 1), fx.mean[1]);
  EXPECT_EQ(f.mean(1, 1), fy.mean[1]);
  EXPECT_EQ(f.covariance[1](0, 0), fx.variance[1]);
  EXPECT_EQ(f.covariance[1](1, 1), fy.variance[1]);
  EXPECT_EQ(f.covariance[1](0, 1), 0.0);
}

} // namespace
