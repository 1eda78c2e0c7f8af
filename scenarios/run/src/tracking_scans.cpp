// A tracker's run, its scans: every target sensed as a single-target run
// senses its source (the first with the scenario's own noise seeds, each
// other with seeds of its own), the sensor's false alarms added, or
// recorded detections loaded.
#include "tracking_scans.hpp"

#include "chaostrack/predictor/seeds.hpp"
#include "chaostrack/sim/clutter.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace chaostrack::scenarios {
namespace {

struct SensedTarget {
  std::string id;
  double start = 0, end = std::numeric_limits<double>::infinity();
  Series series;
};

std::vector<SensedTarget> sense_targets(const Scenario &sc, const RunOptions &options) {
  std::vector<TargetSpec> targets = sc.targets;
  if (targets.empty())
    targets.push_back({"target", sc.source, std::nullopt, std::nullopt});
  std::vector<SensedTarget> out;
  const std::uint64_t base = options.seed.value_or(sc.seed);
  for (std::size_t i = 0; i < targets.size(); ++i) {
    Scenario one = sc;
    one.source = targets[i].source;
    if (std::holds_alternative<UavSource>(one.source)) { // a script flies its own length
      one.sampling.duration.reset();
      one.sampling.samples.reset();
    }
    one.targets.clear();
    one.tracker.reset();
    one.sensor.clutter.reset();
    if (one.sensor.radar) // a tracker weighs each detection by its own covariance
      one.sensor.radar->covariance = true;
    RunOptions o = options;
    if (i > 0)
      o.seed = sim::derive_seed(sim::derive_seed(base, sim::kTargetStream), i);
    SensedTarget t;
    t.id = targets[i].id;
    t.start = targets[i].start.value_or(0.0);
    if (targets[i].end)
      t.end = *targets[i].end;
    t.series = make_series(one, o);
    if (t.series.size() < 2)
      throw ScenarioError(fmt::format("{}: target '{}' has fewer than two samples", sc.name, t.id));
    out.push_back(std::move(t));
  }
  return out;
}

Eigen::Matrix3d gaussian_covariance(const SensorSpec &s) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
  for (int a = 0; a < 3; ++a)
    R(a, a) = s.sigma[static_cast<std::size_t>(a)] * s.sigma[static_cast<std::size_t>(a)];
  return R;
}

sim::RadarModel radar_model(const Scenario &sc) {
  return sensor_model(sc, 1.0, std::nullopt).radar.value();
}

// The share of a target's samples the sensor is meant to detect.
double stated_detection_probability(const SensorSpec &s) {
  double pd = s.radar ? s.radar->detection_probability : 1.0;
  const double p = s.dropout_probability, b = s.dropout_burst;
  pd *= 1 - (s.dropout_missing_fraction ? *s.dropout_missing_fraction : p * b / (1 + p * b));
  return std::clamp(pd, 0.01, 1.0);
}

