#include "chaostrack/sim/schedule_spec.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <utility>

namespace chaostrack::sim {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

std::string trim(const std::string &s) {
  const auto b = s.find_first_not_of(" \t\n\r");
  if (b == std::string::npos)
    return {};
  return s.substr(b, s.find_last_not_of(" \t\n\r") - b + 1);
}

std::vector<std::string> split(const std::string &s, char sep) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= s.size(); ++i)
    if (i == s.size() || s[i] == sep) {
      parts.push_back(trim(s.substr(start, i - start)));
      start = i + 1;
    }
  return parts;
}

[[noreturn]] void fail(std::size_t index, const std::string &text, const std::string &what) {
  throw std::invalid_argument(fmt::format("schedule segment {} '{}': {}", index, text, what));
}

double number(const std::string &token, const std::string &what, std::size_t index,
              const std::string &text) {
  errno = 0;
  char *end = nullptr;
  const double v = std::strtod(token.c_str(), &end);
  if (token.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
    fail(index, text, fmt::format("{} '{}' is not a finite number", what, token));
  return v;
}

std::string list(const std::set<std::string> &keys) {
  std::string out;
  for (const auto &k : keys)
    out += (out.empty() ? "" : ", ") + k;
  return out.empty() ? "none" : out;
}

// Throws a plain message; build_schedule adds the segment.
double get(const ScriptSegment &s, const std::string &key) {
  const auto it = s.values.find(key);
  if (it == s.values.end())
    throw std::invalid_argument(fmt::format("{} needs {}", s.kind, key));
  return it->second;
}

double get(const ScriptSegment &s, const std::string &key, double fallback) {
  const auto it = s.values.find(key);
  return it == s.values.end() ? fallback : it->second;
}

WaypointRoute route(const ScriptSegment &s) {
  WaypointRoute r;
  r.max_bank = get(s, "max_bank", r.max_bank / kDegToRad) * kDegToRad;
  r.max_flight_path = get(s, "max_gamma", r.max_flight_path / kDegToRad) * kDegToRad;
  r.min_speed = get(s, "min_speed", r.min_speed);
  r.max_speed = get(s, "max_speed", r.max_speed);
  r.capture_radius = get(s, "capture_radius", r.capture_radius);
  r.time_tolerance = get(s, "time_tolerance", r.time_tolerance);
  if (s.points.empty())
    throw std::invalid_argument("waypoints needs points, e.g. points: [{x: 500, y: 0, z: 1000}]");
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const auto &p = s.points[i];
    for (const auto &[key, value] : p) {
      if (!waypoint_keys().count(key))
        throw std::invalid_argument(fmt::format("waypoint {}: unknown key '{}' (allowed: {})",
                                                i + 1, key, list(waypoint_keys())));
      if (!std::isfinite(value))
        throw std::invalid_argument(
            fmt::format("waypoint {}: {} must be finite, got {}", i + 1, key, value));
    }
    Waypoint w;
    for (int a = 0; a < 3; ++a) {
      const std::string axis(1, "xyz"[a]);
      if (!p.count(axis))
        throw std::invalid_argument(fmt::format("waypoint {} needs {} (m)", i + 1, axis));
      w.position[a] = p.at(axis);
    }
    if (p.count("v"))
      w.speed = p.at("v");
    if (p.count("t"))
      w.time = p.at("t");
    r.points.push_back(w);
  }
  return r;
}

