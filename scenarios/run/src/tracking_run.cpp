// A tracker's run: the scans, then each predictor tracking in a tracker of
// its own on them, then the scoring.
#include "chaostrack/scenarios/run/tracking_run.hpp"

#include "chaostrack/predictor/calibration/calibrated_predictor.hpp"
#include "chaostrack/predictor/seeds.hpp"
#include "chaostrack/predictor/tracking/tracker.hpp"
#include "chaostrack/scenarios/run/runner.hpp"
#include "tracking_scans.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>

namespace chaostrack::scenarios {
namespace {

// One tracker through every scan: the tracks after each, and each track's
// predictions at the horizons.
void track(const TrackingResult &r, const predictor::PredictorSpec &spec, std::uint64_t seed,
           TrackerRun &run, std::vector<TrackForecasts> &forecasts) {
  const auto &registry = predictor::predictor_registry();
  predictor::RunInfo info;
  info.interval = r.interval;
  info.horizons = r.horizons;
  info.axes = {"x", "y", "z"};
  info.label = spec.display_name();
  const Eigen::Matrix3d R = r.noise; // each detection's own goes with it
  info.measurement_covariance = R;
  const bool seeded = registry.at(spec.type).seeded();
  auto make = [&](std::uint64_t track_seed) -> std::unique_ptr<predictor::Predictor> {
    predictor::PredictorSpec one = spec;
    if (seeded)
      one.parameters.set("seed", static_cast<double>(track_seed));
    auto built = registry.build(one, 3);
    if (spec.calibrate.mode == predictor::CalibrationSpec::Mode::never)
      return std::move(built.predictor);
    return std::make_unique<predictor::CalibratedPredictor>(std::move(built.predictor),
                                                            spec.calibrate);
  };
  auto options = r.resolved.tracker->options;
  options.detection_probability = r.detection_probability;
  options.clutter_density = r.clutter_density;
  predictor::tracking::Tracker tracker(make, info, options, seed);
  const std::size_t K = r.scans.size();
  std::vector<Eigen::VectorXd> z;
  std::vector<Eigen::MatrixXd> noise;
  std::vector<double> times;
  double seconds = 0;
  for (std::size_t k = 0; k < K; ++k) {
    z.clear();
    noise.clear();
    for (const auto &d : r.scans[k].detections) {
      z.emplace_back(d.position);
      noise.emplace_back(d.covariance ? Eigen::MatrixXd(*d.covariance) : Eigen::MatrixXd(R));
    }
    const double t = r.scans[k].t;
    times.clear();
    for (int h : r.horizons)
      times.push_back(t + h * r.interval);
    const auto start = std::chrono::steady_clock::now();
    tracker.scan(t, z, times.front(), &noise);
    tracker.forecast(times);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::vector<TrackSnapshot> now;
    TrackForecasts f;
    for (const auto &k2 : tracker.tracks()) {
      TrackSnapshot s;
      s.id = k2.id;
      s.confirmed = k2.status == predictor::tracking::TrackStatus::confirmed;
      s.hit = k2.hit;
      s.estimate = k2.estimate;
      s.covariance = k2.gate_covariance.size() == 9 ? Eigen::Matrix3d(k2.gate_covariance)
                                                    : Eigen::Matrix3d::Constant(std::nan(""));
      now.push_back(s);
      f.ids.push_back(k2.id);
      f.predictions.push_back(k2.forecast_valid ? k2.forecasts
                                                : Eigen::MatrixXd::Zero(3, long(times.size())));
      f.valid.push_back(std::vector<bool>(times.size(), k2.forecast_valid));
      f.covariances.push_back(k2.forecast_valid ? k2.forecast_covariances
                                                : std::vector<Eigen::MatrixXd>(times.size()));
      f.own.push_back(k2.forecast_valid ? k2.forecast_own : std::vector<bool>(times.size(), false));
    }
    run.tracks.push_back(std::move(now));
    forecasts.push_back(std::move(f));
  }
  run.tracks_started = tracker.tracks_started();
  run.tracks_confirmed = tracker.tracks_confirmed();
  run.clusters = tracker.clusters();
  run.approximated_clusters = tracker.approximated_clusters();
  run.time_per_scan_us = K ? 1e6 * seconds / static_cast<double>(K) : 0.0;
}

// Predictor `i`'s tracker: its seed from the scenario's and its name.
TrackerRun track_one(const TrackingResult &r, std::size_t i,
                     std::vector<TrackForecasts> &forecasts) {
  const auto keys = predictor::seed_keys(predictor::display_names(r.resolved.predictors));
  const auto &spec = r.resolved.predictors.at(i);
  TrackerRun run;
  run.name = spec.display_name();
  run.type = spec.type;
  run.parameters = spec.parameters;
  track(r, spec, predictor::predictor_seed(r.seed, "tracker " + keys[i]), run, forecasts);
  return run;
}

} // namespace

TrackingResult tracking_scans(const Scenario &sc, const RunOptions &options) {
  if (!sc.tracker)
    throw ScenarioError(fmt::format("{}: no tracker: to run", sc.name));
  TrackingResult r;
  r.scenario = sc.name;
  r.resolved = resolve_seeds(sc, options);
  r.seed = r.resolved.seed;
  auto absolute = [&](std::string &file) {
    if (!file.empty()) // readable from wherever the resolved copy is saved
      file = std::filesystem::absolute(sc.base_directory / file).lexically_normal().string();
  };
  for (auto &t : r.resolved.targets)
    if (auto *c = std::get_if<CsvSource>(&t.source))
      absolute(c->file);
  if (r.resolved.detections) {
    absolute(r.resolved.detections->file);
    absolute(r.resolved.detections->truths);
  }
  r.resolved.tracker->gospa.validate();
  build_tracking_scans(r.resolved, options, r);
  r.horizons = scored_horizons(r.resolved.metrics, r.interval);
  return r;
}

TrackerRun track_scans(const TrackingResult &r, std::size_t index) {
  std::vector<TrackForecasts> forecasts;
  return track_one(r, index, forecasts);
}

TrackingResult run_tracking(const Scenario &sc, const RunOptions &options) {
  TrackingResult r = tracking_scans(sc, options);
  for (std::size_t i = 0; i < r.resolved.predictors.size(); ++i) {
    std::vector<TrackForecasts> forecasts;
    TrackerRun run = track_one(r, i, forecasts);
    score_tracker(r, forecasts, r.resolved.tracker->gospa, run);
    r.trackers.push_back(std::move(run));
  }
  return r;
}

} // namespace chaostrack::scenarios
