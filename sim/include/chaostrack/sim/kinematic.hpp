#pragma once
// A truth drawn from the kinematic models the Kalman filters assume (Bar-
// Shalom, Li, Kirubarajan, Sections 6.3.2-6.3.3), so that a filter with the
// matching model and noise is the optimal predictor: per axis,
// x(k+1) = F x(k) + G w(k), w(k) ~ N(0, q^2) independent per axis and step;
// order 2 (constant velocity, discrete white-noise acceleration, G = [dt^2/2, dt])
// or 3 (constant acceleration, discrete Wiener-process acceleration, G = [dt^2/2, dt, 1]).
#include "chaostrack/sim/simulator.hpp"

#include <Eigen/Core>

#include <cstdint>

namespace chaostrack::sim {

struct KinematicModel {
  int order = 2;              // 2: constant velocity, 3: constant acceleration
  double process_noise = 1.0; // q: m/s^2 (order 2), m/s^2 per step (order 3)
  std::uint64_t seed = 4;
  void validate() const; // throws std::invalid_argument naming the value
};

// States [x y z vx vy vz] (order 2) or [x y z vx vy vz ax ay az] (order 3),
// one row per sample of `grid`, row 0 the initial state (3 x order values in
// that order); the grid's interval is the model's dt.
Trajectory simulate_kinematic(const KinematicModel &model, const Eigen::VectorXd &initial_state,
                              const SampleGrid &grid);

} // namespace chaostrack::sim
