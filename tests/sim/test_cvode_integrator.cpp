// CvodeIntegrator against closed forms, and its failure reporting.
#include "chaostrack/sim/cvode_integrator.hpp"
#include "chaostrack/sim/errors.hpp"

#include "eigen_test_helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

using namespace chaostrack::sim;

namespace {

// Harmonic oscillator x'' = -x: x = cos t, x' = -sin t.
RhsFunction oscillator() {
  return [](double, const Eigen::Ref<const Eigen::VectorXd> &x, Eigen::Ref<Eigen::VectorXd> dx) {
    dx[0] = x[1];
    dx[1] = -x[0];
  };
}

class CvodeMethods : public ::testing::TestWithParam<CvodeMethod> {};

TEST_P(CvodeMethods, OscillatorMatchesClosedFormAtExactOutputTimes) {
  CvodeOptions options;
  options.method = GetParam();
  options.relative_tolerance = 1e-11;
  options.absolute_tolerance = 1e-12;
  CvodeIntegrator integrator(2, oscillator(), options);
  integrator.reset(0.0, Eigen::Vector2d(1.0, 0.0));
  for (int k = 1; k <= 50; ++k) {
    const double t = 0.1 * k;
    const Eigen::VectorXd x = integrator.advance_to(t);
    EXPECT_EQ(integrator.time(), t);
    EXPECT_EIGEN_NEAR(x, Eigen::Vector2d(std::cos(t), -std::sin(t)), 1e-8);
  }
}

TEST_P(CvodeMethods, ResetRestartsFromTheGivenState) {
  CvodeOptions options;
  options.method = GetParam();
  CvodeIntegrator integrator(2, oscillator(), options);
  integrator.reset(0.0, Eigen::Vector2d(1.0, 0.0));
  integrator.advance_to(1.0);
  const auto first = integrator.statistics();
  integrator.reset(2.0, Eigen::Vector2d(0.0, 1.0)); // x = sin(t - 2)
  const Eigen::VectorXd x = integrator.advance_to(2.5);
  EXPECT_EIGEN_NEAR(x, Eigen::Vector2d(std::sin(0.5), std::cos(0.5)), 1e-7);
  // Counters accumulate over resets.
  const auto total = integrator.statistics();
  EXPECT_EQ(total.restarts, 1);
  EXPECT_GT(total.steps, first.steps);
  EXPECT_GE(total.rhs_evaluations, total.steps);
}

INSTANTIATE_TEST_SUITE_P(BothMethods, CvodeMethods,
                         ::testing::Values(CvodeMethod::bdf_dense, CvodeMethod::adams_fixed_point),
                         [](const auto &info) {
                           return info.param == CvodeMethod::bdf_dense ? "BdfDense"
                                                                       : "AdamsFixedPoint";
                         });

TEST(CvodeIntegrator, StopTimeKeepsStepsFromCrossingADiscontinuity) {
  // x' = 1 before t = 1 and -1 after; a stop at t = 1 and a reset there give
  // the exact tent x = 1 - |t - 1|.
  double slope = 1.0;
  CvodeIntegrator integrator(1, [&](double, const Eigen::Ref<const Eigen::VectorXd> &,
                                    Eigen::Ref<Eigen::VectorXd> dx) { dx[0] = slope; });
  integrator.reset(0.0, Eigen::VectorXd::Zero(1));
  EXPECT_NEAR(integrator.advance_to(1.0)[0], 1.0, 1e-12);
  slope = -1.0;
  integrator.reset(1.0, integrator.state());
  EXPECT_NEAR(integrator.advance_to(1.7)[0], 0.3, 1e-12);
}

TEST(CvodeIntegrator, TooMuchWorkNamesTheCallAndTime) {
  CvodeOptions options;
  options.max_steps_per_output = 2;
  CvodeIntegrator integrator(2, oscillator(), options);
  integrator.reset(0.0, Eigen::Vector2d(1.0, 0.0));
  try {
    integrator.advance_to(100.0);
    FAIL() << "expected SimulationError";
  } catch (const SimulationError &e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("CVode failed at t = "), std::string::npos) << what;
    EXPECT_NE(what.find("CV_TOO_MUCH_WORK"), std::string::npos) << what;
  }
}

TEST(CvodeIntegrator, ExceptionInRhsIsRethrownNotLeakedThroughC) {
  CvodeIntegrator integrator(
      1, [](double t, const Eigen::Ref<const Eigen::VectorXd> &, Eigen::Ref<Eigen::VectorXd> dx) {
        if (t > 0.5)
          throw std::domain_error("model refused");
        dx[0] = 1.0;
      });
  integrator.reset(0.0, Eigen::VectorXd::Zero(1));
  EXPECT_THROW(integrator.advance_to(1.0), std::domain_error);
}

TEST(CvodeIntegrator, NonFiniteDerivativeIsAnError) {
  CvodeIntegrator integrator(
      1, [](double, const Eigen::Ref<const Eigen::VectorXd> &x, Eigen::Ref<Eigen::VectorXd> dx) {
        dx[0] = std::log(x[0] - 1.0); // NaN for x < 1
      });
  integrator.reset(0.0, Eigen::VectorXd::Zero(1));
  try {
    integrator.advance_to(1.0);
    FAIL() << "expected InvalidStateError";
  } catch (const InvalidStateError &e) {
    EXPECT_NE(std::string(e.what()).find("not finite"), std::string::npos) << e.what();
  }
}

TEST(CvodeIntegrator, BadParametersThrowInvalidArgument) {
  CvodeOptions bad;
  bad.relative_tolerance = -1.0;
  EXPECT_THROW(CvodeIntegrator(2, oscillator(), bad), std::invalid_argument);
  bad = {};
  bad.absolute_tolerance = std::nan("");
  EXPECT_THROW(CvodeIntegrator(2, oscillator(), bad), std::invalid_argument);
  EXPECT_THROW(CvodeIntegrator(0, oscillator()), std::invalid_argument);
  CvodeIntegrator integrator(2, oscillator());
  EXPECT_THROW(integrator.reset(0.0, Eigen::Vector2d(std::nan(""), 0.0)), std::invalid_argument);
  EXPECT_THROW(integrator.reset(0.0, Eigen::Vector3d::Zero()), std::invalid_argument);
  integrator.reset(1.0, Eigen::Vector2d(1.0, 0.0));
  EXPECT_THROW(integrator.advance_to(0.5), std::invalid_argument);
}

} // namespace
