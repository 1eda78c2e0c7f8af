#include "chaostrack/sim/kinematic.hpp"

#include <fmt/format.h>

#include <cmath>
#include <random>
#include <stdexcept>

namespace chaostrack::sim {

void KinematicModel::validate() const {
  if (order != 2 && order != 3)
    throw std::invalid_argument(
        fmt::format("kinematic order must be 2 (constant velocity) or 3 (constant "
                    "acceleration), got {}",
                    order));
  if (!std::isfinite(process_noise) || process_noise < 0)
    throw std::invalid_argument(
        fmt::format("kinematic process noise must be >= 0 and finite, got {}", process_noise));
}

Trajectory simulate_kinematic(const KinematicModel &model, const Eigen::VectorXd &x0,
                              const SampleGrid &grid) {
  model.validate();
  grid.validate();
  const int n = model.order;
  if (x0.size() != 3 * n || !x0.allFinite())
    throw std::invalid_argument(
        fmt::format("kinematic initial state needs {} finite values (position, velocity{}), got {}",
                    3 * n, n == 3 ? ", acceleration" : "", x0.size()));
  const double dt = grid.interval;
  // Per axis: F = [1 dt dt^2/2; 0 1 dt; 0 0 1] (its top-left n x n), G as above.
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  F(0, 1) = F(1, 2) = dt;
  F(0, 2) = dt * dt / 2;
  const Eigen::Vector3d G(dt * dt / 2, dt, 1.0);
  Trajectory t;
  t.state_names = {"x", "y", "z", "vx", "vy", "vz"};
  if (n == 3)
    t.state_names.insert(t.state_names.end(), {"ax", "ay", "az"});
  t.t.resize(grid.count);
  t.states.resize(grid.count, 3 * n);
  std::mt19937_64 rng(model.seed);
  std::normal_distribution<double> unit(0.0, 1.0); // q = 0 is allowed: a noise-free truth
  Eigen::VectorXd x = x0;
  for (int k = 0; k < grid.count; ++k) {
    t.t[k] = grid.time(k);
    t.states.row(k) = x.transpose();
    for (int a = 0; a < 3; ++a) { // state of axis a: x[a + 3 j], j = 0..n-1
      Eigen::Vector3d s = Eigen::Vector3d::Zero();
      for (int j = 0; j < n; ++j)
        s[j] = x[a + 3 * j];
      const double w = model.process_noise * unit(rng);
      const Eigen::Vector3d next = F.topLeftCorner(n, n) * s.head(n) + G.head(n) * w;
      for (int j = 0; j < n; ++j)
        x[a + 3 * j] = next[j];
    }
  }
  return t;
}

} // namespace chaostrack::sim
