#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/scenarios/file/seed_list.hpp"

#include "chaostrack/predictor/plugin.hpp"
#include "chaostrack/scenarios/file/yaml_reader.hpp"
#include "chaostrack/sim/maneuver.hpp"
#include "chaostrack/sim/models.hpp"
#include "chaostrack/sim/simulator.hpp"
#include "chaostrack/sim/units.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace chaostrack::scenarios {
namespace {

using detail::YamlReader;
constexpr double kInf = std::numeric_limits<double>::infinity();

IntegratorSpec read_integrator(const YamlReader &r, const YAML::Node &map, IntegratorSpec spec) {
  const auto node = map["integrator"];
  if (!node)
    return spec;
  r.expect_map(node, "integrator", {"method", "rtol", "atol", "step"});
  const auto &methods = sim::integrator_methods();
  spec.method =
      r.choice(node, "method", spec.method, std::set<std::string>(methods.begin(), methods.end()));
  spec.rtol = r.bounded(node, "rtol", spec.rtol, 0, 1, true);
  spec.atol = r.bounded(node, "atol", spec.atol, 0, kInf, true);
  spec.step = r.bounded(node, "step", spec.step, 0, kInf, true);
  return spec;
}

// A waypoint: {x, y, z} with optional v or t (units allowed), or [x, y, z].
std::map<std::string, double> read_waypoint(const YamlReader &r, const YAML::Node &item) {
  std::map<std::string, double> point;
  if (item.IsSequence()) {
    if (item.size() != 3)
      r.fail(item,
             fmt::format("a waypoint as a list is [x, y, z] (m), got {} entries", item.size()));
    for (std::size_t a = 0; a < 3; ++a)
      point[std::string(1, "xyz"[a])] =
          r.number(item[a], "waypoint coordinate", sim::Quantity::length);
    return point;
  }
  if (!item.IsMap())
    r.fail(item, "a waypoint is {x: ..., y: ..., z: ...} (optionally v or t) or [x, y, z]");
  r.expect_map(item, "waypoint", sim::waypoint_keys());
  for (const auto &kv : item) {
    const std::string key = kv.first.Scalar();
    point[key] = r.number(kv.second, key, *sim::script_key_quantity(key));
  }
  for (const char *axis : {"x", "y", "z"})
    if (!point.count(axis))
      r.fail(item, fmt::format("a waypoint needs x, y and z (m); {} is missing", axis));
  if (point.count("v") && point.count("t"))
    r.fail(item, "a waypoint takes a speed v or a time t, not both");
  return point;
}

std::vector<std::map<std::string, double>> read_waypoints(const YamlReader &r,
                                                          const YAML::Node &list) {
  if (!list)
    return {};
  r.expect_sequence(list, "points");
  std::vector<std::map<std::string, double>> points;
  for (const auto &item : list)
    points.push_back(read_waypoint(r, item));
  if (points.empty())
    r.fail(list, "points is empty: give at least one waypoint, e.g. [{x: 500, y: 0, z: 1000}]");
  return points;
}

// The numeric keys of a maneuver (units allowed) and the radians warning.
void read_maneuver_values(const YamlReader &r, const YAML::Node &item,
                          const std::set<std::string> &skip, sim::ScriptSegment &seg) {
  for (const auto &kv : item) {
    const std::string key = kv.first.Scalar();
    if (skip.count(key))
      continue;
    const auto q = sim::script_key_quantity(key);
    seg.values[key] = q ? r.number(kv.second, key, *q) : r.number(kv.second, key);
    // Radians written where degrees are meant fly almost straight: say so.
    double bare = 0;
    const bool plain = kv.second.IsScalar() && YAML::convert<double>::decode(kv.second, bare);
    if (plain && (key == "bank" || key == "gamma") && bare != 0 && std::abs(bare) < 2)
      r.warn(kv.second,
             fmt::format("{} {} deg is below 2 deg: did you mean degrees? ({} rad = {:.4g} deg; "
                         "write '{} rad' to mean radians)",
                         key, bare, bare, bare * 180 / 3.14159265358979323846, bare));
  }
}

void check_maneuver(const YamlReader &r, const YAML::Node &item, const sim::ScriptSegment &seg,
                    const sim::GuidanceLaw &guidance) {
  try {
    sim::build_schedule({seg}, guidance);
  } catch (const std::invalid_argument &e) {
    const std::string what = e.what();
    r.fail(item, what.substr(what.find("): ") + 3));
  }
}

// `type: waypoints` is a uav3dof source flying one waypoints maneuver.
UavSource read_uav(const YamlReader &r, const YAML::Node &node, bool waypoints) {
  std::set<std::string> keys = {"type", "initial", "gravity", "guidance", "integrator"};
  if (waypoints) {
    keys.insert("points");
    for (const auto &k : sim::script_keys().at("waypoints"))
      keys.insert(k);
  } else {
    keys.insert("maneuvers");
  }
  r.expect_map(node, waypoints ? "source (waypoints)" : "source (uav3dof)", keys);
  UavSource s;
  if (const auto init = node["initial"]) {
    r.expect_map(init, "initial", {"x", "y", "z", "v", "theta", "psi"});
    const char *names[] = {"x", "y", "z", "v", "theta", "psi"};
    const sim::Quantity units[] = {sim::Quantity::length, sim::Quantity::length,
                                   sim::Quantity::length, sim::Quantity::speed,
                                   sim::Quantity::angle,  sim::Quantity::angle};
    for (int i = 0; i < 6; ++i)
      s.initial[i] = r.number(init, names[i], s.initial[i], units[i]);
    if (!(s.initial[3] > 0))
      r.fail(init["v"] ? init["v"] : init,
             fmt::format("initial speed v = {} m/s must be positive", s.initial[3]));
    if (std::abs(s.initial[4]) >= 89.9)
      r.fail(init["theta"], fmt::format("initial theta = {} deg must be within +-89.9 deg "
                                        "(Eq. 38 is singular at 90 deg)",
                                        s.initial[4]));
  }
  s.gravity = r.bounded(node, "gravity", s.gravity, 0, kInf, true);
  if (const auto g = node["guidance"]) {
    r.expect_map(g, "guidance",
                 {"k_theta", "k_speed", "max_climb_rate", "F_min", "F_max", "T_min", "T_max"});
    auto &law = s.guidance;
    law.k_theta = r.bounded(g, "k_theta", law.k_theta, 0, kInf, true);
    law.k_speed = r.bounded(g, "k_speed", law.k_speed, 0, kInf, true);
    law.max_climb_rate = r.bounded(g, "max_climb_rate", law.max_climb_rate, 0, kInf, true);
    law.F_min = r.number(g, "F_min", law.F_min);
    law.F_max = r.number(g, "F_max", law.F_max);
    law.T_min = r.number(g, "T_min", law.T_min);
    law.T_max = r.number(g, "T_max", law.T_max);
    try {
      law.validate();
    } catch (const std::invalid_argument &e) {
      r.fail(g, e.what());
    }
  }
  s.integrator = read_integrator(r, node, s.integrator);
  if (waypoints) {
    sim::ScriptSegment seg;
    seg.kind = "waypoints";
    if (!node["points"])
      r.fail(node, "source (waypoints) needs points, e.g. [{x: 500, y: 0, z: 1000}]");
    seg.points = read_waypoints(r, node["points"]);
    read_maneuver_values(r, node,
                         {"type", "initial", "gravity", "guidance", "integrator", "points"}, seg);
    check_maneuver(r, node, seg, s.guidance);
    s.maneuvers.push_back(std::move(seg));
    return s;
  }
  const auto list = node["maneuvers"];
  if (!list)
    r.fail(node, "source (uav3dof) needs a maneuvers list, e.g. [{maneuver: level, duration: 60}]");
  r.expect_sequence(list, "maneuvers");
  const auto &kinds = sim::script_keys();
  std::set<std::string> kind_names;
  for (const auto &[k, v] : kinds)
    kind_names.insert(k);
  double total = 0.0;
  for (const auto &item : list) {
    if (!item.IsMap() || !item["maneuver"])
      r.fail(item, "each maneuver is a map with 'maneuver' and 'duration', e.g. "
                   "{maneuver: turn, duration: 20, bank: 30}");
    sim::ScriptSegment seg;
    seg.kind = r.choice(item, "maneuver", "", kind_names);
    std::set<std::string> allowed = kinds.at(seg.kind);
    allowed.insert({"maneuver", "duration"});
    if (seg.kind == "waypoints") {
      allowed.insert("points");
      if (!item["points"])
        r.fail(item, "waypoints needs points, e.g. points: [{x: 500, y: 0, z: 1000}]");
      seg.points = read_waypoints(r, item["points"]);
    }
    r.expect_map(item, fmt::format("maneuver '{}'", seg.kind), allowed);
    if (item["duration"])
      seg.duration =
          r.bounded(item, "duration", 0, 0, sim::kMaxFlightDuration, sim::Quantity::time, true);
    total += seg.duration;
    if (total > sim::kMaxFlightDuration)
      r.fail(item, fmt::format("the maneuvers up to here last {} s, longer than the longest "
                               "flight, {} s",
                               total, sim::kMaxFlightDuration));
    read_maneuver_values(r, item, {"maneuver", "duration", "points"}, seg);
    check_maneuver(r, item, seg, s.guidance);
    s.maneuvers.push_back(std::move(seg));
  }
  if (s.maneuvers.empty())
    r.fail(list, "maneuvers is empty: give at least one, e.g. {maneuver: level, duration: 60}");
  return s;
}

LorenzSource read_lorenz(const YamlReader &r, const YAML::Node &node) {
  r.expect_map(node, "source (lorenz)",
               {"type", "sigma", "r", "b", "initial", "observe", "integrator"});
  LorenzSource s;
  s.sigma = r.bounded(node, "sigma", s.sigma, 0, kInf, true);
  s.r = r.number(node, "r", s.r);
  s.b = r.bounded(node, "b", s.b, 0, kInf, true);
  s.initial = r.triple(node, "initial", s.initial);
  s.observe = r.choice(node, "observe", s.observe, {"x", "y", "z", "xyz"});
  s.integrator = read_integrator(r, node, s.integrator);
  return s;
}

KinematicSource read_kinematic(const YamlReader &r, const YAML::Node &node) {
  r.expect_map(node, "source (kinematic)",
               {"type", "model", "process_noise", "position", "velocity", "acceleration", "seed"});
  KinematicSource s;
  s.model = r.choice(node, "model", s.model, {"cv", "ca"});
  s.process_noise = r.bounded(node, "process_noise", s.process_noise, 0, kInf, false);
  s.position = r.triple(node, "position", s.position);
  s.velocity = r.triple(node, "velocity", s.velocity);
  s.acceleration = r.triple(node, "acceleration", s.acceleration);
  if (s.model == "cv" && node["acceleration"])
    r.fail(node["acceleration"], "acceleration is a state of the ca model only");
  s.seed = r.optional_seed(node, "seed");
  return s;
}

CsvSource read_csv(const YamlReader &r, const YAML::Node &node, const std::filesystem::path &base,
                   const std::string &format) {
  CsvSource s;
  s.format = format;
  const std::string what = fmt::format("source ({})", format);
  if (format == "csv")
    r.expect_map(node, what,
                 {"type", "file", "columns", "time_unit", "resample", "origin", "max_gap"});
  else if (format == "igc")
    r.expect_map(node, what, {"type", "file", "altitude", "resample", "origin", "max_gap"});
  else
    r.expect_map(node, what, {"type", "file", "resample", "origin", "max_gap"});
  if (!node["file"])
    r.fail(node, fmt::format("{} needs file: path/to/track.{}", what, format));
  s.file = r.text(node["file"], "file");
  const auto path = base / s.file;
  if (!std::filesystem::is_regular_file(path))
    r.fail(node["file"], fmt::format("track file '{}' does not exist", path.string()));
  if (format == "igc")
    s.altitude = r.choice(node, "altitude", s.altitude, {"gps", "pressure"});
  if (format != "csv") {
    s.columns = "geodetic";
  } else if (const auto c = node["columns"]; c && c.IsMap()) {
    // A column map: {t: time, x: X, y: Y, z: Z} (or lat, lon, alt), by name or number.
    r.expect_map(c, "columns", {"t", "x", "y", "z", "lat", "lon", "alt"});
    for (const auto &kv : c) {
      const std::string role = kv.first.Scalar();
      double number = 0;
      if (kv.second.IsScalar() && YAML::convert<double>::decode(kv.second, number))
        s.column_map[role] = fmt::format("#{}", r.integer(kv.second, role));
      else
        s.column_map[role] = r.text(kv.second, role);
      if (s.column_map[role] == "#0" || s.column_map[role][0] == '-')
        r.fail(kv.second, fmt::format("column numbers count from 1, got {}", kv.second.Scalar()));
    }
    const bool xyz = c["x"] && c["y"] && c["z"], geo = c["lat"] && c["lon"] && c["alt"];
    if (!c["t"] || xyz == geo || s.column_map.size() != 4)
      r.fail(c, "columns needs t and either x, y, z or lat, lon, alt, e.g. {t: time, x: X, y: Y, "
                "z: Z} (names in any case, or numbers from 1)");
    s.columns = "map";
  } else {
    s.columns = r.choice(node, "columns", s.columns, {"auto", "xyz", "geodetic"});
  }
  if (format == "csv") {
    s.time_unit = r.choice(node, "time_unit", s.time_unit, {"s", "ms", "iso8601"});
    s.time_unit_given = static_cast<bool>(node["time_unit"]);
  }
  s.resample = r.choice(node, "resample", s.resample, {"linear", "none"});
  if (const auto o = node["origin"]) {
    r.expect_map(o, "origin", {"lat", "lon", "alt"});
    std::array<double, 3> origin{r.bounded(o, "lat", 0, -90, 90), r.bounded(o, "lon", 0, -180, 180),
                                 r.number(o, "alt", 0)};
    s.origin = origin;
  }
  if (node["max_gap"])
    s.max_gap = r.bounded(node, "max_gap", 0, 0, kInf, sim::Quantity::time, true);
  return s;
}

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
  r.expect_map(
      node, "sensor",
      {"interval", "gaussian", "outliers", "dropout", "bias", "quantization", "radar", "latency"});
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
  return s;
}

