// The scenario file: the whole scenario from its YAML, its sampling, sensor
// and metrics here; its source and predictors in source_load.cpp and
// predictor_load.cpp.
#include "chaostrack/scenarios/file/scenario.hpp"

#include "chaostrack/predictor/plugin.hpp"
#include "chaostrack/scenarios/file/tracking_load.hpp"
#include "chaostrack/scenarios/file/yaml_reader.hpp"
#include "chaostrack/sim/simulator.hpp"
#include "chaostrack/sim/units.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace chaostrack::scenarios {
namespace {

using detail::YamlReader;
constexpr double kInf = std::numeric_limits<double>::infinity();

Sampling read_sampling(const YamlReader &r, const YAML::Node &node) {
  Sampling s;
  if (!node)
    return s;
  r.expect_map(node, "sampling", {"interval", "duration", "samples"});
  if (node["interval"])
    s.interval = r.bounded(node, "interval", 0, 0, kInf, sim::Quantity::time, true);
  if (node["duration"])
    s.duration =
        r.bounded(node, "duration", 0, 0, sim::kMaxFlightDuration, sim::Quantity::time, true);
  if (node["samples"])
    s.samples = r.whole(node, "samples", 0, 2, kMaxSamples);
  if (s.duration && s.samples)
    r.fail(node, "give sampling duration or samples, not both");
  return s;
}

RadarSpec read_radar(const YamlReader &r, const YAML::Node &node) {
  r.expect_map(node, "radar",
               {"site", "range_sigma", "azimuth_sigma", "elevation_sigma", "range_rate_sigma",
                "detection_probability", "max_range", "boresight", "half_width", "min_elevation",
                "max_elevation", "covariance", "seed", "detection_seed"});
  using sim::Quantity;
  RadarSpec s;
  s.site = r.triple(node, "site", s.site, Quantity::length);
  for (double v : s.site)
    if (!(std::abs(v) <= sim::kMaxLength))
      r.fail(node["site"], fmt::format("radar site coordinates must be within {:g} m, got {}",
                                       sim::kMaxLength, v));
  s.range_sigma = r.bounded(node, "range_sigma", 0, 0, kInf, Quantity::length);
  s.azimuth_sigma = r.bounded(node, "azimuth_sigma", 0, 0, 90, Quantity::angle);
  s.elevation_sigma = r.bounded(node, "elevation_sigma", 0, 0, 90, Quantity::angle);
  if (node["range_rate_sigma"])
    s.range_rate_sigma = r.bounded(node, "range_rate_sigma", 0, 0, kInf, Quantity::speed);
  s.detection_probability = r.bounded(node, "detection_probability", 1, 0, 1);
  if (node["max_range"])
    s.max_range = r.bounded(node, "max_range", 0, 0, kInf, Quantity::length, true);
  s.boresight = r.bounded(node, "boresight", 0, -360, 360, Quantity::angle);
  s.half_width = r.bounded(node, "half_width", 180, 0, 180, Quantity::angle, true);
  s.min_elevation = r.bounded(node, "min_elevation", -90, -90, 90, Quantity::angle);
  s.max_elevation = r.bounded(node, "max_elevation", 90, -90, 90, Quantity::angle);
  if (s.min_elevation >= s.max_elevation)
    r.fail(node, fmt::format("radar min_elevation {} deg must be below max_elevation {} deg",
                             s.min_elevation, s.max_elevation));
  s.covariance = r.boolean(node, "covariance", false);
  s.seed = r.optional_seed(node, "seed");
  s.detection_seed = r.optional_seed(node, "detection_seed");
  return s;
}

SensorSpec read_sensor(const YamlReader &r, const YAML::Node &node) {
  SensorSpec s;
  if (!node)
    return s;
  r.expect_map(node, "sensor",
               {"interval", "gaussian", "outliers", "dropout", "bias", "quantization", "radar",
                "latency", "clutter"});
  if (node["interval"])
    s.interval = r.bounded(node, "interval", 0, 0, kInf, sim::Quantity::time, true);
  if (const auto g = node["gaussian"]) {
    r.expect_map(g, "gaussian", {"sigma", "seed"});
    s.sigma = r.triple(g, "sigma", s.sigma, sim::Quantity::length);
    for (double v : s.sigma)
      if (v < 0)
        r.fail(g["sigma"], fmt::format("gaussian sigma must be >= 0, got {}", v));
    s.gaussian_seed = r.optional_seed(g, "seed");
  }
  if (const auto o = node["outliers"]) {
    r.expect_map(o, "outliers", {"model", "rate", "scale", "dof", "seed"});
    s.outlier_model = r.choice(o, "model", "contamination", {"none", "contamination", "student-t"});
    s.outlier_rate = r.bounded(o, "rate", s.outlier_rate, 0, 1);
    s.outlier_scale = r.bounded(o, "scale", s.outlier_scale, 0, kInf);
    s.outlier_dof = r.bounded(o, "dof", s.outlier_dof, 0, kInf, true);
    s.outlier_seed = r.optional_seed(o, "seed");
  }
  if (const auto d = node["dropout"]) {
    r.expect_map(d, "dropout", {"probability", "missing_fraction", "burst", "seed"});
    if (d["probability"] && d["missing_fraction"])
      r.fail(d, "give dropout probability (of a burst starting) or missing_fraction (of the "
                "samples), not both");
    s.dropout_burst = r.whole(d, "burst", s.dropout_burst, 1, 1000000);
    if (d["missing_fraction"])
      s.dropout_missing_fraction = r.bounded(d, "missing_fraction", 0, 0, 1, false, true);
    else
      s.dropout_probability = r.bounded(d, "probability", 0, 0, 1, false, true);
    s.dropout_seed = r.optional_seed(d, "seed");
  }
  s.bias = r.triple(node, "bias", s.bias, sim::Quantity::length);
  s.quantization = r.bounded(node, "quantization", s.quantization, 0, kInf, sim::Quantity::length);
  if (const auto radar = node["radar"]) {
    if (s.sigma[0] > 0 || s.sigma[1] > 0 || s.sigma[2] > 0)
      r.fail(radar, "a radar's noise is polar (range_sigma, azimuth_sigma, elevation_sigma): "
                    "give it or a gaussian sigma, not both");
    s.radar = read_radar(r, radar);
  }
  if (const auto l = node["latency"]) {
    r.expect_map(l, "latency", {"delay", "jitter", "distribution", "seed"});
    LatencySpec spec;
    spec.delay = r.bounded(l, "delay", 0, 0, 86400, sim::Quantity::time);
    spec.jitter = r.bounded(l, "jitter", 0, 0, 86400, sim::Quantity::time);
    spec.distribution = r.choice(l, "distribution", spec.distribution, {"uniform", "exponential"});
    spec.seed = r.optional_seed(l, "seed");
    s.latency = spec;
  }
  if (const auto c = node["clutter"])
    s.clutter = detail::read_clutter(r, c);
  return s;
}

} // namespace

