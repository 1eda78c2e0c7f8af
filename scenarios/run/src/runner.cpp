// The online run in its phases: resolve, build the series, prepare the
// predictors, step, score (the outputs are written by run_outputs.cpp).
#include "chaostrack/scenarios/run/runner.hpp"

#include "chaostrack/predictor/calibration/calibrated_predictor.hpp"
#include "chaostrack/scenarios/run/tuning.hpp"
#include "scoring.hpp"

#include <Eigen/Cholesky>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace chaostrack::scenarios {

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
  const auto keys = predictor::seed_keys(predictor::display_names(r.predictors));
  for (std::size_t i = 0; i < r.predictors.size(); ++i) {
    auto &spec = r.predictors[i];
    if (registry.at(spec.type).seeded() && !spec.parameters.has("seed"))
      spec.parameters.set("seed", static_cast<double>(predictor::predictor_seed(r.seed, keys[i])));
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

// What a covariance handed over must be, checked where it enters the
// scoring: symmetric within a relative 1e-8 of its largest entry, and
// positive semi-definite (Cholesky of P + eps I, eps = 1e-9 of the largest
// diagonal entry). Empty if it is, else why not.
std::string covariance_fault(const Eigen::MatrixXd &P, Eigen::MatrixXd &scratch,
                             Eigen::LLT<Eigen::MatrixXd> &llt,
                             const std::vector<std::string> &axes) {
  const double largest = P.cwiseAbs().maxCoeff();
  for (Eigen::Index r = 0; r < P.rows(); ++r)
    for (Eigen::Index c = 0; c < r; ++c)
      if (std::abs(P(r, c) - P(c, r)) > 1e-8 * largest)
        return fmt::format("is not symmetric: entry ({0}, {1}) is {2:g} and ({1}, {0}) {3:g}",
                           axes[static_cast<std::size_t>(r)], axes[static_cast<std::size_t>(c)],
                           P(r, c), P(c, r));
  for (Eigen::Index a = 0; a < P.rows(); ++a)
    if (P(a, a) < 0)
      return fmt::format("is not positive semi-definite: the variance of {} is {:g}",
                         axes[static_cast<std::size_t>(a)], P(a, a));
  scratch = P;
  scratch.diagonal().array() += 1e-9 * P.diagonal().maxCoeff() + 1e-300;
  llt.compute(scratch);
  if (llt.info() != Eigen::Success)
    return "is not positive semi-definite: it has a negative eigenvalue";
  return {};
}

// Stores a prediction (and its covariance, if finite) as row `row` of `h`,
// with the source of its region; a non-finite prediction counts as none. A
// finite covariance that no Gaussian has ends the run (exit 1), naming the
// predictor, the sample and why.
struct Store {
  const std::vector<std::string> &axes;
  const std::vector<double> &t;
  Eigen::MatrixXd scratch;
  Eigen::LLT<Eigen::MatrixXd> llt;
  template <class Mean>
  void operator()(const std::string &name, HorizonRun &h, Eigen::Index row, const Mean &mean,
                  const Eigen::MatrixXd *covariance, predictor::RegionSource source) {
    if (!mean.allFinite())
      return;
    h.prediction.row(row) = mean.transpose();
    h.predicted[row] = true;
    const auto d = h.prediction.cols();
    if (!covariance || covariance->rows() != d || covariance->cols() != d ||
        !covariance->allFinite())
      return;
    if (const auto why = covariance_fault(*covariance, scratch, llt, axes); !why.empty())
      throw std::runtime_error(fmt::format(
          "{}: the covariance of its prediction of sample {} (t = {:g} s) at horizon {} {}", name,
          row, t[static_cast<std::size_t>(row)], h.horizon, why));
    if (h.covariance.size() == 0) { // the first covariance this predictor states
      h.covariance = Eigen::MatrixXd::Zero(h.prediction.rows(), d * d);
      h.covariance_valid.assign(h.prediction.rows(), false);
    }
    h.covariance.row(row) = Eigen::Map<const Eigen::RowVectorXd>(covariance->data(), d * d);
    h.covariance_valid[row] = true;
    h.region_source[static_cast<std::size_t>(row)] = source;
  }
};

// Row k of the run's component weights, if the predictor states them, one
// per label, finite.
void store_weights(PredictorRun &run, Eigen::Index k, const Eigen::VectorXd *w) {
  if (!w || w->size() != run.component_weights.cols() || !w->allFinite())
    return;
  run.component_weights.row(k) = w->transpose();
  run.component_weights_valid[static_cast<std::size_t>(k)] = true;
}

} // namespace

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

