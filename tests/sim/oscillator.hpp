#pragma once
// The integrator tests' closed-form case: the harmonic oscillator x'' = -x,
// x = cos t and x' = -sin t from (1, 0).
#include "chaostrack/sim/sundials_callbacks.hpp"

namespace chaostrack::test {

inline sim::RhsFunction oscillator() {
  return [](double, const Eigen::Ref<const Eigen::VectorXd> &x, Eigen::Ref<Eigen::VectorXd> dx) {
    dx[0] = x[1];
    dx[1] = -x[0];
  };
}

} // namespace chaostrack::test
