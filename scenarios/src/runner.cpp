#include "chaostrack/scenarios/runner.hpp"

#include "chaostrack/predictor/calibration/calibrated_predictor.hpp"
#include "chaostrack/scenarios/tuning.hpp"

#include "chaostrack/scenarios/flight_logs.hpp"
#include "chaostrack/scenarios/recorded_track.hpp"
#include "chaostrack/sim/errors.hpp"
#include "chaostrack/sim/kinematic.hpp"
#include "chaostrack/sim/sensor.hpp"
#include "chaostrack/sim/simulator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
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
  sim::Trajectory truth;
  std::vector<bool> truth_valid;
  double interval = 0;
  std::vector<int> axes = {0, 1, 2};
  std::vector<std::string> names = {"x", "y", "z"};
  std::vector<std::string> warnings;
  std::vector<sim::WaypointPass> waypoints;
  bool every_sample = false;
  const auto limit = [&](int n) {
    return options.max_samples ? std::min(n, *options.max_samples) : n;
  };

  if (const auto *u = std::get_if<UavSource>(&sc.source)) {
    interval = sc.sampling.interval.value_or(0.2);
    const auto schedule = sim::build_schedule(u->maneuvers, u->guidance);
    // With goals the flight's length is known once flown: at most a day, or
    // the sampling's length, ending where the last maneuver ends.
    const bool sampled = sc.sampling.duration || sc.sampling.samples;
    const double longest =
        schedule.has_goals() && !sampled
            ? std::min(sim::kMaxFlightDuration, (static_cast<double>(kMaxSamples) - 1) * interval)
            : schedule.duration();
    const int full = sample_count(sc.name, sc.sampling, interval, longest, std::nullopt);
    const int n = limit(full);
    if (!schedule.has_goals() && sc.sampling.duration &&
        *sc.sampling.duration > schedule.duration() + 1e-9)
      throw ScenarioError(fmt::format("{}: sampling duration {} s exceeds the maneuvers' {} s",
                                      sc.name, *sc.sampling.duration, schedule.duration()));
    Eigen::VectorXd x0(6);
    x0 << u->initial[0], u->initial[1], u->initial[2], u->initial[3], u->initial[4] * kDeg,
        u->initial[5] * kDeg;
    truth =
        sim::simulate_uav(sim::Uav3Dof(u->gravity), x0, schedule, sim::SampleGrid{0.0, interval, n},
                          integrator_options(u->integrator, interval), schedule.has_goals());
    if (schedule.has_goals() && sampled && static_cast<int>(truth.size()) < n)
      throw ScenarioError(fmt::format("{}: the maneuvers end at t = {} s, before the sampling's "
                                      "{} samples ({} s)",
                                      sc.name, truth.t.back(), n, (n - 1) * interval));
    warnings = truth.warnings;
    waypoints = truth.waypoints;
    if (truth.unfinished_goal && n == full) // not when --samples shortened the flight
      warnings.push_back(*truth.unfinished_goal);
    truth_valid.assign(truth.size(), true);
  } else if (const auto *kin = std::get_if<KinematicSource>(&sc.source)) {
    interval = sc.sampling.interval.value_or(0.2);
    const int n = limit(sample_count(sc.name, sc.sampling, interval, 0.0, 301));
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
    truth = sim::simulate_kinematic(model, x0, sim::SampleGrid{0.0, interval, n});
    truth_valid.assign(truth.size(), true);
  } else if (const auto *l = std::get_if<LorenzSource>(&sc.source)) {
    interval = sc.sampling.interval.value_or(0.02);
    const int n = limit(sample_count(sc.name, sc.sampling, interval, 0.0, 700));
    truth = sim::simulate_lorenz(sim::Lorenz(l->sigma, l->r, l->b),
                                 Eigen::Vector3d(l->initial[0], l->initial[1], l->initial[2]),
                                 sim::SampleGrid{0.0, interval, n},
                                 integrator_options(l->integrator, interval));
    truth_valid.assign(truth.size(), true);
    if (l->observe != "xyz") {
      axes = {l->observe == "x" ? 0 : l->observe == "y" ? 1 : 2};
      names = {l->observe};
    }
  } else {
    const auto &c = std::get<CsvSource>(sc.source);
    const auto path = sc.base_directory / c.file;
    const auto track = c.format == "igc"
                           ? load_track_igc(path, parse_igc_altitude(c.altitude), c.origin)
                       : c.format == "gpx"
                           ? load_track_gpx(path, c.origin)
                           : load_track_csv(path, {c.columns, c.column_map, c.time_unit}, c.origin);
    // Times read as seconds that step like milliseconds (or far finer than a
    // tracker samples) are most likely a unit mistake: said, not guessed.
    const double step = median_step(track.t);
    if (c.format == "csv" && !c.time_unit_given && (step > 30 || step < 1e-3))
      warnings.push_back(fmt::format(
          "{}: the median time step is {:g} s, reading the times as seconds (the default); if "
          "they are {}, give time_unit ({})",
          path.string(), step, step > 30 ? "milliseconds" : "in another unit",
          step > 30 ? "time_unit: ms" : "s, ms or iso8601"));
    interval = sc.sampling.interval.value_or(step);
    if (c.resample == "none") { // the recorded times: predictors take the true elapsed time
      if (sc.sampling.interval || sc.sensor.interval)
        throw ScenarioError(fmt::format("{}: resample: none keeps the recorded times and measures "
                                        "each; give no sampling or sensor interval",
                                        sc.name));
      every_sample = true;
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
      truth.state_names = {"x", "y", "z"};
      truth.t.assign(track.t.begin(), track.t.begin() + static_cast<long>(n));
      truth.states.resize(static_cast<Eigen::Index>(n), 3);
      for (std::size_t k = 0; k < n; ++k)
        truth.states.row(static_cast<Eigen::Index>(k)) = track.position[k].transpose();
      truth_valid.assign(n, true);
    } else {
      // Counted in floating point and bounded before the conversion (sample_count).
      std::optional<int> n;
      if (sc.sampling.samples || sc.sampling.duration || options.max_samples)
        n = sample_count(sc.name, sc.sampling, interval, track.t.back() - track.t.front(),
                         std::nullopt);
      if (options.max_samples)
        n = std::min(*n, *options.max_samples);
      const auto r = resample(track, interval, c.max_gap.value_or(1.5 * interval), n);
      truth.state_names = {"x", "y", "z"};
      truth.t = r.t;
      truth.states = r.position;
      truth_valid = r.valid;
    }
  }

  // Recorded times kept as they are: the sensor measures each of them.
  const auto sensor =
      sensor_model(sc, every_sample ? truth.t[1] - truth.t[0] : interval, options.seed);
  const auto measured = sim::sense(sensor, truth);
  const int stride = every_sample ? 1 : static_cast<int>(std::lround(sensor.interval / interval));
  Series s;
  s.axes = names;
  s.source_samples = static_cast<int>(truth.size());
  s.warnings = std::move(warnings);
  s.waypoints = std::move(waypoints);
  const auto n = measured.size(), d = axes.size();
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
    s.truth_valid[k] = truth_valid[src];
    s.measured_valid[k] = measured[k].valid && truth_valid[src];
    for (std::size_t a = 0; a < d; ++a) {
      s.truth(k, a) = truth.states(src, axes[a]);
      if (s.measured_valid[k])
        s.measured(k, a) = measured[k].position[axes[a]];
    }
    if (s.measured_valid[k] && measured[k].radar)
      s.radar[k] = *measured[k].radar;
    if (covariances && s.measured_valid[k] && measured[k].covariance) {
      for (std::size_t c = 0; c < d; ++c) // the observed axes' block, column by column
        for (std::size_t r = 0; r < d; ++r)
          s.measurement_covariance(k, c * d + r) = (*measured[k].covariance)(axes[r], axes[c]);
      s.covariance_valid[k] = true;
    }
  }
  return s;
}

