#pragma once
// The online run: simulate (or load) the truth, sense it, feed every
// predictor one sample at a time, and score the predictions.
#include "chaostrack/metrics/metrics.hpp"
#include "chaostrack/scenarios/scenario.hpp"
#include "chaostrack/sim/sensor.hpp"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace chaostrack::scenarios {

// The observed series: truth (noise-free) and measurements, D axes.
struct Series {
  std::vector<std::string> axes; // e.g. x, y, z
  std::vector<double> t;
  Eigen::MatrixXd truth;
  std::vector<bool> truth_valid; // false where a recording has a gap
  Eigen::MatrixXd measured;      // zero where missing
  std::vector<bool> measured_valid;
  int source_samples = 0; // samples of the simulated or resampled truth
  std::size_t size() const { return t.size(); }
};

struct PredictorRun {
  std::string name, type;
  predictor::Parameters parameters; // every parameter in force, seed included
  predictor::Counters counters;     // after the last step
  Eigen::MatrixXd prediction;       // row k: the prediction of sample k, made at sample k - 1
  std::vector<bool> predicted;
  std::vector<double> step_time_us; // wall time of each step
  metrics::PredictionMetrics against_truth;
  std::optional<metrics::PredictionMetrics> against_measurements;
  metrics::TimingSummary step_time;
};

struct RunResult {
  std::string scenario;
  std::uint64_t seed = 0;
  // The scenario as run: every default, noise seed and predictor seed written
  // out, so that running it (no options) repeats this run bit for bit.
  Scenario resolved;
  Series series;
  std::vector<PredictorRun> predictors;
};

struct RunOptions {
  // Replaces the scenario's seed, every noise seed and every derived predictor seed.
  std::optional<std::uint64_t> seed;
  std::optional<int> max_samples; // shortens the run (tests, CI)
};

// The noise seeds used: the scenario's own where given, else derived from its
// seed (sim::derive_seed); --seed replaces all of them.
sim::SensorModel sensor_model(const Scenario &scenario, double interval,
                              std::optional<std::uint64_t> seed_override);
Series make_series(const Scenario &scenario, const RunOptions &options = {});
// The scenario with the seed, noise seeds and every predictor's seed made
// explicit (a predictor's seed, unless given: predictor::predictor_seed of the
// scenario's seed and its place in the list) and the sample count of a
// shortened run; predictors' other defaults are filled in by run_scenario.
Scenario resolve_seeds(const Scenario &scenario, const RunOptions &options = {});
RunResult run_scenario(const Scenario &scenario, const RunOptions &options = {});

} // namespace chaostrack::scenarios
