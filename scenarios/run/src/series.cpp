// Building a run's series: the truth from its source (a simulated flight, a
// kinematic model, Lorenz, or a recorded track), then sensed.
#include "chaostrack/scenarios/run/series.hpp"

#include "chaostrack/scenarios/tracks/flight_logs.hpp"
#include "chaostrack/scenarios/tracks/recorded_track.hpp"
#include "chaostrack/sim/kinematic.hpp"
#include "chaostrack/sim/simulator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace chaostrack::scenarios {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

sim::IntegratorOptions integrator_options(const IntegratorSpec &spec, double interval) {
  return sim::integrator_options(spec.method, spec.rtol, spec.atol,
                                 spec.step > 0 ? spec.step : interval);
}

int sample_count(const std::string &scenario, const Sampling &s, double interval,
                 double default_duration, std::optional<int> default_samples) {
  if (s.samples)
    return *s.samples;
  if (!s.duration && default_samples)
    return *default_samples;
  const double duration = s.duration ? *s.duration : default_duration;
  // In floating point first: a tiny interval must not overflow the int.
  const double count = std::floor(duration / interval + 1e-9) + 1.0;
  if (!(count <= kMaxSamples))
    throw ScenarioError(fmt::format("{}: {} s sampled every {} s makes {} samples, more than {}",
                                    scenario, duration, interval, count, kMaxSamples));
  return static_cast<int>(count);
}