Scenario resolve_seeds(const Scenario &sc, const RunOptions &options) {
  Scenario r = sc;
  r.seed = options.seed.value_or(sc.seed);
  const auto m = sensor_model(sc, 1.0, options.seed); // the seeds only
  r.sensor.gaussian_seed =
      m.gaussian ? m.gaussian->seed : sim::derive_seed(r.seed, sim::kGaussianStream);
  r.sensor.outlier_seed =
      m.outliers ? m.outliers->seed : sim::derive_seed(r.seed, sim::kOutlierStream);
  r.sensor.dropout_seed =
      m.dropout ? m.dropout->seed : sim::derive_seed(r.seed, sim::kDropoutStream);
  if (r.sensor.radar) {
    r.sensor.radar->seed = m.radar->noise_seed;
    r.sensor.radar->detection_seed = m.radar->detection_seed;
  }
  if (r.sensor.latency)
    r.sensor.latency->seed = m.latency->seed;
  if (auto *k = std::get_if<KinematicSource>(&r.source); k && (!k->seed || options.seed))
    k->seed = sim::derive_seed(r.seed, sim::kTruthStream); // the truth's own stream
  if (auto *c = std::get_if<CsvSource>(&r.source)) // readable from wherever the copy is saved
    c->file = std::filesystem::absolute(sc.base_directory / c->file).lexically_normal().string();
  const auto &registry = predictor::predictor_registry();
  for (std::size_t i = 0; i < r.predictors.size(); ++i) {
    auto &spec = r.predictors[i];
    if (registry.at(spec.type).seeded() && !spec.parameters.has("seed"))
      spec.parameters.set("seed", static_cast<double>(predictor::predictor_seed(r.seed, i)));
  }
  return r;
}