void append(ControlSchedule &schedule, const ScriptSegment &s) {
  const auto &keys = script_keys();
  const auto kind = keys.find(s.kind);
  if (kind == keys.end()) {
    std::string kinds;
    for (const auto &[k, v] : keys)
      kinds += (kinds.empty() ? "" : ", ") + k;
    throw std::invalid_argument(fmt::format("unknown maneuver '{}' (expected {})", s.kind, kinds));
  }
  if (!s.points.empty() && s.kind != "waypoints")
    throw std::invalid_argument(fmt::format("{} takes no points (only waypoints does)", s.kind));
  for (const auto &[key, value] : s.values) {
    if (!kind->second.count(key))
      throw std::invalid_argument(
          fmt::format("unknown key '{}' for {} (allowed: {})", key, s.kind, list(kind->second)));
    if (!std::isfinite(value))
      throw std::invalid_argument(fmt::format("{} must be finite, got {}", key, value));
  }
  // At most one goal; a goal makes the duration optional (0: until the goal).
  std::optional<ManeuverGoal> goal;
  for (const auto &[key, kind] :
       {std::pair{"heading_change", ManeuverGoal::heading_change},
        std::pair{"heading", ManeuverGoal::heading}, std::pair{"altitude", ManeuverGoal::altitude}})
    if (s.values.count(key)) {
      if (goal)
        throw std::invalid_argument("give one goal: heading_change, heading or altitude");
      const double v = s.values.at(key);
      goal = ManeuverGoal{kind, kind == ManeuverGoal::altitude ? v : v * kDegToRad};
    }
  const bool speed_goal = !goal && s.duration == 0.0 && s.values.count("v") &&
                          (s.kind == "speed" || s.kind == "maneuver");
  if (speed_goal)
    goal = ManeuverGoal{ManeuverGoal::speed, s.values.at("v")};
  if (s.kind == "waypoints") {
    if (!std::isfinite(s.duration) || s.duration < 0.0)
      throw std::invalid_argument(fmt::format("duration must be positive, got {} s", s.duration));
    schedule.append({s.duration, route(s)});
    return;
  }
  if (!std::isfinite(s.duration) || s.duration < 0.0 || (s.duration == 0.0 && !goal))
    throw std::invalid_argument(
        s.duration == 0.0 ? fmt::format("{} needs a duration (s){}", s.kind,
                                        s.kind == "turn" ? " or a heading_change or heading"
                                        : s.kind == "climb" || s.kind == "dive" ? " or an altitude"
                                        : s.kind == "speed" || s.kind == "maneuver" ? " or a goal"
                                                                                    : "")
                          : fmt::format("duration must be positive, got {} s", s.duration));
  const double d = s.duration;
  if (s.kind == "level") {
    schedule.append({d, level_flight()});
  } else if (s.kind == "turn") {
    schedule.append({d, level_turn(get(s, "bank")), goal});
  } else if (s.kind == "climb" || s.kind == "dive") {
    const double gamma = std::abs(get(s, "gamma"));
    schedule.append({d, climb(s.kind == "climb" ? gamma : -gamma), goal});
  } else if (s.kind == "speed") {
    schedule.append({d, speed_change(get(s, "v")), goal});
  } else if (s.kind == "maneuver") {
    GuidedManeuver m;
    m.bank = get(s, "bank", 0.0) * kDegToRad;
    if (s.values.count("gamma"))
      m.flight_path_angle = get(s, "gamma") * kDegToRad;
    if (s.values.count("v"))
      m.speed = get(s, "v");
    schedule.append({d, m, goal});
  } else if (s.kind == "raw") {
    schedule.append({d, RawControls{{get(s, "F"), get(s, "T"), get(s, "phi", 0.0) * kDegToRad}}});
  } else { // random
    RandomManeuverOptions o;
    o.duration = d;
    const double seed = get(s, "seed", 1.0);
    if (seed < 0 || seed != std::floor(seed) || seed > 9.0e15)
      throw std::invalid_argument(fmt::format("seed must be a non-negative integer, got {}", seed));
    o.seed = static_cast<std::uint64_t>(seed);
    o.max_bank_deg = get(s, "max_bank", o.max_bank_deg);
    o.max_flight_path_deg = get(s, "max_gamma", o.max_flight_path_deg);
    o.min_speed = get(s, "min_speed", o.min_speed);
    o.max_speed = get(s, "max_speed", o.max_speed);
    schedule.append(random_maneuvers(o));
  }
}

} // namespace

std::optional<Quantity> script_key_quantity(const std::string &key) {
  static const std::map<std::string, Quantity> quantities = {{"bank", Quantity::angle},
                                                             {"gamma", Quantity::angle},
                                                             {"phi", Quantity::angle},
                                                             {"heading", Quantity::angle},
                                                             {"heading_change", Quantity::angle},
                                                             {"max_bank", Quantity::angle},
                                                             {"max_gamma", Quantity::angle},
                                                             {"altitude", Quantity::length},
                                                             {"capture_radius", Quantity::length},
                                                             {"x", Quantity::length},
                                                             {"y", Quantity::length},
                                                             {"z", Quantity::length},
                                                             {"t", Quantity::time},
                                                             {"time_tolerance", Quantity::time},
                                                             {"v", Quantity::speed},
                                                             {"min_speed", Quantity::speed},
                                                             {"max_speed", Quantity::speed}};
  const auto it = quantities.find(key);
  return it == quantities.end() ? std::nullopt : std::optional<Quantity>(it->second);
}

const std::map<std::string, std::set<std::string>> &script_keys() {
  static const std::map<std::string, std::set<std::string>> keys = {
      {"level", {}},
      {"turn", {"bank", "heading_change", "heading"}},
      {"climb", {"gamma", "altitude"}},
      {"dive", {"gamma", "altitude"}},
      {"speed", {"v"}},
      {"maneuver", {"bank", "gamma", "v", "heading_change", "heading", "altitude"}},
      {"raw", {"F", "T", "phi"}},
      {"random", {"seed", "max_bank", "max_gamma", "min_speed", "max_speed"}},
      {"waypoints",
       {"max_bank", "max_gamma", "min_speed", "max_speed", "capture_radius", "time_tolerance"}}};
  return keys;
}

