// Running sweep cases: each one a scenario run of one predictor, in parallel.
#include "chaostrack/scenarios/run/runner.hpp"
#include "chaostrack/scenarios/run/tracking_run.hpp"
#include "chaostrack/scenarios/sweeps/sweep.hpp"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <stdexcept>

namespace chaostrack::scenarios {

Scenario case_scenario(const Sweep &sweep, const SweepCase &c) {
  Scenario s = sweep.vary == "all"
                   ? vary_flight(sweep.scenarios.at(c.scenario), sweep.variation, c.seed)
                   : sweep.scenarios.at(c.scenario);
  const SweepPredictor &p = sweep.predictors.at(c.predictor);
  predictor::PredictorSpec spec = p.spec;
  for (const auto &key : p.follow_sigma)
    spec.parameters.set(key, std::max(c.sigma, sweep.sigma_floor));
  // The case's own streams: derived from its seed and the predictor's name
  // (unique in a sweep), the same at every noise setting (common random numbers).
  if (predictor::predictor_registry().at(spec.type).seeded() && !spec.parameters.has("seed"))
    spec.parameters.set(
        "seed", static_cast<double>(predictor::predictor_seed(c.seed, spec.display_name())));
  s.predictors = {spec};
  if (auto &radar = s.sensor.radar) { // sigma is the range's; the angles follow (load_sweep: > 0)
    const double scale = c.sigma / radar->range_sigma;
    radar->range_sigma = c.sigma;
    radar->azimuth_sigma *= scale;
    radar->elevation_sigma *= scale;
    if (c.detection_probability)
      radar->detection_probability = *c.detection_probability;
  } else
    s.sensor.sigma = {c.sigma, c.sigma, c.sigma};
  if (c.delay) {
    if (!s.sensor.latency)
      s.sensor.latency = LatencySpec{};
    s.sensor.latency->delay = *c.delay;
  }
  if (c.outlier_rate) {
    s.sensor.outlier_model = *c.outlier_rate > 0 ? "contamination" : "none";
    s.sensor.outlier_rate = *c.outlier_rate;
    s.sensor.outlier_scale = sweep.outlier_scale;
  }
  if (c.dropout) {
    s.sensor.dropout_probability = *c.dropout; // the grid sweeps the start probability
    s.sensor.dropout_missing_fraction.reset();
    s.sensor.dropout_burst = sweep.dropout_burst;
  }
  if (c.clutter_rate) {
    if (!s.sensor.clutter)
      s.sensor.clutter = ClutterSpec{};
    s.sensor.clutter->rate = *c.clutter_rate;
    s.sensor.clutter->density.reset();
  }
  if (!c.association.empty())
    s.tracker->options.association = c.association;
  s.outputs = {false, false, false, false};
  return s;
}

namespace {

// A radar's measurement error per axis (CaseResult::measurement_error).
double measurement_error(const Series &s) {
  const auto d = static_cast<double>(s.axes.size());
  double sum = 0;
  long n = 0;
  const bool stated = s.measurement_covariance.size() > 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (!s.measured_valid[k])
      continue;
    if (stated && s.covariance_valid[k]) {
      for (Eigen::Index a = 0; a < static_cast<Eigen::Index>(d); ++a)
        sum += s.measurement_covariance(static_cast<Eigen::Index>(k),
                                        a * static_cast<Eigen::Index>(d) + a);
      ++n;
    } else if (!stated && s.truth_valid[k]) {
      sum +=
          (s.measured.row(static_cast<Eigen::Index>(k)) - s.truth.row(static_cast<Eigen::Index>(k)))
              .squaredNorm();
      ++n;
    }
  }
  return n > 0 ? std::sqrt(sum / (static_cast<double>(n) * d)) : 0.0;
}

// A tracker's case: its one tracker's GOSPA and counts, and its holding
// tracks' RMSE as the case's (at the next scan and at every horizon).
void tracking_case(const Scenario &scenario, const RunOptions &options, CaseResult &r) {
  const TrackingResult run = run_tracking(scenario, options);
  const auto &t = run.trackers.at(0);
  TrackingCaseResult m;
  m.gospa = t.mean_gospa;
  m.gospa_missed = t.mean_missed;
  m.gospa_false = t.mean_false;
  m.ospa = t.mean_ospa;
  for (const auto &target : t.targets) {
    m.track_breaks += static_cast<double>(target.breaks);
    m.id_switches += static_cast<double>(target.id_switches);
  }
  m.false_tracks = static_cast<double>(t.false_tracks);
  r.tracking = m;
  r.scored = static_cast<std::size_t>(t.scored.at(0));
  r.rmse_3d = r.scored ? t.rmse[0] : 0.0;
  r.rmse.assign(3, std::nan("")); // per axis: not kept for tracks
  // The detections' own error per axis, from their stated covariances.
  double trace = 0, n = 0;
  for (const auto &s : run.scans)
    for (const auto &d : s.detections)
      if (d.origin != "clutter" && d.covariance) {
        trace += d.covariance->trace();
        ++n;
      }
  r.measurement_error = n > 0 ? std::sqrt(trace / (3 * n)) : 0.0;
  for (std::size_t h = 0; h < run.horizons.size(); ++h) {
    HorizonResult hr;
    hr.horizon = run.horizons[h];
    hr.scored = static_cast<std::size_t>(t.scored[h]);
    hr.rmse_3d = hr.scored ? t.rmse[h] : 0.0;
    r.horizons.push_back(hr);
  }
  r.step_us = t.time_per_scan_us;
  r.axes = 3;
  r.ok = true;
}

} // namespace