std::vector<int> scored_horizons(const MetricsSpec &m, double interval) {
  std::vector<int> h = {1};
  for (int v : m.horizons)
    h.push_back(v);
  for (double seconds : m.horizons_s) {
    // Nearest, ties up (1e-9 against the binary fractions: 0.3 / 0.2 is 1.4999...).
    const double samples = interval > 0 ? std::floor(seconds / interval + 0.5 + 1e-9) : 1.0;
    h.push_back(static_cast<int>(std::clamp(samples, 1.0, static_cast<double>(kMaxHorizon))));
  }
  std::sort(h.begin(), h.end());
  h.erase(std::unique(h.begin(), h.end()), h.end());
  return h;
}

namespace {

// The row from which each horizon is scored: a prediction h samples ahead
// counts if it was issued at or after the sample the first scored h = 1
// prediction was issued at (that one predicts row `first`, issued at first - 1).
void set_first_scored(PredictorRun &run, const Series &s, int warmup) {
  const auto &next = run.next();
  const auto n = static_cast<int>(next.predicted.size());
  int first = warmup;
  while (first < n && !(next.predicted[first] && s.truth_valid[first]))
    ++first;
  for (auto &h : run.horizons)
    h.first_scored = h.horizon == 1 ? warmup : std::max(warmup, first - 1 + h.horizon);
}

// Why a predictor scored nothing: what it was given and the warm-up.
std::string unscored_reason(const PredictorRun &run, const Series &s, int warmup, long inserted,
                            long dropped, const Delivery &delivered) {
  const auto n = static_cast<long>(s.size());
  const long missing = std::count(s.measured_valid.begin(), s.measured_valid.end(), false);
  const long on_time = std::count(delivered.on_time.begin(), delivered.on_time.end(), true);
  std::string why = fmt::format("{} scored none of the {} samples: {} measurements on time, {} "
                                "missing, {} dropped as late",
                                run.name, n, on_time, missing, dropped);
  // Arriving after the last step, or more than kMaxLateSamples late.
  if (const long never = n - missing - on_time - inserted - dropped; never > 0)
    why += fmt::format(", {} never delivered", never);
  why += fmt::format("; warmup {}", warmup);
  if (run.parameters.has("window"))
    why += fmt::format("; its window of {} samples may be longer than the run",
                       run.parameters.number("window", 0));
  return why;
}

// On a recorded track the only truth is the measurement: a prediction's
// error against it has covariance P + R, R the measurement's: the radar's
// converted covariance where the run gives one, else the R the predictor
// declares (its measurement_noise, a std per axis). None if it declares none.
std::optional<Eigen::MatrixXd> with_measurement_covariance(const HorizonRun &h, const Series &s,
                                                           const predictor::Parameters &p) {
  const auto n = h.covariance.rows(), d = h.prediction.cols();
  const bool radar = s.measurement_covariance.size() > 0;
  if (!radar && !p.has("measurement_noise"))
    return std::nullopt;
  Eigen::MatrixXd total = h.covariance;
  const auto sigma = p.per_axis("measurement_noise", 1.0, static_cast<int>(d));
  for (Eigen::Index k = 0; k < n; ++k)
    for (Eigen::Index a = 0; a < d; ++a)
      if (radar && s.covariance_valid[static_cast<std::size_t>(k)])
        for (Eigen::Index b = 0; b < d; ++b)
          total(k, b * d + a) += s.measurement_covariance(k, b * d + a);
      else
        total(k, a * d + a) +=
            sigma[static_cast<std::size_t>(a)] * sigma[static_cast<std::size_t>(a)];
  return total;
}

void score(HorizonRun &h, const Series &s, const MetricsSpec &m, const predictor::Parameters &p,
           bool recorded) {
  metrics::MetricOptions options = m.options;
  options.warmup = h.first_scored;
  h.against_truth = metrics::evaluate(h.prediction, h.predicted, s.truth, s.truth_valid, options);
  if (m.against_measurements)
    h.against_measurements =
        metrics::evaluate(h.prediction, h.predicted, s.measured, s.measured_valid, options);
  if (h.covariance.size() == 0)
    return;
  if (h.calibrated) { // a region for the measurement, from errors against it
    h.consistency =
        metrics::evaluate_consistency(h.prediction, h.predicted, h.covariance, h.covariance_valid,
                                      s.measured, s.measured_valid, options);
    h.consistency_against = "the measurement (calibrated region)";
    return;
  }
  if (!recorded) {
    h.consistency =
        metrics::evaluate_consistency(h.prediction, h.predicted, h.covariance, h.covariance_valid,
                                      s.truth, s.truth_valid, options);
    return;
  }
  if (const auto total = with_measurement_covariance(h, s, p)) {
    h.consistency =
        metrics::evaluate_consistency(h.prediction, h.predicted, *total, h.covariance_valid,
                                      s.measured, s.measured_valid, options);
    h.consistency_against = "the measurement, with P + R";
  }
}

// Stores a prediction (and its covariance, if finite) as row `row` of `h`;
// a non-finite prediction counts as none.
template <class Mean>
void store(HorizonRun &h, Eigen::Index row, const Mean &mean, const Eigen::MatrixXd *covariance) {
  if (!mean.allFinite())
    return;
  h.prediction.row(row) = mean.transpose();
  h.predicted[row] = true;
  const auto d = h.prediction.cols();
  if (!covariance || covariance->rows() != d || covariance->cols() != d || !covariance->allFinite())
    return;
  if (h.covariance.size() == 0) { // the first covariance this predictor states
    h.covariance = Eigen::MatrixXd::Zero(h.prediction.rows(), d * d);
    h.covariance_valid.assign(h.prediction.rows(), false);
  }
  h.covariance.row(row) = Eigen::Map<const Eigen::RowVectorXd>(covariance->data(), d * d);
  h.covariance_valid[row] = true;
}

// Row k of the run's component weights, if the predictor states them, one
// per label, finite.
void store_weights(PredictorRun &run, Eigen::Index k, const Eigen::VectorXd *w) {
  if (!w || w->size() != run.component_weights.cols() || !w->allFinite())
    return;
  run.component_weights.row(k) = w->transpose();
  run.component_weights_valid[static_cast<std::size_t>(k)] = true;
}

} // namespace