// calibrate: false (off), true (on, the defaults) or {coverage, window,
// method, gamma} (on); absent: on where the predictor states no covariance.
predictor::CalibrationSpec read_calibration(const YamlReader &r, const YAML::Node &c) {
  predictor::CalibrationSpec spec;
  if (c.IsScalar()) {
    bool on = false;
    if (!YAML::convert<bool>::decode(c, on))
      r.fail(c, "calibrate is true, false or a map {coverage, window, method, gamma}");
    spec.mode =
        on ? predictor::CalibrationSpec::Mode::always : predictor::CalibrationSpec::Mode::never;
    return spec;
  }
  r.expect_map(c, "calibrate", {"coverage", "window", "method", "gamma"});
  spec.mode = predictor::CalibrationSpec::Mode::always;
  spec.coverage = r.bounded(c, "coverage", spec.coverage, 0, 1, true, true);
  spec.window = r.whole(c, "window", spec.window, 10, 1000000);
  spec.method = r.choice(c, "method", spec.method, {"aci", "agaci"});
  spec.gamma = r.bounded(c, "gamma", spec.gamma, 0, 1, true, true);
  return spec;
}

// tune: {params: [a, b], objective, train_seeds: "101-110" or [101, ...],
// algorithm, budget, bounds: {a: [lo, hi]}}.
predictor::TuneRequest read_tune_request(const YamlReader &r, const YAML::Node &t) {
  r.expect_map(t, "tune", {"params", "objective", "train_seeds", "algorithm", "budget", "bounds"});
  predictor::TuneRequest q;
  if (!t["params"] || !t["params"].IsSequence() || t["params"].size() == 0)
    r.fail(t, "tune needs params: a list of the parameters to tune, e.g. [process_noise]");
  for (const auto &p : t["params"])
    q.params.push_back(r.text(p, "tune params"));
  q.objective = r.text(t, "objective", q.objective);
  if (const auto s = t["train_seeds"]) {
    q.train_seeds.clear();
    if (s.IsSequence()) {
      for (const auto &x : s)
        q.train_seeds.push_back(static_cast<std::uint64_t>(r.integer(x, "a training seed")));
    } else {
      try {
        q.train_seeds = parse_seed_list(r.text(s, "train_seeds"));
      } catch (const std::invalid_argument &e) {
        r.fail(s, std::string("train_seeds: ") + e.what());
      }
    }
  }
  q.algorithm = r.choice(t, "algorithm", q.algorithm,
                         {"bobyqa", "neldermead", "sbplx", "cobyla", "direct", "crs"});
  q.budget = r.whole(t, "budget", q.budget, 1, 100000);
  if (const auto b = t["bounds"]) {
    if (!b.IsMap())
      r.fail(b, "tune bounds is a map {name: [lo, hi]}");
    for (const auto &kv : b) {
      if (!kv.second.IsSequence() || kv.second.size() != 2)
        r.fail(kv.second, "a tune bound is [lo, hi]");
      q.bounds[kv.first.Scalar()] = {r.number(kv.second[0], "a lower bound"),
                                     r.number(kv.second[1], "an upper bound")};
    }
  }
  return q;
}

} // namespace