std::vector<std::string> RunResult::unscored() const {
  std::vector<std::string> out;
  for (const auto &p : predictors)
    if (!p.unscored.empty())
      out.push_back(p.unscored);
  return out;
}

namespace {

// The predictors of a run while it goes, beside the result it fills.
struct LivePredictors {
  std::vector<std::unique_ptr<predictor::Predictor>> predictors;
  // Each predictor under its calibration (unless `calibrate: false`): kept
  // typed to ask, after the run, which horizons' regions it calibrated.
  std::vector<const predictor::CalibratedPredictor *> calibrations;
  Delivery delivered;
  std::vector<long> inserted, dropped;          // late measurements taken, refused
  std::vector<std::vector<double>> forecast_us; // per predictor, per forecast
};

// Resolve: the seeds made explicit, then each `tune:` entry fitted on its
// training seeds (never this run's), so that the resolved scenario repeats
// this run without tuning again. `tuned` gets what each was tuned on.
RunResult resolve(const Scenario &sc, const RunOptions &options, std::vector<std::string> &tuned) {
  RunResult result;
  result.scenario = sc.name;
  result.seed = options.seed.value_or(sc.seed);
  result.resolved = resolve_seeds(sc, options);
  tuned.assign(result.resolved.predictors.size(), {});
  for (std::size_t i = 0; i < tuned.size(); ++i)
    if (auto &spec = result.resolved.predictors[i]; spec.tune)
      spec = tune_for_run(sc, spec, result.seed, tuned[i], options.max_samples);
  return result;
}

// Build the series, from the resolved scenario alone, and the horizons it
// scores; both written back into the resolved scenario.
void build_series(RunResult &result, std::optional<int> max_samples) {
  RunOptions shortened;
  shortened.max_samples = max_samples;
  result.series = make_series(result.resolved, shortened);
  if (max_samples) { // the same count again from the resolved scenario alone
    result.resolved.sampling.samples = result.series.source_samples;
    result.resolved.sampling.duration.reset();
  }
  const auto &s = result.series;
  const auto n = static_cast<Eigen::Index>(s.size());
  result.horizons = scored_horizons(result.resolved.metrics, n > 1 ? s.t[1] - s.t[0] : 0.0);
  if (!result.resolved.metrics.horizons_s.empty()) { // the resolved scenario lists samples
    result.resolved.metrics.horizons.assign(result.horizons.begin() + 1, result.horizons.end());
    if (result.resolved.metrics.horizons.empty())
      result.resolved.metrics.horizons = {1};
    result.resolved.metrics.horizons_s.clear();
  }
  check_prediction_memory(result.scenario, static_cast<std::size_t>(n),
                          result.resolved.predictors.size(), result.horizons.size(),
                          static_cast<int>(s.axes.size()));
}

// Prepare the predictors: each built (with every parameter in force written
// back), calibrated unless asked not to, told the run's facts, and given its
// empty rows; the delivery worked out and what it implies said.
LivePredictors prepare_predictors(RunResult &result, const std::vector<std::string> &tuned) {
  const auto &s = result.series;
  const int d = static_cast<int>(s.axes.size());
  const auto n = static_cast<Eigen::Index>(s.size());
  LivePredictors live;
  for (auto &spec : result.resolved.predictors) {
    auto built = predictor::predictor_registry().build(spec, d);
    if (spec.calibrate.mode == predictor::CalibrationSpec::Mode::never) {
      live.calibrations.push_back(nullptr);
    } else {
      auto calibrated = std::make_unique<predictor::CalibratedPredictor>(std::move(built.predictor),
                                                                         spec.calibrate);
      live.calibrations.push_back(calibrated.get());
      built.predictor = std::move(calibrated);
    }
    live.predictors.push_back(std::move(built.predictor));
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
      hr.region_source.assign(n, predictor::RegionSource::none);
      run.horizons.push_back(std::move(hr));
    }
    run.step_time_us.reserve(n);
    result.predictors.push_back(std::move(run));
  }
  live.delivered = delivery(s);
  if (live.delivered.undelivered > 0)
    result.series.warnings.push_back(
        fmt::format("{} measurements arrive more than {} samples late: never delivered",
                    live.delivered.undelivered, kMaxLateSamples));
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
  info.late_samples = live.delivered.late_samples;
  info.sample_times = s.t;
  // R for the calibration's check of a stated covariance: a simulated
  // position sensor's Gaussian noise where the run knows it; else the noise
  // the predictor declares (measurement_noise, as the scoring of a recorded
  // track takes it); else none, its covariance taken as one for the
  // measurement, the only reference there is. A radar that states each
  // covariance gives it per step instead.
  const bool known =
      !result.resolved.sensor.radar && !std::holds_alternative<CsvSource>(result.resolved.source);
  const auto diagonal = [d](const std::vector<double> &sd) {
    Eigen::MatrixXd R = Eigen::MatrixXd::Zero(d, d);
    for (int a = 0; a < d; ++a)
      R(a, a) = sd[static_cast<std::size_t>(a)] * sd[static_cast<std::size_t>(a)];
    return R;
  };
  for (std::size_t p = 0; p < live.predictors.size(); ++p) {
    const auto &parameters = result.predictors[p].parameters;
    if (known) {
      const auto &sigma = result.resolved.sensor.sigma;
      std::vector<double> sd;
      for (int a = 0; a < d; ++a)
        sd.push_back(sigma[static_cast<std::size_t>(std::min(a, 2))]);
      info.measurement_covariance = diagonal(sd);
    } else if (parameters.has("measurement_noise")) {
      info.measurement_covariance = diagonal(parameters.per_axis("measurement_noise", 1.0, d));
    } else {
      info.measurement_covariance = Eigen::MatrixXd::Zero(d, d);
    }
    info.label = result.predictors[p].name;
    live.predictors[p]->prepare(info);
    for (auto &w : live.predictors[p]->warnings())
      result.series.warnings.push_back(std::move(w));
    auto &run = result.predictors[p];
    run.component_labels = live.predictors[p]->component_labels();
    run.component_weights =
        Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(run.component_labels.size()));
    run.component_weights_valid.assign(run.has_components() ? n : 0, false);
  }
  live.inserted.assign(live.predictors.size(), 0);
  live.dropped.assign(live.predictors.size(), 0);
  live.forecast_us.resize(live.predictors.size());
  return live;
}

