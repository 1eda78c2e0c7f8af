#pragma once
// The run room: its series, the truth of its source (simulated, or a recorded
// track resampled) and the sensor's measurements of it.
#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/sim/sensor.hpp"
#include "chaostrack/sim/waypoints.hpp"

#include <Eigen/Core>

#include <cstdint>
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
  int source_samples = 0;                   // samples of the simulated or resampled truth
  std::vector<std::string> warnings;        // of the source, e.g. a maneuver's goal not reached
  std::vector<sim::WaypointPass> waypoints; // how a uav3dof source's waypoints were flown
  // When each measurement reaches the predictors: t[k] without a latency;
  // only a measured sample arrives.
  std::vector<double> arrival;
  bool late = false; // a latency was set
  // A radar's converted covariance of each measurement, d x d column by
  // column, where covariance_valid[k]; empty unless the radar states it.
  Eigen::MatrixXd measurement_covariance;
  std::vector<bool> covariance_valid;
  // A radar's readings where measured (range m, azimuth and elevation rad,
  // range rate m/s if read): for the outputs.
  std::vector<sim::RadarReading> radar;
  bool has_range_rate = false;
  std::size_t size() const { return t.size(); }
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

} // namespace chaostrack::scenarios
