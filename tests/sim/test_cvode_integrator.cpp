// CvodeIntegrator against closed forms, and its failure reporting.
#include "chaostrack/sim/cvode_integrator.hpp"
#include "chaostrack/sim/errors.hpp"
#include "sim/oscillator.hpp"

#include "eigen_test_helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace chaostrack::sim;
using chaostrack::test::oscillator;

namespace {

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

} // namespace
