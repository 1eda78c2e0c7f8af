// The UAV and Lorenz simulations against closed forms and an independent
// integrator (Boost.Odeint).
#include "chaostrack/sim/errors.hpp"
#include "chaostrack/sim/paper_cases.hpp"
#include "chaostrack/sim/simulator.hpp"

#include "eigen_test_helpers.hpp"

#include <boost/numeric/odeint.hpp>
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>
#include <tuple>
#include <vector>

using namespace chaostrack::sim;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double g = Uav3Dof::kStandardGravity;

Eigen::VectorXd uav_state(double x, double y, double z, double v, double theta, double psi) {
  Eigen::VectorXd s(6);
  s << x, y, z, v, theta, psi;
  return s;
}

IntegratorOptions tight(const std::string &method = "cvode-bdf") {
  return integrator_options(method, 1e-11, 1e-11, 0.02);
}

// The adaptive integrators; every closed-form test runs with each.
const std::vector<std::string> kAdaptive = {"cvode-bdf", "cvode-adams", "arkode-dormand-prince",
                                            "arkode-fehlberg"};
std::string test_name(const std::string &method) {
  std::string name;
  for (char c : method)
    if (c != '-')
      name += c;
  return name;
}

class EveryIntegrator : public ::testing::TestWithParam<std::string> {};

std::string error_of(const std::function<void()> &f) {
  try {
    f();
  } catch (const std::exception &e) {
    return e.what();
  }
  return "(no exception)";
}

TEST_P(EveryIntegrator, StraightLevelFlightStaysStraightAtConstantSpeed) {
  const double v = 30.0, psi = 30.0 * kDeg;
  const ControlSchedule schedule({{20.0, level_flight()}});
  const auto traj = simulate_uav(Uav3Dof(), uav_state(5.0, -3.0, 800.0, v, 0.0, psi), schedule,
                                 SampleGrid{0.0, 0.2, 101}, tight(GetParam()));
  for (std::size_t k = 0; k < traj.size(); ++k) {
    const double t = traj.t[k];
    EXPECT_EIGEN_NEAR(
        traj.position(k),
        Eigen::Vector3d(5.0 + v * t * std::cos(psi), -3.0 + v * t * std::sin(psi), 800.0), 1e-6);
    EXPECT_NEAR(traj.states(k, 3), v, 1e-9);
  }
}

class CoordinatedTurn : public ::testing::TestWithParam<std::tuple<double, std::string>> {};

