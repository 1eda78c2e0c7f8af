// ErkIntegrator (ARKODE's ERKStep) against closed forms (its failure
// reporting, shared with CVODE's: test_sundials_integrators.cpp).
#include "chaostrack/sim/erk_integrator.hpp"
#include "chaostrack/sim/errors.hpp"
#include "sim/oscillator.hpp"

#include "eigen_test_helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace chaostrack::sim;
using chaostrack::test::oscillator;

namespace {

class ErkTables : public ::testing::TestWithParam<ErkTable> {};

TEST_P(ErkTables, OscillatorMatchesClosedFormAtStopTimesAndInterpolated) {
  ErkOptions options;
  options.table = GetParam();
  options.relative_tolerance = 1e-11;
  options.absolute_tolerance = 1e-12;
  for (const bool stop : {true, false}) { // stop times, then the dense output
    ErkIntegrator integrator(2, oscillator(), options);
    integrator.reset(0.0, Eigen::Vector2d(1.0, 0.0));
    for (int k = 1; k <= 50; ++k) {
      const double t = 0.1 * k;
      const Eigen::VectorXd x = integrator.advance_to(t, stop);
      EXPECT_EQ(integrator.time(), t);
      EXPECT_EIGEN_NEAR(x, Eigen::Vector2d(std::cos(t), -std::sin(t)), 1e-8) << "stop " << stop;
    }
  }
}

TEST_P(ErkTables, ResetRestartsFromTheGivenStateAndCountersAccumulate) {
  ErkOptions options;
  options.table = GetParam();
  ErkIntegrator integrator(2, oscillator(), options);
  integrator.reset(0.0, Eigen::Vector2d(1.0, 0.0));
  integrator.advance_to(1.0);
  const auto first = integrator.statistics();
  EXPECT_GT(first.steps, 0);
  integrator.reset(2.0, Eigen::Vector2d(0.0, 1.0));      // x = sin(t - 2)
  EXPECT_EQ(integrator.statistics().steps, first.steps); // nothing lost, nothing new
  const Eigen::VectorXd x = integrator.advance_to(2.5);
  EXPECT_EIGEN_NEAR(x, Eigen::Vector2d(std::sin(0.5), std::cos(0.5)), 1e-7);
  const auto total = integrator.statistics();
  EXPECT_EQ(total.restarts, 1);
  EXPECT_GT(total.steps, first.steps);
  EXPECT_GE(total.rhs_evaluations, 4 * total.steps); // at least 4 stages a step
}

INSTANTIATE_TEST_SUITE_P(EveryTable, ErkTables,
                         ::testing::Values(ErkTable::dormand_prince_5_4, ErkTable::fehlberg_8_7),
                         [](const auto &info) {
                           return info.param == ErkTable::fehlberg_8_7 ? "Fehlberg87"
                                                                       : "DormandPrince54";
                         });

} // namespace
