// Reference predictors against closed forms: persistence, the constant-
// velocity and constant-acceleration Kalman filters.
#include "chaostrack/predictor/filters/kalman.hpp"
#include "chaostrack/predictor/filters/persistence.hpp"
#include "chaostrack/predictor/predictor.hpp"

#include "eigen_test_helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>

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