double median_step(const std::vector<double> &t) {
  std::vector<double> d;
  for (std::size_t i = 1; i < t.size(); ++i)
    d.push_back(t[i] - t[i - 1]);
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

int limit(int n, std::optional<int> max_samples) {
  return max_samples ? std::min(n, *max_samples) : n;
}

// The truth of a source before it is sensed, on its own grid.
struct SourceTruth {
  sim::Trajectory truth;
  std::vector<bool> valid; // false where a recording has a gap
  double interval = 0;
  std::vector<int> axes = {0, 1, 2}; // the observed axes of the truth's states
  std::vector<std::string> names = {"x", "y", "z"};
  std::vector<std::string> warnings;
  std::vector<sim::WaypointPass> waypoints;
  bool every_sample = false; // recorded times kept as they are: each one is measured
};

SourceTruth uav_truth(const Scenario &sc, const UavSource *u, std::optional<int> max_samples) {
  SourceTruth source;
  source.interval = sc.sampling.interval.value_or(0.2);
  const auto schedule = sim::build_schedule(u->maneuvers, u->guidance);
  // With goals the flight's length is known once flown: at most a day, or
  // the sampling's length, ending where the last maneuver ends.
  const bool sampled = sc.sampling.duration || sc.sampling.samples;
  const double longest = schedule.has_goals() && !sampled
                             ? std::min(sim::kMaxFlightDuration,
                                        (static_cast<double>(kMaxSamples) - 1) * source.interval)
                             : schedule.duration();
  const int full = sample_count(sc.name, sc.sampling, source.interval, longest, std::nullopt);
  const int n = limit(full, max_samples);
  if (!schedule.has_goals() && sc.sampling.duration &&
      *sc.sampling.duration > schedule.duration() + 1e-9)
    throw ScenarioError(fmt::format("{}: sampling duration {} s exceeds the maneuvers' {} s",
                                    sc.name, *sc.sampling.duration, schedule.duration()));
  Eigen::VectorXd x0(6);
  x0 << u->initial[0], u->initial[1], u->initial[2], u->initial[3], u->initial[4] * kDeg,
      u->initial[5] * kDeg;
  source.truth = sim::simulate_uav(
      sim::Uav3Dof(u->gravity), x0, schedule, sim::SampleGrid{0.0, source.interval, n},
      integrator_options(u->integrator, source.interval), schedule.has_goals());
  if (schedule.has_goals() && sampled && static_cast<int>(source.truth.size()) < n)
    throw ScenarioError(fmt::format("{}: the maneuvers end at t = {} s, before the sampling's "
                                    "{} samples ({} s)",
                                    sc.name, source.truth.t.back(), n, (n - 1) * source.interval));
  source.warnings = source.truth.warnings;
  source.waypoints = source.truth.waypoints;
  if (source.truth.unfinished_goal && n == full) // not when --samples shortened the flight
    source.warnings.push_back(*source.truth.unfinished_goal);
  source.valid.assign(source.truth.size(), true);
  return source;
}

SourceTruth kinematic_truth(const Scenario &sc, const KinematicSource *kin,
                            const RunOptions &options) {
  SourceTruth source;
  source.interval = sc.sampling.interval.value_or(0.2);
  const int n =
      limit(sample_count(sc.name, sc.sampling, source.interval, 0.0, 301), options.max_samples);
  sim::KinematicModel model;
  model.order = kin->model == "ca" ? 3 : 2;
  model.process_noise = kin->process_noise;
  model.seed = kin->seed && !options.seed
                   ? *kin->seed
                   : sim::derive_seed(options.seed.value_or(sc.seed), sim::kTruthStream);
  Eigen::VectorXd x0(3 * model.order);
  for (int a = 0; a < 3; ++a) {
    x0[a] = kin->position[a];
    x0[3 + a] = kin->velocity[a];
    if (model.order == 3)
      x0[6 + a] = kin->acceleration[a];
  }
  source.truth = sim::simulate_kinematic(model, x0, sim::SampleGrid{0.0, source.interval, n});
  source.valid.assign(source.truth.size(), true);
  return source;
}

SourceTruth lorenz_truth(const Scenario &sc, const LorenzSource *l,
                         std::optional<int> max_samples) {
  SourceTruth source;
  source.interval = sc.sampling.interval.value_or(0.02);
  const int n = limit(sample_count(sc.name, sc.sampling, source.interval, 0.0, 700), max_samples);
  source.truth = sim::simulate_lorenz(sim::Lorenz(l->sigma, l->r, l->b),
                                      Eigen::Vector3d(l->initial[0], l->initial[1], l->initial[2]),
                                      sim::SampleGrid{0.0, source.interval, n},
                                      integrator_options(l->integrator, source.interval));
  source.valid.assign(source.truth.size(), true);
  if (l->observe != "xyz") {
    source.axes = {l->observe == "x" ? 0 : l->observe == "y" ? 1 : 2};
    source.names = {l->observe};
  }
  return source;
}

SourceTruth recorded_truth(const Scenario &sc, const CsvSource &c, const RunOptions &options) {
  SourceTruth source;
  const auto path = sc.base_directory / c.file;
  auto track =
      c.format == "igc" ? load_track_igc(path, parse_igc_altitude(c.altitude), c.origin)
      : c.format == "gpx"
          ? load_track_gpx(path, c.origin)
          : load_track_csv(path, {c.columns, c.column_map, c.time_unit, c.observe}, c.origin);
  if (c.start_share && *c.start_share > 0) { // a seeded cut: from that share of its duration on
    const double from = track.t.front() + *c.start_share * (track.t.back() - track.t.front());
    const auto first = static_cast<long>(
        std::lower_bound(track.t.begin(), track.t.end(), from - 1e-9) - track.t.begin());
    if (track.t.size() - static_cast<std::size_t>(first) < 2)
      throw ScenarioError(fmt::format("{}: start_share {:g} leaves fewer than 2 samples of {}",
                                      sc.name, *c.start_share, path.string()));
    track.t.erase(track.t.begin(), track.t.begin() + first);
    track.position.erase(track.position.begin(), track.position.begin() + first);
  }
  // Times read as seconds that step like milliseconds (or far finer than a
  // tracker samples) are most likely a unit mistake: said, not guessed.
  const double step = median_step(track.t);
  if (c.format == "csv" && !c.time_unit_given && (step > 30 || step < 1e-3))
    source.warnings.push_back(fmt::format(
        "{}: the median time step is {:g} s, reading the times as seconds (the default); if "
        "they are {}, give time_unit ({})",
        path.string(), step, step > 30 ? "milliseconds" : "in another unit",
        step > 30 ? "time_unit: ms" : "s, ms or iso8601"));
  source.interval = sc.sampling.interval.value_or(step);
  if (c.observe != "xyz") { // a one-axis track: that coordinate alone is observed
    source.axes = {c.observe == "x" ? 0 : c.observe == "y" ? 1 : 2};
    source.names = {c.observe};
  }
  if (c.resample == "none") { // the recorded times: predictors take the true elapsed time
    if (sc.sampling.interval || sc.sensor.interval)
      throw ScenarioError(fmt::format("{}: resample: none keeps the recorded times and measures "
                                      "each; give no sampling or sensor source.interval",
                                      sc.name));
    source.every_sample = true;
    std::size_t n = track.t.size();
    if (sc.sampling.samples)
      n = std::min<std::size_t>(n, static_cast<std::size_t>(*sc.sampling.samples));
    if (sc.sampling.duration)
      n = static_cast<std::size_t>(
          std::upper_bound(track.t.begin(), track.t.end(),
                           track.t.front() + *sc.sampling.duration + 1e-9) -
          track.t.begin());
    if (options.max_samples)
      n = std::min<std::size_t>(n, static_cast<std::size_t>(*options.max_samples));
    source.truth.state_names = {"x", "y", "z"};
    source.truth.t.assign(track.t.begin(), track.t.begin() + static_cast<long>(n));
    source.truth.states.resize(static_cast<Eigen::Index>(n), 3);
    for (std::size_t k = 0; k < n; ++k)
      source.truth.states.row(static_cast<Eigen::Index>(k)) = track.position[k].transpose();
    source.valid.assign(n, true);
  } else {
    // Counted in floating point and bounded before the conversion (sample_count).
    std::optional<int> n;
    if (sc.sampling.samples || sc.sampling.duration || options.max_samples)
      n = sample_count(sc.name, sc.sampling, source.interval, track.t.back() - track.t.front(),
                       std::nullopt);
    if (options.max_samples)
      n = std::min(*n, *options.max_samples);
    const auto r = resample(track, source.interval, c.max_gap.value_or(1.5 * source.interval), n);
    source.truth.state_names = {"x", "y", "z"};
    source.truth.t = r.t;
    source.truth.states = r.position;
    source.valid = r.valid;
  }
  return source;
}

SourceTruth source_truth(const Scenario &sc, const RunOptions &options) {
  if (const auto *u = std::get_if<UavSource>(&sc.source))
    return uav_truth(sc, u, options.max_samples);
  if (const auto *kin = std::get_if<KinematicSource>(&sc.source))
    return kinematic_truth(sc, kin, options);
  if (const auto *l = std::get_if<LorenzSource>(&sc.source))
    return lorenz_truth(sc, l, options.max_samples);
  return recorded_truth(sc, std::get<CsvSource>(sc.source), options);
}

// The truth sensed: a recorded track's times kept as they are are each
// measured; otherwise the sensor samples every `stride`-th truth sample.
Series sensed(const Scenario &sc, SourceTruth &source, std::optional<std::uint64_t> seed_override) {
  const auto sensor = sensor_model(
      sc, source.every_sample ? source.truth.t[1] - source.truth.t[0] : source.interval,
      seed_override);
  const auto measured = sim::sense(sensor, source.truth);
  const int stride =
      source.every_sample ? 1 : static_cast<int>(std::lround(sensor.interval / source.interval));
  Series s;
  s.axes = source.names;
  s.source_samples = static_cast<int>(source.truth.size());
  s.warnings = std::move(source.warnings);
  s.waypoints = std::move(source.waypoints);
  const auto n = measured.size(), d = source.axes.size();
  s.t.resize(n);
  s.truth.resize(n, d);
  s.measured = Eigen::MatrixXd::Zero(n, d);
  s.truth_valid.resize(n);
  s.measured_valid.resize(n);
  s.arrival.resize(n);
  s.late = sensor.latency.has_value();
  const bool covariances = sensor.radar && sensor.radar->covariance;
  if (covariances) {
    s.measurement_covariance = Eigen::MatrixXd::Zero(n, d * d);
    s.covariance_valid.assign(n, false);
  }
  if (sensor.radar) {
    s.radar.resize(n);
    s.has_range_rate = sensor.radar->range_rate_sigma.has_value();
  }
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t src = k * stride;
    s.t[k] = measured[k].t;
    s.arrival[k] = measured[k].arrival;
    s.truth_valid[k] = source.valid[src];
    s.measured_valid[k] = measured[k].valid && source.valid[src];
    for (std::size_t a = 0; a < d; ++a) {
      s.truth(k, a) = source.truth.states(src, source.axes[a]);
      if (s.measured_valid[k])
        s.measured(k, a) = measured[k].position[source.axes[a]];
    }
    if (s.measured_valid[k] && measured[k].radar)
      s.radar[k] = *measured[k].radar;
    if (covariances && s.measured_valid[k] && measured[k].covariance) {
      for (std::size_t c = 0; c < d; ++c) // the observed axes' block, column by column
        for (std::size_t r = 0; r < d; ++r)
          s.measurement_covariance(k, c * d + r) =
              (*measured[k].covariance)(source.axes[r], source.axes[c]);
      s.covariance_valid[k] = true;
    }
  }
  return s;
}

} // namespace