TEST_P(CoordinatedTurn, FliesACircleOfRadiusVSquaredOverGTanPhi) {
  const double degrees = std::get<0>(GetParam()), bank = degrees * kDeg, v = 35.0;
  const double radius = v * v / (g * std::tan(bank));
  const Eigen::Vector2d centre(0.0, radius); // heading east, banked right-hand positive: turns left
  for (const auto &schedule :
       {ControlSchedule({{40.0, level_turn(degrees)}}),
        ControlSchedule({{40.0, RawControls{{0.0, 1.0 / std::cos(bank), bank}}}})}) {
    const auto traj = simulate_uav(Uav3Dof(), uav_state(0, 0, 1000, v, 0, 0), schedule,
                                   SampleGrid{0.0, 0.2, 201}, tight(std::get<1>(GetParam())));
    for (std::size_t k = 0; k < traj.size(); ++k) {
      const Eigen::Vector2d p = traj.position(k).head<2>();
      EXPECT_NEAR((p - centre).norm() / std::abs(radius), 1.0, 1e-4) << "t = " << traj.t[k];
      EXPECT_NEAR(traj.states(k, 2), 1000.0, 1e-6);
      EXPECT_NEAR(traj.states(k, 5), g * std::tan(bank) / v * traj.t[k], 1e-7);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Banks, CoordinatedTurn,
                         ::testing::Combine(::testing::Values(30.0, 60.0, -45.0),
                                            ::testing::ValuesIn(kAdaptive)),
                         [](const auto &info) {
                           const int deg = static_cast<int>(std::get<0>(info.param));
                           return (deg < 0 ? "Minus" : "") + std::to_string(std::abs(deg)) + "Deg" +
                                  test_name(std::get<1>(info.param));
                         });

TEST_P(EveryIntegrator, ConstantFlightPathClimbGainsHeightAtVSinGamma) {
  const double gamma = 12.0 * kDeg, v = 28.0;
  const ControlSchedule schedule({{30.0, climb(12.0)}});
  const auto traj = simulate_uav(Uav3Dof(), uav_state(0, 0, 500, v, gamma, 0.4), schedule,
                                 SampleGrid{0.0, 0.5, 61}, tight(GetParam()));
  for (std::size_t k = 0; k < traj.size(); ++k) {
    EXPECT_NEAR(traj.states(k, 2), 500.0 + v * std::sin(gamma) * traj.t[k], 1e-6);
    EXPECT_NEAR(traj.states(k, 3), v, 1e-9);
    EXPECT_NEAR(traj.states(k, 4), gamma, 1e-10);
  }
}

TEST_P(EveryIntegrator, ControlsAreHeldBetweenSamplesAndRecorded) {
  // Raw pitch-up from level: with T = 1.5 held, theta' = g/v (1.5 - cos theta).
  const ControlSchedule schedule(
      {{1.0, RawControls{{0.0, 1.0, 0.0}}}, {1.0, RawControls{{0.3, 1.5, 0.1}}}});
  const auto traj = simulate_uav(Uav3Dof(), uav_state(0, 0, 1000, 30, 0, 0), schedule,
                                 SampleGrid{0.0, 0.5, 5}, tight(GetParam()));
  EXPECT_EIGEN_NEAR(traj.controls.row(1).transpose(), Eigen::Vector3d(0.0, 1.0, 0.0), 0.0);
  EXPECT_EIGEN_NEAR(traj.controls.row(2).transpose(), Eigen::Vector3d(0.3, 1.5, 0.1), 0.0);
  // Level until t = 1 exactly: no step has seen the later controls.
  EXPECT_EIGEN_NEAR(traj.states.row(2).transpose(), uav_state(30, 0, 1000, 30, 0, 0), 1e-8);
  EXPECT_GT(traj.states(3, 4), 0.0);
}

TEST(UavSimulation, EveryIntegratorAgreesOnAManeuveringFlight) {
  const auto c = paper_uav_case();
  IntegratorOptions rk4;
  rk4.kind = IntegratorKind::rk4;
  rk4.rk4_step = 0.01;
  const auto a = simulate_uav(Uav3Dof(), c.initial_state, c.schedule, c.grid, tight());
  const auto b = simulate_uav(Uav3Dof(), c.initial_state, c.schedule, c.grid, rk4);
  EXPECT_EIGEN_NEAR(a.states, b.states, 1e-5);
  // Across 299 control changes the two ERKStep pairs agree to 1e-7; CVODE
  // (BDF at 1e-11) is within 4e-6 m of them (sim/README.md).
  const auto dp =
      simulate_uav(Uav3Dof(), c.initial_state, c.schedule, c.grid, tight("arkode-dormand-prince"));
  const auto rkf =
      simulate_uav(Uav3Dof(), c.initial_state, c.schedule, c.grid, tight("arkode-fehlberg"));
  EXPECT_EIGEN_NEAR(dp.states, rkf.states, 1e-7);
  EXPECT_EIGEN_NEAR(a.states, rkf.states, 1e-5);
}

TEST_P(EveryIntegrator, SpeedReachingZeroIsAClearError) {
  const ControlSchedule stall({{20.0, RawControls{{-1.0, 1.0, 0.0}}}}); // v' = -2g
  const std::string what = error_of([&] {
    simulate_uav(Uav3Dof(), uav_state(0, 0, 1000, 30, 0, 0), stall, SampleGrid{0.0, 0.2, 101},
                 tight(GetParam()));
  });
  EXPECT_NE(what.find("speed"), std::string::npos) << what;
  EXPECT_NE(what.find("t = "), std::string::npos) << what;
}

TEST_P(EveryIntegrator, FlightPathAngleReachingNinetyDegreesIsAClearError) {
  const ControlSchedule loop({{20.0, RawControls{{2.0, 6.0, 0.0}}}});
  const std::string what = error_of([&] {
    simulate_uav(Uav3Dof(), uav_state(0, 0, 1000, 60, 0, 0), loop, SampleGrid{0.0, 0.2, 101},
                 tight(GetParam()));
  });
  EXPECT_NE(what.find("90 deg"), std::string::npos) << what;
  EXPECT_NE(what.find("t = "), std::string::npos) << what;
}

TEST(UavSimulation, BadInputIsRefusedBeforeIntegrating) {
  const ControlSchedule level({{10.0, level_flight()}});
  const SampleGrid grid{0.0, 0.2, 10};
  EXPECT_THROW(simulate_uav(Uav3Dof(), uav_state(0, 0, 0, 0.0, 0, 0), level, grid),
               std::invalid_argument);
  EXPECT_THROW(simulate_uav(Uav3Dof(), uav_state(0, 0, 0, -3.0, 0, 0), level, grid),
               std::invalid_argument);
  EXPECT_THROW(simulate_uav(Uav3Dof(), uav_state(0, 0, 0, 30, kPi / 2, 0), level, grid),
               std::invalid_argument);
  EXPECT_THROW(simulate_uav(Uav3Dof(), uav_state(std::nan(""), 0, 0, 30, 0, 0), level, grid),
               std::invalid_argument);
  EXPECT_THROW(simulate_uav(Uav3Dof(), uav_state(0, 0, 0, 30, 0, INFINITY), level, grid),
               std::invalid_argument);
  EXPECT_THROW(Uav3Dof(std::nan("")), std::invalid_argument);
  EXPECT_THROW(Uav3Dof(-9.8), std::invalid_argument);
  EXPECT_THROW(
      simulate_uav(Uav3Dof(), uav_state(0, 0, 0, 30, 0, 0), level, SampleGrid{0.0, -0.2, 10}),
      std::invalid_argument);
  EXPECT_THROW(
      simulate_uav(Uav3Dof(), uav_state(0, 0, 0, 30, 0, 0), level, SampleGrid{0.0, 0.2, 0}),
      std::invalid_argument);
  EXPECT_THROW(simulate_uav(Uav3Dof(), uav_state(0, 0, 0, 30, 0, 0), ControlSchedule(), grid),
               std::invalid_argument);
  IntegratorOptions rk4;
  rk4.kind = IntegratorKind::rk4;
  rk4.rk4_step = 0.03; // does not divide 0.2
  EXPECT_THROW(simulate_uav(Uav3Dof(), uav_state(0, 0, 0, 30, 0, 0), level, grid, rk4),
               std::invalid_argument);
}

// Lorenz --------------------------------------------------------------------

TEST_P(EveryIntegrator, LorenzMatchesAnIndependentTightIntegration) {
  using State = std::array<double, 3>;
  const Lorenz model(10.0, 28.0, 8.0 / 3.0);
  const SampleGrid grid{0.0, 0.02, 101}; // 2 s: short enough for chaos not to amplify errors
  State s{1.0, 0.0, 0.0};
  std::vector<State> reference;
  std::vector<double> times;
  for (int k = 0; k < grid.count; ++k)
    times.push_back(grid.time(k));
  namespace odeint = boost::numeric::odeint;
  const auto lorenz = [](const State &x, State &dx, double) {
    dx[0] = 10.0 * (x[1] - x[0]);
    dx[1] = x[0] * (28.0 - x[2]) - x[1];
    dx[2] = x[0] * x[1] - 8.0 / 3.0 * x[2];
  };
  odeint::integrate_times(
      odeint::make_dense_output(1e-13, 1e-13, odeint::runge_kutta_dopri5<State>()), lorenz, s,
      times.begin(), times.end(), 1e-4, [&](const State &x, double) { reference.push_back(x); });
  ASSERT_EQ(reference.size(), times.size());
  // Lorenz has no controls: the samples are the integrator's dense output.
  const auto traj = simulate_lorenz(model, {1.0, 0.0, 0.0}, grid, tight(GetParam()));
  for (int k = 0; k < grid.count; ++k)
    EXPECT_EIGEN_NEAR(traj.position(k),
                      Eigen::Vector3d(reference[k][0], reference[k][1], reference[k][2]), 1e-6)
        << "t = " << times[k];
}

INSTANTIATE_TEST_SUITE_P(Adaptive, EveryIntegrator, ::testing::ValuesIn(kAdaptive),
                         [](const auto &info) { return test_name(info.param); });

TEST(Integrators, BogackiShampineFollowsLorenzAtItsTolerance) {
  // RK23's tableau at rtol 1e-7 over one time unit of Lorenz: within 1e-4 of
  // CVODE at 1e-11 (a 3rd-order method: about the tolerance times the growth).
  SampleGrid grid;
  grid.interval = 0.025;
  grid.count = 41;
  const Eigen::Vector3d x0(1, 1, 20);
  const auto reference = simulate_lorenz(Lorenz(), x0, grid, tight("cvode-adams"));
  const auto bs = simulate_lorenz(Lorenz(), x0, grid,
                                  integrator_options("arkode-bogacki-shampine", 1e-7, 1e-7, 0.025));
  const double error = (reference.states - bs.states).cwiseAbs().maxCoeff();
  EXPECT_LT(error, 1e-4);
  EXPECT_GT(error, 1e-12); // not the reference itself
}

TEST(Integrators, EveryMethodIsNamedAndAnUnknownOneListsThem) {
  for (const auto &m : integrator_methods())
    EXPECT_NO_THROW(integrator_options(m, 1e-8, 1e-8, 0.1)) << m;
  EXPECT_EQ(integrator_options("arkode-fehlberg", 1e-8, 1e-8, 0.1).erk.table,
            ErkTable::fehlberg_8_7);
  EXPECT_EQ(integrator_options("cvode-bdf", 1e-8, 1e-8, 0.1).cvode.method, CvodeMethod::bdf_dense);
  EXPECT_EQ(integrator_options("arkode-bogacki-shampine", 1e-8, 1e-8, 0.1).erk.table,
            ErkTable::bogacki_shampine_3_2);
  const std::string what = error_of([] { integrator_options("arkode-euler", 1, 1, 1); });
  EXPECT_NE(what.find("'arkode-euler'"), std::string::npos) << what;
  EXPECT_NE(what.find("arkode-dormand-prince"), std::string::npos) << what;
}

TEST(LorenzSimulation, Rk4IsBitForBitTheHandWrittenScheme) {
  const double sigma = 10.0, r = 28.0, b = 8.0 / 3.0, h = 0.02;
  const auto f = [&](const double *x, double *dx) {
    dx[0] = sigma * (x[1] - x[0]);
    dx[1] = x[0] * (r - x[2]) - x[1];
    dx[2] = x[0] * x[1] - b * x[2];
  };
  const auto c = paper_lorenz_case();
  const auto traj = simulate_lorenz(c.model, c.initial_state, c.grid, c.integrator);
  ASSERT_EQ(traj.size(), 700u);
  double x[3] = {1.0, 0.0, 0.0};
  for (int k = 0; k < 700; ++k) {
    for (int i = 0; i < 3; ++i)
      ASSERT_EQ(traj.states(k, i), x[i]) << "sample " << k << " axis " << i;
    double k1[3], k2[3], k3[3], k4[3], tmp[3];
    f(x, k1);
    for (int i = 0; i < 3; ++i)
      tmp[i] = x[i] + (h / 2) * k1[i];
    f(tmp, k2);
    for (int i = 0; i < 3; ++i)
      tmp[i] = x[i] + (h / 2) * k2[i];
    f(tmp, k3);
    for (int i = 0; i < 3; ++i)
      tmp[i] = x[i] + h * k3[i];
    f(tmp, k4);
    for (int i = 0; i < 3; ++i)
      x[i] = x[i] + (h / 6) * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }
}

TEST(LorenzSimulation, BadParametersThrow) {
  EXPECT_THROW(Lorenz(std::nan(""), 28, 8.0 / 3), std::invalid_argument);
  EXPECT_THROW(Lorenz(10, INFINITY, 8.0 / 3), std::invalid_argument);
  EXPECT_THROW(Lorenz(10, 28, -1.0), std::invalid_argument);
  EXPECT_THROW(simulate_lorenz(Lorenz(), {std::nan(""), 0, 0}, SampleGrid{0, 0.02, 10}),
               std::invalid_argument);
}

TEST(LorenzSimulation, DivergenceIsAnErrorNotNaN) {
  // r huge and b tiny with RK4 at a coarse step blows up to Inf.
  IntegratorOptions rk4;
  rk4.kind = IntegratorKind::rk4;
  rk4.rk4_step = 0.5;
  const std::string what = error_of([&] {
    simulate_lorenz(Lorenz(10, 1e6, 1.0), {1, 1, 1}, SampleGrid{0, 0.5, 200}, rk4);
  });
  EXPECT_NE(what.find("not finite"), std::string::npos) << what;
}

} // namespace

// Sample times are the doubles nearest t0 + k dt in decimals, so they print as
// a reader writes them: 51 * 0.2 would print 10.200000000000001.
TEST(SampleGrid, TimesAreTheDoublesNearestTheDecimalTimes) {
  const SampleGrid grid{0.0, 0.2, 400};
  EXPECT_EQ(fmt::format("{}", grid.time(51)), "10.2");
  EXPECT_EQ(fmt::format("{}", grid.time(348)), "69.6");
  for (int k = 0; k < grid.count; ++k) // each the nearest double to k / 5
    EXPECT_EQ(grid.time(k), k / 5.0) << "k = " << k;
  EXPECT_EQ(sample_time(1.1, 0.01, 7), 1.17);
  EXPECT_EQ(sample_time(-3.5, 0.25, 3), -2.75);
  const double third = 1.0 / 3; // not a short decimal: t0 + k dt as before
  EXPECT_EQ(sample_time(0.0, third, 7), 7 * third);
}