namespace {

MetricsSpec read_metrics(const YamlReader &r, const YAML::Node &node) {
  MetricsSpec m;
  if (!node)
    return m;
  r.expect_map(node, "metrics",
               {"warmup", "threshold", "block", "mape_floor", "against_measurements", "horizons",
                "horizons_s"});
  m.options.warmup = r.whole(node, "warmup", m.options.warmup, 0, 100000000);
  m.options.threshold = r.bounded(node, "threshold", m.options.threshold, 0, kInf);
  m.options.block = r.whole(node, "block", m.options.block, 1, 100000000);
  m.options.mape_floor = r.bounded(node, "mape_floor", m.options.mape_floor, 0, kInf);
  m.against_measurements = r.boolean(node, "against_measurements", m.against_measurements);
  if (node["horizons"] && node["horizons_s"])
    r.fail(node["horizons_s"], "give metrics horizons (samples) or horizons_s (seconds), not both");
  for (const char *key : {"horizons", "horizons_s"}) {
    const YAML::Node list = node[key];
    if (!list)
      continue;
    r.expect_sequence(list, fmt::format("metrics {}", key));
    if (list.size() < 1 || list.size() > kMaxHorizons)
      r.fail(list, fmt::format("metrics {} needs 1 to {} entries, got {}", key, kMaxHorizons,
                               list.size()));
    const bool seconds = std::string(key) == "horizons_s";
    m.horizons.clear();
    m.horizons_s.clear();
    for (const auto &item : list) {
      if (seconds) {
        const double h = r.number(item, "a horizon in seconds");
        if (!(h > 0) || h > 1e7)
          r.fail(item, fmt::format("a horizon in seconds must be in (0, 1e7], got {}", h));
        m.horizons_s.push_back(h);
      } else {
        const long long h = r.integer(item, "a horizon");
        if (h < 1 || h > kMaxHorizon)
          r.fail(item, fmt::format("a horizon must be a whole number of samples in [1, {}], got {}",
                                   kMaxHorizon, h));
        m.horizons.push_back(static_cast<int>(h));
      }
    }
  }
  return m;
}

} // namespace