Delivery delivery(const Series &s) {
  const std::size_t n = s.size();
  Delivery d;
  d.late.resize(n);
  d.on_time.assign(n, false);
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < n; ++k)
    if (s.measured_valid[k])
      order.push_back(k);
  const auto arrival = [&](std::size_t k) { return s.arrival.empty() ? s.t[k] : s.arrival[k]; };
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return arrival(a) < arrival(b); });
  const std::size_t steps = n > 0 ? n - 1 : 0; // the last sample has no step
  for (const std::size_t j : order) {
    const double a = arrival(j);
    // The first step at or after the arrival (to rounding: delay 0.2 s on a
    // 0.2 s grid arrives with the next step).
    const auto it = std::lower_bound(
        s.t.begin() + static_cast<std::ptrdiff_t>(j), s.t.end(), a,
        [](double t, double at) { return t + 1e-9 * std::max(1.0, std::abs(t)) < at; });
    const auto k = static_cast<std::size_t>(it - s.t.begin());
    if (k == j)
      d.on_time[j] = true;
    else if (k >= steps)
      continue; // after the run
    else if (k - j > static_cast<std::size_t>(kMaxLateSamples))
      ++d.undelivered;
    else {
      d.late[k].push_back(j);
      d.late_samples = std::max(d.late_samples, static_cast<int>(k - j));
    }
  }
  return d;
}

