// The kinematic truth: the Kalman filters' own motion models, sampled.
#include "chaostrack/sim/kinematic.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace chaostrack::sim;

namespace {

// The per-axis process noise w(k) = x(k+1) - F x(k) of one axis, rows = steps.
Eigen::MatrixXd residuals(const Trajectory &t, int order, int axis, double dt) {
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  F(0, 1) = F(1, 2) = dt;
  F(0, 2) = dt * dt / 2;
  const auto n = static_cast<Eigen::Index>(t.size());
  Eigen::MatrixXd r(n - 1, order);
  for (Eigen::Index k = 0; k + 1 < n; ++k) {
    Eigen::VectorXd s(order), next(order);
    for (int j = 0; j < order; ++j) {
      s[j] = t.states(k, axis + 3 * j);
      next[j] = t.states(k + 1, axis + 3 * j);
    }
    r.row(k) = (next - F.topLeftCorner(order, order) * s).transpose();
  }
  return r;
}

} // namespace

TEST(Kinematic, IncrementsHaveTheModelsCovariance) {
  // w(k) = G q n(k): covariance q^2 G G^T with G = [dt^2/2, dt] (CV) or
  // [dt^2/2, dt, 1] (CA), independent across axes. 40000 steps: a sample
  // variance has a relative sd of sqrt(2/N) = 0.7 %; tolerance 4 %.
  const double q = 1.5, dt = 0.2;
  for (int order : {2, 3}) {
    SCOPED_TRACE(order);
    KinematicModel m;
    m.order = order;
    m.process_noise = q;
    m.seed = 7;
    Eigen::VectorXd x0 = Eigen::VectorXd::Zero(3 * order);
    x0[3] = 30;
    const auto t = simulate_kinematic(m, x0, SampleGrid{0.0, dt, 40001});
    ASSERT_EQ(t.states.cols(), 3 * order);
    EXPECT_EQ(t.states.row(0), x0.transpose());
    const Eigen::Vector3d G3(dt * dt / 2, dt, 1.0);
    const Eigen::VectorXd G = G3.head(order);
    const Eigen::MatrixXd want = q * q * G * G.transpose();
    for (int axis = 0; axis < 3; ++axis) {
      const Eigen::MatrixXd r = residuals(t, order, axis, dt);
      const Eigen::MatrixXd cov = r.transpose() * r / static_cast<double>(r.rows());
      for (int i = 0; i < order; ++i)
        for (int j = 0; j < order; ++j)
          EXPECT_NEAR(cov(i, j) / want(i, j), 1.0, 0.04)
              << "axis " << axis << " (" << i << j << ")";
    }
    // Across axes: the x and y noise are uncorrelated (|rho| < 4 / sqrt(N)).
    const Eigen::VectorXd wx = residuals(t, order, 0, dt).col(order - 1);
    const Eigen::VectorXd wy = residuals(t, order, 1, dt).col(order - 1);
    EXPECT_LT(std::abs(wx.dot(wy)) / std::sqrt(wx.squaredNorm() * wy.squaredNorm()),
              4 / std::sqrt(40000.0));
  }
}

TEST(Kinematic, SeededAndNoiseFreeIsStraightFlight) {
  KinematicModel m;
  Eigen::VectorXd x0(6);
  x0 << 0, 0, 1000, 30, 0, 0;
  const auto a = simulate_kinematic(m, x0, SampleGrid{0.0, 0.2, 50});
  const auto b = simulate_kinematic(m, x0, SampleGrid{0.0, 0.2, 50});
  EXPECT_EQ(a.states, b.states);
  m.seed = 5;
  EXPECT_NE(simulate_kinematic(m, x0, SampleGrid{0.0, 0.2, 50}).states, a.states);
  m.process_noise = 0;
  const auto c = simulate_kinematic(m, x0, SampleGrid{0.0, 0.2, 50});
  EXPECT_NEAR(c.states(49, 0), 30 * 0.2 * 49, 1e-9);
  EXPECT_EQ(c.states(49, 2), 1000);
}

TEST(Kinematic, BadModelsAreRefusedNamingTheValue) {
  KinematicModel m;
  m.order = 4;
  EXPECT_THROW(simulate_kinematic(m, Eigen::VectorXd::Zero(12), SampleGrid{}),
               std::invalid_argument);
  m = {};
  m.process_noise = -1;
  EXPECT_THROW(simulate_kinematic(m, Eigen::VectorXd::Zero(6), SampleGrid{}),
               std::invalid_argument);
  m = {};
  EXPECT_THROW(simulate_kinematic(m, Eigen::VectorXd::Zero(9), SampleGrid{}),
               std::invalid_argument);
}