CaseResult run_case(const Sweep &sweep, const SweepCase &c) {
  CaseResult r;
  r.id = c.id;
  const auto start = std::chrono::steady_clock::now();
  try {
    RunOptions options;
    options.seed = c.seed; // so `chaostrack run SCENARIO --seed SEED` repeats the case
    const Scenario scenario = case_scenario(sweep, c);
    if (scenario.tracker) {
      tracking_case(scenario, options, r);
      r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      return r;
    }
    const RunResult run = run_scenario(scenario, options);
    const auto &p = run.predictors.at(0);
    if (!p.unscored.empty())
      throw std::runtime_error(p.unscored);
    const auto &m = p.next().against_truth;
    r.rmse_3d = m.rmse_3d;
    r.max_3d = m.max_error_3d;
    r.fraction_above = m.fraction_above;
    for (const auto &a : m.axes)
      r.rmse.push_back(a.rmse);
    r.scored = m.scored;
    // A position sensor's stated sigma; a radar's from its readings.
    r.measurement_error = scenario.sensor.radar ? measurement_error(run.series) : c.sigma;
    for (const auto &h : p.horizons) {
      HorizonResult hr;
      hr.horizon = h.horizon;
      hr.rmse_3d = h.against_truth.rmse_3d;
      hr.max_3d = h.against_truth.max_error_3d;
      hr.scored = h.against_truth.scored;
      if (h.consistency && h.consistency->scored > 0) { // the own Gaussian's
        hr.nees = h.consistency->nees;
        hr.nees_series =
            metrics::nees_per_sample(h.prediction, h.predicted, h.covariance, own_regions(h),
                                     run.series.truth, run.series.truth_valid, h.first_scored);
      }
      if (h.regions.scored > 0) // every region's
        hr.coverage_95 = h.regions.coverage_95();
      if (h.regions.finite > 0)
        hr.sharpness_95 = h.regions.sharpness_95;
      if (h.regions.with_region() > 0)
        hr.whole_space_share = h.regions.whole_space_share();
      r.horizons.push_back(hr);
    }
    r.step_us = p.step_time.mean;
    r.axes = static_cast<int>(run.series.axes.size());
    r.ok = true;
  } catch (const std::exception &e) {
    r = CaseResult{};
    r.id = c.id;
    r.error = e.what();
  } catch (...) {
    r = CaseResult{};
    r.id = c.id;
    r.error = "unknown error";
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

std::vector<int> shard_cases(const Sweep &sweep, int shard_index, int shard_count) {
  if (shard_count < 1 || shard_index < 0 || shard_index >= shard_count)
    throw std::invalid_argument(
        fmt::format("shard {}/{}: need 0 <= i < N", shard_index, shard_count));
  std::vector<int> ids;
  for (const auto &c : sweep.cases)
    if (c.id % shard_count == shard_index)
      ids.push_back(c.id);
  return ids;
}

int run_sweep(const Sweep &sweep, SweepResults &results, const SweepRunOptions &o) {
  if (o.threads < 0 || o.limit < 0)
    throw std::invalid_argument(
        fmt::format("threads {} and limit {} must be >= 0", o.threads, o.limit));
  const auto mine = shard_cases(sweep, o.shard_index, o.shard_count);
  std::vector<int> pending;
  for (int id : mine)
    if (!results.done(id))
      pending.push_back(id);
  if (o.limit > 0 && static_cast<int>(pending.size()) > o.limit)
    pending.resize(o.limit);
  SweepProgress progress;
  progress.total = static_cast<int>(mine.size());
  progress.done = 0;
  for (int id : mine)
    progress.done += results.done(id) ? 1 : 0;
  for (const auto &r : results.results())
    progress.failed += r.ok ? 0 : 1;
  tbb::task_arena arena(o.threads == 0 ? tbb::task_arena::automatic : o.threads);
  arena.initialize();
  SweepEta eta(sweep, arena.max_concurrency());
  for (const auto &r : results.results())
    eta.finished(r);
  for (int id : pending)
    eta.pending(id);
  std::mutex mutex;
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const auto work = [&](int k) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      eta.started(pending[k], elapsed());
    }
    const CaseResult r = run_case(sweep, sweep.cases[pending[k]]);
    results.append(r);
    std::lock_guard<std::mutex> lock(mutex);
    eta.finished(r);
    eta.ended(r.id);
    if (o.progress) {
      ++progress.done;
      progress.failed += r.ok ? 0 : 1;
      progress.elapsed_seconds = elapsed();
      progress.eta_seconds = eta.seconds_left(progress.elapsed_seconds);
      o.progress(progress);
    }
  };
  progress.eta_seconds = eta.seconds_left(0.0);
  if (o.progress)
    o.progress(progress);
  arena.execute([&] {
    // Grain 1: cases differ in cost by 1000x (a Kalman filter against an LSTM).
    tbb::parallel_for(
        tbb::blocked_range<int>(0, static_cast<int>(pending.size()), 1),
        [&](const tbb::blocked_range<int> &range) {
          for (int k = range.begin(); k != range.end(); ++k)
            work(k);
        },
        tbb::simple_partitioner());
  });
  return static_cast<int>(pending.size());
}

} // namespace chaostrack::scenarios