sim::SensorModel sensor_model(const Scenario &sc, double interval,
                              std::optional<std::uint64_t> seed_override) {
  const auto &s = sc.sensor;
  const std::uint64_t base = seed_override ? *seed_override : sc.seed;
  const auto seed = [&](const std::optional<std::uint64_t> &given, std::uint64_t stream) {
    return given && !seed_override ? *given : sim::derive_seed(base, stream);
  };
  sim::SensorModel m;
  m.interval = s.interval ? *s.interval : interval;
  m.bias = Eigen::Vector3d(s.bias[0], s.bias[1], s.bias[2]);
  m.quantization = s.quantization;
  if (s.sigma[0] > 0 || s.sigma[1] > 0 || s.sigma[2] > 0)
    m.gaussian = sim::GaussianNoise{Eigen::Vector3d(s.sigma[0], s.sigma[1], s.sigma[2]),
                                    seed(s.gaussian_seed, sim::kGaussianStream)};
  if (s.outlier_model == "contamination" && s.outlier_rate > 0)
    m.outliers =
        sim::OutlierNoise{sim::OutlierNoise::Kind::contamination, s.outlier_rate, s.outlier_scale,
                          s.outlier_dof, seed(s.outlier_seed, sim::kOutlierStream)};
  else if (s.outlier_model == "student-t")
    m.outliers = sim::OutlierNoise{sim::OutlierNoise::Kind::student_t, 0.0, s.outlier_scale,
                                   s.outlier_dof, seed(s.outlier_seed, sim::kOutlierStream)};
  const double dropout =
      s.dropout_missing_fraction
          ? sim::DropoutModel::probability_for(*s.dropout_missing_fraction, s.dropout_burst)
          : s.dropout_probability;
  if (dropout > 0)
    m.dropout =
        sim::DropoutModel{dropout, s.dropout_burst, seed(s.dropout_seed, sim::kDropoutStream)};
  if (const auto &r = s.radar) {
    sim::RadarModel radar;
    radar.site = Eigen::Vector3d(r->site[0], r->site[1], r->site[2]);
    radar.range_sigma = r->range_sigma;
    radar.azimuth_sigma = r->azimuth_sigma * kDeg;
    radar.elevation_sigma = r->elevation_sigma * kDeg;
    radar.range_rate_sigma = r->range_rate_sigma;
    radar.detection_probability = r->detection_probability;
    if (r->max_range)
      radar.max_range = *r->max_range;
    radar.boresight_azimuth = r->boresight * kDeg;
    radar.azimuth_half_width = r->half_width * kDeg;
    radar.min_elevation = r->min_elevation * kDeg;
    radar.max_elevation = r->max_elevation * kDeg;
    radar.covariance = r->covariance;
    radar.noise_seed = seed(r->seed, sim::kRadarNoiseStream);
    radar.detection_seed = seed(r->detection_seed, sim::kDetectionStream);
    m.radar = radar;
  }
  if (const auto &l = s.latency) {
    sim::LatencyModel latency;
    latency.delay = l->delay;
    latency.jitter = l->jitter;
    latency.distribution = l->distribution == "exponential" ? sim::LatencyModel::Jitter::exponential
                                                            : sim::LatencyModel::Jitter::uniform;
    latency.seed = seed(l->seed, sim::kLatencyStream);
    m.latency = latency;
  }
  m.validate();
  return m;
}

Series make_series(const Scenario &sc, const RunOptions &options) {
  SourceTruth source = source_truth(sc, options);
  return sensed(sc, source, options.seed);
}

} // namespace chaostrack::scenarios