predictor::PredictorSpec detail::read_predictor(const YamlReader &r, const YAML::Node &item,
                                                int axes, const std::filesystem::path &base) {
  if (!item.IsMap() || !item["type"])
    r.fail(item, "each predictor is a map with a 'type', e.g. {type: cv-kalman}");
  predictor::PredictorSpec spec;
  spec.type = r.text(item["type"], "type");
  if (!predictor::predictor_types().count(spec.type)) {
    std::string list;
    for (const auto &t : predictor::predictor_types())
      list += (list.empty() ? "" : ", ") + t;
    r.fail(item["type"],
           fmt::format("unknown predictor type '{}'{}; known: {}", spec.type,
                       predictor::did_you_mean(spec.type, predictor::predictor_types()), list));
  }
  spec.label = r.text(item, "label", "");
  if (const auto c = item["calibrate"])
    spec.calibrate = read_calibration(r, c);
  if (const auto t = item["tune"])
    spec.tune = read_tune_request(r, t);
  std::vector<std::pair<std::string, YAML::Node>> entries;
  for (const auto &kv : item) {
    const std::string key = kv.first.Scalar();
    if (key == "parameters" && kv.second.IsMap()) {
      for (const auto &inner : kv.second)
        entries.emplace_back("parameters." + inner.first.Scalar(), inner.second);
    } else if (key != "type" && key != "label" && key != "calibrate" && key != "tune") {
      entries.emplace_back(key, kv.second);
    }
  }
  for (const auto &[key, v] : entries) {
    if (v.IsSequence() && v.size() > 0 && v[0].IsMap()) { // member predictors (a mixture's)
      predictor::ParameterList members;
      for (const auto &x : v)
        try {
          members.push_back(predictor::as_member(read_predictor(r, x, axes, base)));
        } catch (const predictor::ParameterError &e) { // calibrate or tune on a member
          r.fail(x, e.what());
        }
      spec.parameters.set(key, members);
      continue;
    }
    if (v.IsSequence()) {
      double d = 0;
      if (v.size() > 0 && !YAML::convert<double>::decode(v[0], d)) { // a list of words
        std::vector<std::string> words;
        for (const auto &x : v)
          words.push_back(r.text(x, key));
        spec.parameters.set(key, words);
        continue;
      }
      std::vector<double> list;
      for (const auto &x : v)
        list.push_back(r.number(x, key));
      spec.parameters.set(key, list);
    } else if (v.IsScalar()) {
      double d = 0;
      bool b = false;
      if (YAML::convert<double>::decode(v, d))
        spec.parameters.set(key, r.number(v, key));
      else if (YAML::convert<bool>::decode(v, b))
        spec.parameters.set(key, b);
      else
        spec.parameters.set(key, v.Scalar());
    } else {
      r.fail(v, fmt::format("predictor parameter '{}' must be a number, boolean, string or list",
                            key));
    }
  }
  if (spec.type == "external" && !spec.parameters.has("directory"))
    spec.parameters.set("directory",
                        std::filesystem::absolute(base.empty() ? std::filesystem::path(".") : base)
                            .lexically_normal()
                            .string());
  try {
    predictor::make_predictor(spec, axes); // checks names, types and ranges now
  } catch (const predictor::ParameterError &e) {
    for (const auto &kv : item) // point at the parameter's name
      if (kv.first.Scalar() == e.key())
        r.fail(kv.first, e.what());
    r.fail(item, e.what());
  } catch (const std::invalid_argument &e) {
    r.fail(item, e.what());
  }
  return spec;
}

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
  return lorenz && lorenz->observe != "xyz" ? 1 : 3;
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

