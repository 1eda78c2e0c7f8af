// The scenario file: its `source:`, what flies (a uav3dof flight by
// maneuvers or waypoints, Lorenz, a kinematic model) or the recorded track
// it reads (csv, igc, gpx), with their integrators.
#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/scenarios/file/yaml_reader.hpp"
#include "chaostrack/sim/maneuver.hpp"
#include "chaostrack/sim/models.hpp"
#include "chaostrack/sim/simulator.hpp"
#include "chaostrack/sim/units.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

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
                 {"type", "file", "columns", "time_unit", "resample", "origin", "max_gap",
                  "start_share", "observe"});
  else if (format == "igc")
    r.expect_map(node, what,
                 {"type", "file", "altitude", "resample", "origin", "max_gap", "start_share"});
  else
    r.expect_map(node, what, {"type", "file", "resample", "origin", "max_gap", "start_share"});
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
  if (format == "csv")
    s.observe = r.choice(node, "observe", s.observe, {"xyz", "x", "y", "z"});
  if (s.observe != "xyz" && s.columns == "geodetic")
    r.fail(node["observe"], "observe: a one-axis track is x, y or z, not geodetic");
  if (node["start_share"])
    s.start_share = r.bounded(node, "start_share", 0, 0, 1, false, true);
  return s;
}

} // namespace

Source detail::read_source(const YamlReader &r, const YAML::Node &root,
                           const std::filesystem::path &base_directory) {
  const auto source = root["source"];
  if (!source)
    r.fail(root, "the scenario needs a source (type: uav3dof, waypoints, lorenz, csv, igc, gpx or "
                 "kinematic)");
  if (!source.IsMap() || !source["type"])
    r.fail(source, "source needs a type: uav3dof, waypoints, lorenz, csv, igc, gpx or kinematic");
  const std::string type = r.choice(
      source, "type", "", {"uav3dof", "waypoints", "lorenz", "csv", "igc", "gpx", "kinematic"});
  if (type == "uav3dof" || type == "waypoints")
    return read_uav(r, source, type == "waypoints");
  if (type == "lorenz")
    return read_lorenz(r, source);
  if (type == "kinematic")
    return read_kinematic(r, source);
  return read_csv(r, source, base_directory, type);
}

} // namespace chaostrack::scenarios