int scenario_axes(const Scenario &s) {
  const auto *lorenz = std::get_if<LorenzSource>(&s.source);
  const auto *csv = std::get_if<CsvSource>(&s.source);
  return (lorenz && lorenz->observe != "xyz") || (csv && csv->observe != "xyz") ? 1 : 3;
}

std::vector<std::string> detail::read_plugins(const YamlReader &r, const YAML::Node &node,
                                              const std::filesystem::path &base) {
  std::vector<std::string> paths;
  if (!node)
    return paths;
  r.expect_sequence(node, "plugins");
  for (const auto &item : node) {
    const auto path = std::filesystem::absolute(base / r.text(item, "a plugin")).lexically_normal();
    try {
      paths.push_back(predictor::load_plugin(path.string()).path);
    } catch (const predictor::PluginError &e) {
      r.fail(item, e.what());
    }
  }
  return paths;
}

// What flies: `source:` (one target), `targets:` (several) or recorded
// `detections:`, one of them; the last two need a tracker.
static void read_what_flies(const detail::YamlReader &r, const YAML::Node &root, Scenario &s) {
  const int given =
      (root["source"] ? 1 : 0) + (root["targets"] ? 1 : 0) + (root["detections"] ? 1 : 0);
  if (given > 1)
    r.fail(root, "give source (one target), targets (several) or detections (recorded), one of "
                 "them");
  if (const auto t = root["tracker"])
    s.tracker = detail::read_tracker(r, t);
  if (root["targets"]) {
    s.targets = detail::read_targets(r, root["targets"], s.base_directory);
    s.source = s.targets.front().source;
  } else if (root["detections"]) {
    s.detections = detail::read_detections_source(r, root["detections"]);
  } else {
    s.source = detail::read_source(r, root, s.base_directory);
  }
  if ((root["targets"] || root["detections"]) && !s.tracker)
    r.fail(root["targets"] ? root["targets"] : root["detections"],
           "several targets or recorded detections need a tracker: (tracker: {association: gnn})");
}

static detail::ExpectationTargets expectation_targets(const Scenario &s) {
  detail::ExpectationTargets t;
  t.predictors = s.predictors;
  if (s.tracker)
    t.context = ExpectationContext::tracking;
  t.axes = {"x", "y", "z"};
  if (const auto *l = std::get_if<LorenzSource>(&s.source); l && l->observe != "xyz")
    t.axes = {l->observe};
  if (const auto *c = std::get_if<CsvSource>(&s.source); c && c->observe != "xyz")
    t.axes = {c->observe};
  if (s.metrics.horizons_s.empty()) // else known only once the interval is
    t.horizons = s.metrics.horizons;
  return t;
}