void check_prediction_memory(const std::string &scenario, std::size_t n, std::size_t predictors,
                             std::size_t horizons, int d) {
  // Per sample, predictor and horizon: the mean (d), the covariance (d x d)
  // and two flags, in doubles.
  const double bytes = static_cast<double>(n) * static_cast<double>(predictors) *
                       static_cast<double>(horizons) * 8.0 * (d + d * d + 0.25);
  if (bytes > kMaxPredictionBytes)
    throw ScenarioError(fmt::format(
        "{}: {} samples x {} predictors x {} horizons of predictions need {:.1f} GiB, more than "
        "{:.0f} GiB: shorten the run (sampling, --samples) or score fewer predictors or horizons",
        scenario, n, predictors, horizons, bytes / (1 << 30), kMaxPredictionBytes / (1 << 30)));
}

std::vector<double> squared_error_differential(const HorizonRun &a, const HorizonRun &b,
                                               const Series &s) {
  std::vector<double> d;
  for (Eigen::Index k = std::max(a.first_scored, b.first_scored); k < s.truth.rows(); ++k)
    if (s.truth_valid[static_cast<std::size_t>(k)] && a.predicted[static_cast<std::size_t>(k)] &&
        b.predicted[static_cast<std::size_t>(k)])
      d.push_back((a.prediction.row(k) - s.truth.row(k)).squaredNorm() -
                  (b.prediction.row(k) - s.truth.row(k)).squaredNorm());
  return d;
}

std::vector<std::string> RunResult::unscored() const {
  std::vector<std::string> out;
  for (const auto &p : predictors)
    if (!p.unscored.empty())
      out.push_back(p.unscored);
  return out;
}