const std::set<std::string> &waypoint_keys() {
  static const std::set<std::string> keys = {"x", "y", "z", "v", "t"};
  return keys;
}

ControlSchedule build_schedule(const std::vector<ScriptSegment> &script,
                               const GuidanceLaw &guidance) {
  if (script.empty())
    throw std::invalid_argument("the maneuver script is empty: give at least one segment");
  ControlSchedule schedule({}, guidance);
  for (std::size_t i = 0; i < script.size(); ++i) {
    try {
      append(schedule, script[i]);
    } catch (const std::invalid_argument &e) {
      const std::string what = e.what();
      // Strip the schedule's own segment prefix: the index here is the script's.
      const auto colon =
          what.rfind("maneuver segment", 0) == 0 ? what.find(": ") : std::string::npos;
      throw std::invalid_argument(
          fmt::format("maneuver {} ({}): {}", i + 1, script[i].kind,
                      colon == std::string::npos ? what : what.substr(colon + 2)));
    }
  }
  return schedule;
}

std::vector<ScriptSegment> parse_script(const std::string &text) {
  std::vector<ScriptSegment> script;
  std::size_t index = 0;
  for (const auto &segment : split(text, ';')) {
    if (segment.empty())
      continue;
    ++index;
    const auto fields = split(segment, ',');
    const auto head = split(fields[0], ':');
    if (head.size() > 2 || head[0].empty())
      fail(index, segment,
           "expected kind:duration or, with a goal, kind alone, e.g. turn:20,bank=30 or "
           "turn,bank=30,heading_change=360");
    ScriptSegment s;
    s.kind = head[0];
    if (head.size() == 2)
      s.duration = number(head[1], "duration", index, segment);
    for (std::size_t i = 1; i < fields.size(); ++i) {
      const auto eq = fields[i].find('=');
      const std::string key = trim(fields[i].substr(0, eq));
      const std::string value = eq == std::string::npos ? "" : trim(fields[i].substr(eq + 1));
      if (eq == std::string::npos || key.empty())
        fail(index, segment, fmt::format("expected key=value, got '{}'", fields[i]));
      if (key == "to") { // a waypoint: x/y/z, then optionally /v=... or /t=...
        const auto parts = split(value, '/');
        if (parts.size() < 3 || parts.size() > 4)
          fail(index, segment,
               fmt::format("expected to=x/y/z or to=x/y/z/v=speed or to=x/y/z/t=time, got "
                           "'{}'",
                           fields[i]));
        std::map<std::string, double> point;
        for (int a = 0; a < 3; ++a)
          point[std::string(1, "xyz"[a])] = number(parts[a], "waypoint coordinate", index, segment);
        if (parts.size() == 4) {
          const auto kv = split(parts[3], '=');
          if (kv.size() != 2 || (kv[0] != "v" && kv[0] != "t"))
            fail(index, segment, fmt::format("expected v=speed or t=time, got '{}'", parts[3]));
          point[kv[0]] = number(kv[1], kv[0], index, segment);
        }
        s.points.push_back(std::move(point));
        continue;
      }
      if (value.find('=') != std::string::npos)
        fail(index, segment, fmt::format("expected key=value, got '{}'", fields[i]));
      if (!s.values.emplace(key, number(value, key, index, segment)).second)
        fail(index, segment, fmt::format("key '{}' given twice", key));
    }
    // Check kind and keys now, so the message can quote the text.
    try {
      build_schedule({s});
    } catch (const std::invalid_argument &e) {
      const std::string what = e.what();
      fail(index, segment, what.substr(what.find("): ") + 3));
    }
    script.push_back(std::move(s));
  }
  if (script.empty())
    throw std::invalid_argument("schedule is empty: give at least one segment, e.g. level:60");
  return script;
}

std::string format_script(const std::vector<ScriptSegment> &script) {
  std::string out;
  for (const auto &s : script) {
    out += (out.empty() ? "" : "; ") +
           (s.duration > 0 ? fmt::format("{}:{}", s.kind, s.duration) : s.kind);
    for (const auto &[k, v] : s.values)
      out += fmt::format(",{}={}", k, v);
    for (const auto &p : s.points) {
      out += fmt::format(",to={}/{}/{}", p.at("x"), p.at("y"), p.at("z"));
      for (const char *k : {"v", "t"})
        if (p.count(k))
          out += fmt::format("/{}={}", k, p.at(k));
    }
  }
  return out;
}

} // namespace chaostrack::sim
