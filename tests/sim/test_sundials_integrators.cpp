// What both SUNDIALS wrappers (CvodeIntegrator, ErkIntegrator) must do alike:
// stop times that no step crosses, and every failure as a clear exception
// (sundials_callbacks.hpp), never one across the C callback.
#include "chaostrack/sim/cvode_integrator.hpp"
#include "chaostrack/sim/erk_integrator.hpp"
#include "chaostrack/sim/errors.hpp"
#include "sim/oscillator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

using namespace chaostrack::sim;
using chaostrack::test::oscillator;

namespace {

template <class I> struct Solver;
template <> struct Solver<CvodeIntegrator> {
  using Options = CvodeOptions;
  static constexpr const char *call = "CVode failed at t = ", *too_much = "CV_TOO_MUCH_WORK";
};
template <> struct Solver<ErkIntegrator> {
  using Options = ErkOptions;
  static constexpr const char *call = "ERKStepEvolve failed at t = ",
                              *too_much = "ARK_TOO_MUCH_WORK";
};

template <class I> class SundialsIntegrator : public ::testing::Test {};
using Integrators = ::testing::Types<CvodeIntegrator, ErkIntegrator>;
TYPED_TEST_SUITE(SundialsIntegrator, Integrators);

TYPED_TEST(SundialsIntegrator, StopTimeKeepsStepsFromCrossingADiscontinuity) {
  // x' = 1 before t = 1 and -1 after: a stop at t = 1 and a reset there give
  // the exact tent x = 1 - |t - 1|.
  double slope = 1.0;
  TypeParam integrator(1, [&](double, const Eigen::Ref<const Eigen::VectorXd> &,
                              Eigen::Ref<Eigen::VectorXd> dx) { dx[0] = slope; });
  integrator.reset(0.0, Eigen::VectorXd::Zero(1));
  EXPECT_NEAR(integrator.advance_to(1.0)[0], 1.0, 1e-12);
  slope = -1.0;
  integrator.reset(1.0, integrator.state());
  EXPECT_NEAR(integrator.advance_to(1.7)[0], 0.3, 1e-12);
}

TYPED_TEST(SundialsIntegrator, TooMuchWorkNamesTheCallAndTime) {
  typename Solver<TypeParam>::Options options;
  options.max_steps_per_output = 2;
  TypeParam integrator(2, oscillator(), options);
  integrator.reset(0.0, Eigen::Vector2d(1.0, 0.0));
  try {
    integrator.advance_to(100.0);
    FAIL() << "expected SimulationError";
  } catch (const SimulationError &e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(Solver<TypeParam>::call), std::string::npos) << what;
    EXPECT_NE(what.find(Solver<TypeParam>::too_much), std::string::npos) << what;
  }
}

TYPED_TEST(SundialsIntegrator, ExceptionInRhsIsRethrownNotLeakedThroughC) {
  TypeParam integrator(
      1, [](double t, const Eigen::Ref<const Eigen::VectorXd> &, Eigen::Ref<Eigen::VectorXd> dx) {
        if (t > 0.5)
          throw std::domain_error("model refused");
        dx[0] = 1.0;
      });
  integrator.reset(0.0, Eigen::VectorXd::Zero(1));
  EXPECT_THROW(integrator.advance_to(1.0), std::domain_error);
}

TYPED_TEST(SundialsIntegrator, NonFiniteDerivativeIsAnError) {
  TypeParam integrator(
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

TYPED_TEST(SundialsIntegrator, BadParametersThrowInvalidArgument) {
  typename Solver<TypeParam>::Options bad;
  bad.relative_tolerance = -1.0;
  EXPECT_THROW(TypeParam(2, oscillator(), bad), std::invalid_argument);
  bad = {};
  bad.absolute_tolerance = std::nan("");
  EXPECT_THROW(TypeParam(2, oscillator(), bad), std::invalid_argument);
  bad = {};
  bad.max_steps_per_output = 0;
  EXPECT_THROW(TypeParam(2, oscillator(), bad), std::invalid_argument);
  EXPECT_THROW(TypeParam(0, oscillator()), std::invalid_argument);
  EXPECT_THROW(TypeParam(2, RhsFunction()), std::invalid_argument);
  TypeParam integrator(2, oscillator());
  EXPECT_THROW(integrator.advance_to(1.0), std::logic_error); // before reset
  EXPECT_THROW(integrator.reset(0.0, Eigen::Vector2d(std::nan(""), 0.0)), std::invalid_argument);
  EXPECT_THROW(integrator.reset(0.0, Eigen::Vector3d::Zero()), std::invalid_argument);
  integrator.reset(1.0, Eigen::Vector2d(1.0, 0.0));
  EXPECT_THROW(integrator.advance_to(0.5), std::invalid_argument);
}

} // namespace