// Step: at each sample, every predictor takes the late measurements that
// arrived, then its step, then forecasts the further horizons; each step
// timed. The loop allocates nothing per sample.
void step(LivePredictors &live, RunResult &result) {
  const auto &s = result.series;
  const int d = static_cast<int>(s.axes.size());
  const auto n = static_cast<Eigen::Index>(s.size());
  const std::size_t H = result.horizons.size();
  const bool covariances = s.measurement_covariance.size() > 0;
  Eigen::MatrixXd R(d, d);
  Eigen::VectorXd late_z(d);
  // Stated covariances given to each predictor, and taken by it.
  std::vector<long> given(live.predictors.size(), 0), taken(live.predictors.size(), 0);
  const auto give_covariance = [&](std::size_t p, Eigen::Index k) {
    if (!covariances || !s.covariance_valid[static_cast<std::size_t>(k)])
      return;
    for (int c = 0; c < d; ++c) // stored column by column
      for (int r = 0; r < d; ++r)
        R(r, c) = s.measurement_covariance(k, c * d + r);
    ++given[p];
    taken[p] += live.predictors[p]->set_measurement_covariance(R) ? 1 : 0;
  };
  // A radar's raw readings, to the predictors that take them (set_raw_reading).
  const auto &radar_spec = result.resolved.sensor.radar;
  std::vector<bool> raw(live.predictors.size(), false);
  for (std::size_t p = 0; p < raw.size(); ++p)
    raw[p] = radar_spec && !s.radar.empty() && live.predictors[p]->takes_raw_readings();
  predictor::RawReading reading;
  if (radar_spec) {
    constexpr double kRad = M_PI / 180;
    reading.site = Eigen::Vector3d(radar_spec->site[0], radar_spec->site[1], radar_spec->site[2]);
    reading.range_sigma = radar_spec->range_sigma;
    reading.azimuth_sigma = radar_spec->azimuth_sigma * kRad;
    reading.elevation_sigma = radar_spec->elevation_sigma * kRad;
    reading.range_rate_sigma = radar_spec->range_rate_sigma;
  }
  const auto give_raw = [&](std::size_t p, Eigen::Index k) {
    if (!raw[p])
      return;
    const auto &r = s.radar[static_cast<std::size_t>(k)];
    reading.range = r.polar.range;
    reading.azimuth = r.polar.azimuth;
    reading.elevation = r.polar.elevation;
    reading.range_rate = r.range_rate;
    live.predictors[p]->set_raw_reading(reading);
  };
  auto &predictors = live.predictors;
  Eigen::VectorXd z(d);
  std::vector<double> times;
  std::vector<std::size_t> at; // the horizon of each of `times`
  predictor::Forecast forecast;
  Store store{s.axes, s.t, {}, {}};
  // The source of the region issued last at horizon rank i, from the
  // calibration where there is one.
  const auto source = [&](std::size_t p, std::size_t i, const Eigen::MatrixXd *covariance) {
    if (const auto *c = live.calibrations[p])
      return c->issued(i);
    return covariance ? predictor::RegionSource::own : predictor::RegionSource::none;
  };
  for (Eigen::Index k = 0; k + 1 < n; ++k) {
    z = s.measured.row(k).transpose();
    const bool on_time = live.delivered.on_time[static_cast<std::size_t>(k)];
    const auto &late = live.delivered.late[static_cast<std::size_t>(k)];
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
        give_covariance(p, row);
        give_raw(p, row);
        late_z = s.measured.row(row).transpose();
        if (predictors[p]->insert(s.t[j], late_z))
          ++live.inserted[p];
        else
          ++live.dropped[p];
      }
      if (on_time) {
        give_covariance(p, k);
        give_raw(p, k);
      }
      const Eigen::VectorXd *next = predictors[p]->step(s.t[k], z, on_time, s.t[k + 1]);
      const auto stop = std::chrono::steady_clock::now();
      run.step_time_us.push_back(std::chrono::duration<double, std::micro>(stop - start).count());
      if (run.has_components())
        store_weights(run, k, predictors[p]->component_weights());
      if (!next)
        continue;
      const Eigen::MatrixXd *covariance = predictors[p]->covariance();
      store(run.name, run.next(), k + 1, *next, covariance, source(p, 0, covariance));
      if (times.empty())
        continue;
      const auto begin = std::chrono::steady_clock::now();
      const bool ok = predictors[p]->forecast(times, forecast);
      live.forecast_us[p].push_back(
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - begin)
              .count());
      if (!ok || forecast.mean.rows() != d ||
          forecast.mean.cols() != static_cast<Eigen::Index>(times.size()))
        continue;
      const bool covariances = forecast.covariance.size() == times.size();
      for (std::size_t j = 0; j < times.size(); ++j) {
        auto &h = run.horizons[at[j]];
        const Eigen::MatrixXd *covariance = covariances ? &forecast.covariance[j] : nullptr;
        store(run.name, h, k + h.horizon, forecast.mean.col(j), covariance,
              source(p, at[j], covariance));
      }
    }
  }
  for (std::size_t p = 0; p < predictors.size(); ++p) {
    auto &run = result.predictors[p];
    if (given[p] > 0 && taken[p] == given[p] && run.parameters.has("measurement_noise")) {
      run.unused.emplace_back("measurement_noise",
                              "the sensor states each measurement's covariance, which it took "
                              "in its place");
      result.series.warnings.push_back(fmt::format(
          "{}: measurement_noise is unused in this run: the sensor states each measurement's "
          "covariance (covariance: true), which it takes in its place",
          run.name));
    }
  }
}

