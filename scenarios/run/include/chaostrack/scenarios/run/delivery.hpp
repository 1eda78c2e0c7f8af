#pragma once
// The run room: which measurements reach the predictors at each step, on time or
// late (a sensor latency), and which never do.
#include "chaostrack/scenarios/run/series.hpp"

#include <cstddef>
#include <vector>

namespace chaostrack::scenarios {

// The run's delivery of measurements, late ones included. At each sample time t_k the measurements
// that arrived since t_{k-1} reach the predictors in arrival order (ties: the
// one taken first): sample k's own with the step on it if it has arrived by
// t_k, each older one before that step, late (Predictor::insert). One that
// would arrive after the last step, or more than kMaxLateSamples late, is
// never delivered.
constexpr int kMaxLateSamples = 1000;
struct Delivery {
  std::vector<std::vector<std::size_t>> late; // per step k: the samples inserted before it
  std::vector<bool> on_time;                  // per sample: measured and there at its step
  int late_samples = 0;                       // the most samples a delivered one was late
  std::size_t undelivered = 0;                // measured, never delivered
};
Delivery delivery(const Series &series);

} // namespace chaostrack::scenarios