void simulated_scans(const Scenario &sc, const RunOptions &options, TrackingResult &r) {
  const auto targets = sense_targets(sc, options);
  const auto &first = targets.front().series;
  r.interval = first.t[1] - first.t[0];
  const double t0 = first.t[0];
  long K = 0;
  for (const auto &t : targets) {
    const double dt = t.series.t[1] - t.series.t[0];
    if (std::abs(dt - r.interval) > 1e-9 * r.interval)
      throw ScenarioError(
          fmt::format("{}: target '{}' is sampled every {} s, the first every {} s: "
                      "a tracker's targets share one scan interval",
                      sc.name, t.id, dt, r.interval));
    K = std::max(K, std::lround((t.series.t.back() - t0) / r.interval) + 1);
  }
  // The run lasts as its sampling says, else as the longest flight.
  if (sc.sampling.samples)
    K = *sc.sampling.samples;
  else if (sc.sampling.duration)
    K = std::lround(*sc.sampling.duration / r.interval) + 1;
  if (options.max_samples)
    K = std::min<long>(K, *options.max_samples);
  if (K > kMaxSamples)
    throw ScenarioError(fmt::format("{}: {} scans, more than {}", sc.name, K, kMaxSamples));
  r.scans.resize(static_cast<std::size_t>(K));
  for (long k = 0; k < K; ++k)
    r.scans[static_cast<std::size_t>(k)].t = t0 + static_cast<double>(k) * r.interval;
  const Eigen::Matrix3d R = gaussian_covariance(sc.sensor);
  for (const auto &t : targets) {
    TargetTruthSeries truth;
    truth.id = t.id;
    truth.position = Eigen::MatrixXd::Zero(K, 3);
    truth.alive.assign(static_cast<std::size_t>(K), false);
    const auto &s = t.series;
    for (std::size_t j = 0; j < s.size(); ++j) {
      const long k = std::lround((t.start + s.t[j] - t0) / r.interval);
      if (k < 0 || k >= K)
        continue;
      const double when = r.scans[static_cast<std::size_t>(k)].t;
      if (when > t.end + 1e-9 || !s.truth_valid[j])
        continue;
      truth.position.row(k) = s.truth.row(static_cast<Eigen::Index>(j));
      truth.alive[static_cast<std::size_t>(k)] = true;
      if (!s.measured_valid[j])
        continue;
      Detection d;
      d.position = s.measured.row(static_cast<Eigen::Index>(j)).transpose();
      d.origin = t.id;
      if (!s.covariance_valid.empty() && s.covariance_valid[j])
        d.covariance = s.measurement_covariance.row(static_cast<Eigen::Index>(j))
                           .reshaped(3, 3); // column by column (the row is strided)
      else
        d.covariance = R;
      r.scans[static_cast<std::size_t>(k)].detections.push_back(d);
      ++r.detections;
    }
    r.truths.push_back(std::move(truth));
  }
  r.detection_probability = stated_detection_probability(sc.sensor);
  const auto &c = sc.sensor.clutter;
  if (!c)
    return;
  sim::ClutterModel model;
  model.rate = c->rate;
  model.density = c->density;
  model.seed =
      c->seed ? *c->seed : sim::derive_seed(options.seed.value_or(sc.seed), sim::kClutterStream);
  model.validate();
  double cartesian_volume = 0, mean = 0;
  if (sc.sensor.radar && !c->box) {
    const auto radar = radar_model(sc);
    mean = model.mean(sim::radar_space_volume(radar));
    cartesian_volume = std::pow(radar.max_range, 3) / 3 * 2 * radar.azimuth_half_width *
                       (std::sin(radar.max_elevation) - std::sin(radar.min_elevation));
    for (long k = 0; k < K; ++k)
      for (const auto &p : sim::radar_clutter(model, radar, static_cast<std::uint64_t>(k))) {
        Detection d;
        d.position = radar.site + sim::to_cartesian(p);
        d.covariance = sim::converted_covariance(p, radar.range_sigma, radar.azimuth_sigma,
                                                 radar.elevation_sigma);
        d.origin = "clutter";
        r.scans[static_cast<std::size_t>(k)].detections.push_back(d);
        ++r.false_alarms;
      }
  } else {
    Eigen::Vector3d lo, hi;
    if (c->box) {
      lo << (*c->box)[0], (*c->box)[1], (*c->box)[2];
      hi << (*c->box)[3], (*c->box)[4], (*c->box)[5];
    } else { // the truths' bounding box, widened
      lo.setConstant(std::numeric_limits<double>::infinity());
      hi = -lo;
      for (const auto &t : r.truths)
        for (long k = 0; k < K; ++k)
          if (t.alive[static_cast<std::size_t>(k)]) {
            lo = lo.cwiseMin(t.position.row(k).transpose());
            hi = hi.cwiseMax(t.position.row(k).transpose());
          }
      lo.array() -= c->margin;
      hi.array() += c->margin;
      hi = hi.cwiseMax(lo + Eigen::Vector3d::Constant(1.0)); // a flat flight's box has depth
    }
    cartesian_volume = (hi - lo).prod();
    mean = model.mean(cartesian_volume);
    const Eigen::Matrix3d clutter_R =
        sc.sensor.radar ? Eigen::Matrix3d(Eigen::Matrix3d::Identity() *
                                          std::pow(sc.sensor.radar->range_sigma, 2))
                        : R;
    for (long k = 0; k < K; ++k)
      for (const auto &p : sim::box_clutter(model, lo, hi, static_cast<std::uint64_t>(k))) {
        r.scans[static_cast<std::size_t>(k)].detections.push_back({p, clutter_R, "clutter"});
        ++r.false_alarms;
      }
  }
  r.clutter_density = cartesian_volume > 0 ? mean / cartesian_volume : 0.0;
}