// Score: each predictor's counters, its horizons' metrics from their first
// scored rows, its timings, and why it scored nothing if it did.
void score_predictors(const LivePredictors &live, RunResult &result, bool allow_unscored) {
  const auto &s = result.series;
  const int warmup = result.resolved.metrics.options.warmup;
  const bool recorded = std::holds_alternative<CsvSource>(result.resolved.source);
  for (std::size_t p = 0; p < live.predictors.size(); ++p) {
    auto &run = result.predictors[p];
    run.counters = live.predictors[p]->counters();
    if (s.late) { // what the run delivered late to it, and what it could not take
      run.counters["late_inserted"] = {static_cast<double>(live.inserted[p])};
      run.counters["late_dropped"] = {static_cast<double>(live.dropped[p])};
    }
    set_first_scored(run, s, warmup);
    for (std::size_t i = 0; i < run.horizons.size(); ++i) {
      score(run.horizons[i], s, result.resolved.metrics, run.parameters, recorded);
    }
    run.step_time = metrics::summarise_times(run.step_time_us);
    run.forecast_time = metrics::summarise_times(live.forecast_us[p]);
    if (run.next().against_truth.scored == 0) {
      std::string why =
          unscored_reason(run, s, warmup, live.inserted[p], live.dropped[p], live.delivered);
      if (allow_unscored)
        result.series.warnings.push_back(why + ": its metrics are null (allow_unscored)");
      else
        run.unscored = why + "; write 'allow_unscored: true' in the scenario if that is expected";
    }
  }
  score_common_samples(result);
}

} // namespace

RunResult run_scenario(const Scenario &sc, const RunOptions &options) {
  std::vector<std::string> tuned;
  RunResult result = resolve(sc, options, tuned);
  // Everything from here on reads only the resolved scenario.
  build_series(result, options.max_samples);
  LivePredictors live = prepare_predictors(result, tuned);
  step(live, result);
  score_predictors(live, result, sc.allow_unscored);
  return result;
}

} // namespace chaostrack::scenarios