RunResult run_scenario(const Scenario &sc, const RunOptions &options) {
  RunResult result;
  result.scenario = sc.name;
  result.seed = options.seed.value_or(sc.seed);
  result.resolved = resolve_seeds(sc, options);
  // A `tune:` entry is fitted first, on its training seeds (never this
  // run's): the resolved scenario holds the tuned values, so that it
  // repeats this run without tuning again.
  std::vector<std::string> tuned(result.resolved.predictors.size());
  for (std::size_t i = 0; i < tuned.size(); ++i)
    if (auto &spec = result.resolved.predictors[i]; spec.tune)
      spec = tune_for_run(sc, spec, result.seed, tuned[i], options.max_samples);
  // Everything from here on reads only the resolved scenario.
  RunOptions shortened;
  shortened.max_samples = options.max_samples;
  result.series = make_series(result.resolved, shortened);
  if (options.max_samples) { // the same count again from the resolved scenario alone
    result.resolved.sampling.samples = result.series.source_samples;
    result.resolved.sampling.duration.reset();
  }
  const auto &s = result.series;
  const int d = static_cast<int>(s.axes.size());
  const auto n = static_cast<Eigen::Index>(s.size());
  result.horizons = scored_horizons(result.resolved.metrics, n > 1 ? s.t[1] - s.t[0] : 0.0);
  if (!result.resolved.metrics.horizons_s.empty()) { // the resolved scenario lists samples
    result.resolved.metrics.horizons.assign(result.horizons.begin() + 1, result.horizons.end());
    if (result.resolved.metrics.horizons.empty())
      result.resolved.metrics.horizons = {1};
    result.resolved.metrics.horizons_s.clear();
  }
  const std::size_t H = result.horizons.size();
  check_prediction_memory(sc.name, static_cast<std::size_t>(n), result.resolved.predictors.size(),
                          H, d);

  std::vector<std::unique_ptr<predictor::Predictor>> predictors;
  // Each predictor under its calibration (unless `calibrate: false`): kept
  // typed to ask, after the run, which horizons' regions it calibrated.
  std::vector<const predictor::CalibratedPredictor *> calibrations;
  for (auto &spec : result.resolved.predictors) {
    auto built = predictor::predictor_registry().build(spec, d);
    if (spec.calibrate.mode == predictor::CalibrationSpec::Mode::never) {
      calibrations.push_back(nullptr);
    } else {
      auto calibrated = std::make_unique<predictor::CalibratedPredictor>(std::move(built.predictor),
                                                                         spec.calibrate);
      calibrations.push_back(calibrated.get());
      built.predictor = std::move(calibrated);
    }
    predictors.push_back(std::move(built.predictor));
    spec.parameters = built.in_force;
    PredictorRun run;
    run.name = spec.display_name();
    run.type = spec.type;
    run.parameters = spec.parameters;
    run.calibrate = spec.calibrate;
    run.tuned = tuned[result.predictors.size()];
    for (int h : result.horizons) {
      HorizonRun hr;
      hr.horizon = h;
      hr.prediction = Eigen::MatrixXd::Zero(n, d);
      hr.predicted.assign(n, false);
      run.horizons.push_back(std::move(hr));
    }
    run.step_time_us.reserve(n);
    result.predictors.push_back(std::move(run));
  }
  const Delivery delivered = delivery(s);
  if (delivered.undelivered > 0)
    result.series.warnings.push_back(
        fmt::format("{} measurements arrive more than {} samples late: never delivered",
                    delivered.undelivered, kMaxLateSamples));
  // A delay longer than the whole run leaves no measurement on time: most
  // likely milliseconds written as a bare number, which reads as seconds.
  if (const auto &l = result.resolved.sensor.latency; l && n > 1 && l->delay > s.t[n - 1] - s.t[0])
    result.series.warnings.push_back(fmt::format(
        "latency delay {:g} s is longer than the run ({:g} s), so no measurement arrives in "
        "time; if {:g} ms was meant, write 'delay: {:g} ms'",
        l->delay, s.t[n - 1] - s.t[0], l->delay, l->delay));
  predictor::RunInfo info;
  info.interval = n > 1 ? s.t[1] - s.t[0] : 0.0;
  info.horizons = result.horizons;
  info.axes = s.axes;
  info.late_samples = delivered.late_samples;
  info.sample_times = s.t;
  const bool covariances = s.measurement_covariance.size() > 0;
  Eigen::MatrixXd R(d, d);
  Eigen::VectorXd late_z(d); // the run loop allocates nothing per sample
  const auto give_covariance = [&](predictor::Predictor &p, Eigen::Index k) {
    if (!covariances || !s.covariance_valid[static_cast<std::size_t>(k)])
      return;
    for (int c = 0; c < d; ++c) // stored column by column
      for (int r = 0; r < d; ++r)
        R(r, c) = s.measurement_covariance(k, c * d + r);
    p.set_measurement_covariance(R);
  };
  std::vector<long> inserted(predictors.size(), 0), dropped(predictors.size(), 0);
  for (std::size_t p = 0; p < predictors.size(); ++p) {
    info.label = result.predictors[p].name;
    predictors[p]->prepare(info);
    for (auto &w : predictors[p]->warnings())
      result.series.warnings.push_back(std::move(w));
    auto &run = result.predictors[p];
    run.component_labels = predictors[p]->component_labels();
    run.component_weights =
        Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(run.component_labels.size()));
    run.component_weights_valid.assign(run.has_components() ? n : 0, false);
  }
  Eigen::VectorXd z(d);
  std::vector<double> times;
  std::vector<std::size_t> at; // the horizon of each of `times`
  predictor::Forecast forecast;
  std::vector<std::vector<double>> forecast_us(predictors.size());
  for (Eigen::Index k = 0; k + 1 < n; ++k) {
    z = s.measured.row(k).transpose();
    const bool on_time = delivered.on_time[static_cast<std::size_t>(k)];
    const auto &late = delivered.late[static_cast<std::size_t>(k)];
    times.clear();
    at.clear();
    for (std::size_t i = 1; i < H; ++i)
      if (k + result.horizons[i] < n) {
        times.push_back(s.t[k + result.horizons[i]]);
        at.push_back(i);
      }
    for (std::size_t p = 0; p < predictors.size(); ++p) {
      auto &run = result.predictors[p];
      const auto start = std::chrono::steady_clock::now();
      for (const std::size_t j : late) { // in arrival order, before this step
        const auto row = static_cast<Eigen::Index>(j);
        give_covariance(*predictors[p], row);
        late_z = s.measured.row(row).transpose();
        if (predictors[p]->insert(s.t[j], late_z))
          ++inserted[p];
        else
          ++dropped[p];
      }
      if (on_time)
        give_covariance(*predictors[p], k);
      const Eigen::VectorXd *next = predictors[p]->step(s.t[k], z, on_time, s.t[k + 1]);
      const auto stop = std::chrono::steady_clock::now();
      run.step_time_us.push_back(std::chrono::duration<double, std::micro>(stop - start).count());
      if (run.has_components())
        store_weights(run, k, predictors[p]->component_weights());
      if (!next)
        continue;
      store(run.next(), k + 1, *next, predictors[p]->covariance());
      if (times.empty())
        continue;
      const auto begin = std::chrono::steady_clock::now();
      const bool ok = predictors[p]->forecast(times, forecast);
      forecast_us[p].push_back(
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - begin)
              .count());
      if (!ok || forecast.mean.rows() != d ||
          forecast.mean.cols() != static_cast<Eigen::Index>(times.size()))
        continue;
      const bool covariances = forecast.covariance.size() == times.size();
      for (std::size_t j = 0; j < times.size(); ++j) {
        auto &h = run.horizons[at[j]];
        store(h, k + h.horizon, forecast.mean.col(j),
              covariances ? &forecast.covariance[j] : nullptr);
      }
    }
  }
  for (std::size_t p = 0; p < predictors.size(); ++p) {
    auto &run = result.predictors[p];
    run.counters = predictors[p]->counters();
    if (s.late) { // what the run delivered late to it, and what it could not take
      run.counters["late_inserted"] = {static_cast<double>(inserted[p])};
      run.counters["late_dropped"] = {static_cast<double>(dropped[p])};
    }
    set_first_scored(run, s, result.resolved.metrics.options.warmup);
    for (std::size_t i = 0; i < run.horizons.size(); ++i) {
      auto &h = run.horizons[i];
      h.calibrated = calibrations[p] && calibrations[p]->calibrated(i) && h.covariance.size() > 0;
      score(h, s, result.resolved.metrics, run.parameters,
            std::holds_alternative<CsvSource>(result.resolved.source));
    }
    run.step_time = metrics::summarise_times(run.step_time_us);
    run.forecast_time = metrics::summarise_times(forecast_us[p]);
    if (run.next().against_truth.scored == 0) {
      std::string why = unscored_reason(run, s, result.resolved.metrics.options.warmup, inserted[p],
                                        dropped[p], delivered);
      if (sc.allow_unscored)
        result.series.warnings.push_back(why + ": its metrics are null (allow_unscored)");
      else
        run.unscored = why + "; write 'allow_unscored: true' in the scenario if that is expected";
    }
  }
  return result;
}

} // namespace chaostrack::scenarios