void recorded_scans(const Scenario &sc, const RunOptions &options, TrackingResult &r) {
  const auto file = sc.base_directory / sc.detections->file;
  std::optional<RadarForm> radar;
  if (const auto &site = sc.detections->site)
    radar = RadarForm{{(*site)[0], (*site)[1], (*site)[2]},
                      sc.detections->range_sigma,
                      sc.detections->azimuth_sigma,
                      sc.detections->elevation_sigma};
  r.scans = load_detections_csv(file, radar);
  if (options.max_samples && static_cast<long>(r.scans.size()) > *options.max_samples)
    r.scans.resize(static_cast<std::size_t>(*options.max_samples));
  if (r.scans.size() < 2)
    throw ScenarioError(fmt::format("{}: {} holds {} scans: a tracker needs two or more", sc.name,
                                    file.string(), r.scans.size()));
  std::vector<double> steps;
  for (std::size_t k = 1; k < r.scans.size(); ++k)
    steps.push_back(r.scans[k].t - r.scans[k - 1].t);
  std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2), steps.end());
  r.interval = steps[steps.size() / 2];
  const auto K = static_cast<Eigen::Index>(r.scans.size());
  long clutter = 0, detected = 0;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto &s : r.scans)
    for (const auto &d : s.detections) {
      ++r.detections;
      clutter += d.origin == "clutter" ? 1 : 0;
      detected += !d.origin.empty() && d.origin != "clutter" ? 1 : 0;
      lo = lo.cwiseMin(d.position);
      hi = hi.cwiseMax(d.position);
    }
  r.false_alarms = static_cast<std::size_t>(clutter);
  long alive = 0;
  if (!sc.detections->truths.empty()) {
    const auto truths = load_truths_csv(sc.base_directory / sc.detections->truths);
    for (const auto &[id, truth] : truths) {
      TargetTruthSeries t;
      t.id = id;
      t.position = Eigen::MatrixXd::Zero(K, 3);
      t.alive.assign(static_cast<std::size_t>(K), false);
      for (Eigen::Index k = 0; k < K; ++k) { // linear between the truth's times, none outside
        const double when = r.scans[static_cast<std::size_t>(k)].t;
        const auto it = std::lower_bound(truth.t.begin(), truth.t.end(), when - 1e-9);
        if (it == truth.t.end())
          continue;
        const auto j = static_cast<std::size_t>(it - truth.t.begin());
        if (std::abs(truth.t[j] - when) <= 1e-9) {
          t.position.row(k) = truth.position[j].transpose();
        } else if (j > 0) {
          const double w = (when - truth.t[j - 1]) / (truth.t[j] - truth.t[j - 1]);
          t.position.row(k) = ((1 - w) * truth.position[j - 1] + w * truth.position[j]).transpose();
        } else {
          continue;
        }
        t.alive[static_cast<std::size_t>(k)] = true;
        ++alive;
      }
      r.truths.push_back(std::move(t));
    }
  }
  // What PDA and JPDA take unless told: from the origins where the file has them.
  r.detection_probability =
      alive > 0 && detected > 0 ? std::clamp(double(detected) / double(alive), 0.01, 1.0) : 0.9;
  const double volume = (hi - lo).cwiseMax(Eigen::Vector3d::Constant(1.0)).prod();
  r.clutter_density = clutter > 0 ? double(clutter) / double(K) / volume : 0.0;
}

} // namespace

void build_tracking_scans(const Scenario &sc, const RunOptions &options, TrackingResult &r) {
  if (sc.detections)
    recorded_scans(sc, options, r);
  else
    simulated_scans(sc, options, r);
  if (r.detections == 0)
    throw ScenarioError(
        fmt::format("{}: no scan holds a detection: there is nothing to track", sc.name));
  Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
  double n = 0;
  for (const auto &s : r.scans)
    for (const auto &d : s.detections)
      if (d.covariance) {
        R += *d.covariance;
        ++n;
      }
  r.noise = n > 0 ? Eigen::Matrix3d(R / n) : Eigen::Matrix3d::Identity();
  if (!(r.noise.diagonal().minCoeff() > 0))
    r.noise += Eigen::Matrix3d::Identity() * 1e-6;
  const auto &t = *sc.tracker;
  if (t.detection_probability_given)
    r.detection_probability = t.options.detection_probability;
  if (t.clutter_density_given)
    r.clutter_density = t.options.clutter_density;
}

} // namespace chaostrack::scenarios