static detail::ExpectationTargets expectation_targets(const Scenario &s) {
  detail::ExpectationTargets t;
  t.predictors = s.predictors;
  t.axes = {"x", "y", "z"};
  if (const auto *l = std::get_if<LorenzSource>(&s.source); l && l->observe != "xyz")
    t.axes = {l->observe};
  if (s.metrics.horizons_s.empty()) // else known only once the interval is
    t.horizons = s.metrics.horizons;
  return t;
}

predictor::PredictorSpec parse_predictor_spec(const std::string &text, const std::string &what,
                                              int axes) {
  const YamlReader r(what);
  const YAML::Node node = r.load(text);
  if (node && node.IsScalar()) { // a bare type name
    YAML::Node map;
    map["type"] = node.Scalar();
    return detail::read_predictor(r, map, axes, ".");
  }
  return detail::read_predictor(r, node, axes, ".");
}

Scenario parse_scenario(const std::string &text, const std::string &file,
                        const std::filesystem::path &base_directory) {
  const YamlReader r(file);
  const YAML::Node root = r.load(text);
  if (!root || root.IsNull())
    throw ScenarioError(fmt::format("{}: the scenario is empty", file));
  r.expect_map(root, "the scenario",
               {"name", "description", "seed", "plugins", "source", "sampling", "sensor",
                "predictors", "metrics", "outputs", "expect", "allow_unscored"});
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
  const auto source = root["source"];
  if (!source)
    r.fail(root, "the scenario needs a source (type: uav3dof, waypoints, lorenz, csv, igc, gpx or "
                 "kinematic)");
  if (!source.IsMap() || !source["type"])
    r.fail(source, "source needs a type: uav3dof, waypoints, lorenz, csv, igc, gpx or kinematic");
  const std::string type = r.choice(
      source, "type", "", {"uav3dof", "waypoints", "lorenz", "csv", "igc", "gpx", "kinematic"});
  if (type == "uav3dof" || type == "waypoints")
    s.source = read_uav(r, source, type == "waypoints");
  else if (type == "lorenz")
    s.source = read_lorenz(r, source);
  else if (type == "kinematic")
    s.source = read_kinematic(r, source);
  else
    s.source = read_csv(r, source, base_directory, type);
  s.sampling = read_sampling(r, root["sampling"]);
  s.sensor = read_sensor(r, root["sensor"]);
  if (const auto list = root["predictors"]) {
    r.expect_sequence(list, "predictors");
    for (const auto &item : list)
      s.predictors.push_back(detail::read_predictor(r, item, scenario_axes(s), base_directory));
  } else {
    // The honest yardsticks every run compares against.
    s.predictors = {{"persistence", "", {}}, {"cv-kalman", "", {}}, {"ca-kalman", "", {}}};
  }
  if (s.predictors.empty())
    r.fail(root["predictors"], "predictors is empty: list at least one, e.g. {type: cv-kalman}");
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