Scenario parse_scenario(const std::string &text, const std::string &file,
                        const std::filesystem::path &base_directory) {
  const YamlReader r(file);
  const YAML::Node root = r.load(text);
  if (!root || root.IsNull())
    throw ScenarioError(fmt::format("{}: the scenario is empty", file));
  r.expect_map(root, "the scenario",
               {"name", "description", "seed", "plugins", "source", "targets", "detections",
                "tracker", "sampling", "sensor", "predictors", "metrics", "outputs", "expect",
                "allow_unscored"});
  Scenario s;
  s.base_directory = base_directory;
  s.plugins = detail::read_plugins(r, root["plugins"], base_directory);
  s.name = r.text(root, "name", std::filesystem::path(file).stem().string());
  if (s.name.empty() ||
      s.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                               "0123456789._-") != std::string::npos ||
      s.name[0] == '.')
    r.fail(root["name"] ? root["name"] : root,
           fmt::format("name '{}' must be letters, digits, '.', '_' or '-' (it names the output "
                       "folder)",
                       s.name));
  s.description = r.text(root, "description", "");
  s.allow_unscored = r.boolean(root, "allow_unscored", false);
  if (const auto seed = r.optional_seed(root, "seed"))
    s.seed = *seed;
  read_what_flies(r, root, s);
  s.sampling = read_sampling(r, root["sampling"]);
  s.sensor = read_sensor(r, root["sensor"]);
  if (s.sensor.clutter && !s.tracker)
    r.fail(root["sensor"]["clutter"], "clutter needs a tracker: (the predictors alone take one "
                                      "detection a sample, always their target's)");
  if (s.sensor.clutter && s.sensor.radar && !s.sensor.radar->max_range && !s.sensor.clutter->box)
    r.fail(root["sensor"]["clutter"], "a radar's clutter is uniform over its field of view: give "
                                      "the radar a max_range");
  if (s.detections && root["sensor"])
    r.fail(root["sensor"], "recorded detections were sensed already: no sensor: here");
  if (!root["predictors"] && s.tracker) {
    s.predictors = {{"cv-kalman", "", {}}}; // the tracking engineer's yardstick
  } else if (const auto list = root["predictors"]) {
    r.expect_sequence(list, "predictors");
    for (const auto &item : list)
      s.predictors.push_back(detail::read_predictor(r, item, scenario_axes(s), base_directory));
  } else {
    // The honest yardsticks every run compares against.
    s.predictors = {{"persistence", "", {}}, {"cv-kalman", "", {}}, {"ca-kalman", "", {}}};
  }
  if (s.predictors.empty())
    r.fail(root["predictors"], "predictors is empty: list at least one, e.g. {type: cv-kalman}");
  // A predictor on raw readings needs a sensor that gives them (a radar, not a tracker's scans).
  for (std::size_t i = 0; i < s.predictors.size(); ++i) {
    const auto &spec = s.predictors[i];
    const auto &type = predictor::predictor_registry().at(spec.type);
    if (!type.needs_raw_readings || !type.needs_raw_readings(spec.parameters))
      continue;
    const YAML::Node at = root["predictors"] ? root["predictors"][i] : root;
    const bool convertible =
        std::any_of(type.parameters.begin(), type.parameters.end(),
                    [](const predictor::ParameterInfo &p) { return p.key == "measurement"; });
    if (!s.sensor.radar)
      r.fail(at,
             fmt::format("{} takes a radar's raw readings (range, azimuth, elevation), but "
                         "the sensor gives positions only: give it a radar{}",
                         spec.display_name(), convertible ? ", or measurement: converted" : ""));
    if (s.tracker)
      r.fail(at, fmt::format("{} takes a radar's raw readings, but a tracker's tracks get its "
                             "detections' positions{}",
                             spec.display_name(),
                             convertible ? ": give it measurement: converted" : ""));
  }
  s.metrics = read_metrics(r, root["metrics"]);
  if (const auto out = root["outputs"]) {
    r.expect_map(out, "outputs", {"trajectory_csv", "metrics_csv", "plots", "video"});
    s.outputs.plots = r.boolean(out, "plots", s.outputs.plots);
    s.outputs.video = r.boolean(out, "video", s.outputs.video);
    s.outputs.trajectory_csv = r.boolean(out, "trajectory_csv", s.outputs.trajectory_csv);
    s.outputs.metrics_csv = r.boolean(out, "metrics_csv", s.outputs.metrics_csv);
  }
  s.expect = detail::read_expectations(r, root["expect"], expectation_targets(s));
  s.warnings = r.warnings();
  return s;
}

Scenario load_scenario(const std::filesystem::path &path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw ScenarioError(fmt::format("{}: cannot open the scenario file", path.string()));
  std::ostringstream text;
  text << in.rdbuf();
  if (text.str().size() > (1u << 20))
    throw ScenarioError(fmt::format("{}: larger than 1 MiB, not a scenario", path.string()));
  return parse_scenario(text.str(), path.string(), path.parent_path());
}

} // namespace chaostrack::scenarios
