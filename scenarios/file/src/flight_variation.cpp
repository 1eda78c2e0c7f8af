#include "chaostrack/scenarios/file/flight_variation.hpp"

#include "chaostrack/scenarios/file/yaml_reader.hpp"
#include "chaostrack/sim/clutter.hpp"
#include "chaostrack/sim/sensor.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <random>

namespace chaostrack::scenarios {
namespace {

double within(std::mt19937_64 &rng, double spread) {
  return spread * (2 * sim::unit_uniform(rng) - 1);
}

bool has_random(const UavSource &u) {
  for (const auto &s : u.maneuvers)
    if (s.kind == "random")
      return true;
  return false;
}
bool has_waypoints(const UavSource &u) {
  for (const auto &s : u.maneuvers)
    if (s.kind == "waypoints")
      return true;
  return false;
}

} // namespace

FlightVariation read_variation(const detail::YamlReader &r, const YAML::Node &node) {
  FlightVariation v;
  if (!node)
    return v;
  r.expect_map(node, "variation", {"position", "heading", "waypoints", "lorenz", "track_start"});
  v.position = r.bounded(node, "position", v.position, 0, sim::kMaxLength, sim::Quantity::length);
  v.heading = r.bounded(node, "heading", v.heading, 0, 180, sim::Quantity::angle);
  v.waypoints =
      r.bounded(node, "waypoints", v.waypoints, 0, sim::kMaxLength, sim::Quantity::length);
  v.lorenz = r.bounded(node, "lorenz", v.lorenz, 0, 1e6);
  v.track_start = r.bounded(node, "track_start", v.track_start, 0, 1, false, true);
  return v;
}

std::vector<std::string> what_varies(const Scenario &s, const FlightVariation &v) {
  std::vector<std::string> out;
  if (const auto *u = std::get_if<UavSource>(&s.source)) {
    if (has_random(*u))
      out.push_back("random maneuvers redrawn");
    if (v.position > 0)
      out.push_back(fmt::format("the initial position within +-{:g} m", v.position));
    if (v.heading > 0)
      out.push_back(fmt::format("the initial heading within +-{:g} deg", v.heading));
    if (v.waypoints > 0 && has_waypoints(*u))
      out.push_back(fmt::format("each waypoint within {:g} m", v.waypoints));
  } else if (std::holds_alternative<LorenzSource>(s.source)) {
    if (v.lorenz > 0)
      out.push_back(fmt::format("the initial state within +-{:g} per coordinate", v.lorenz));
  } else if (std::holds_alternative<CsvSource>(s.source)) {
    if (v.track_start > 0)
      out.push_back(fmt::format("the recording cut at a seeded start in its first {:g} %",
                                100 * v.track_start));
  } else if (std::holds_alternative<KinematicSource>(s.source)) {
    out.push_back("the kinematic truth redrawn");
  }
  return out;
}

std::string varied_in_words(const Scenario &s, const FlightVariation &v, bool vary) {
  const auto *k = std::get_if<KinematicSource>(&s.source);
  if (!vary && k) // a run's --seed draws its kinematic truth too
    return "over flights and noise (the kinematic truth drawn from each seed)";
  if (!vary)
    return "over noise on one flight";
  const auto items = what_varies(s, v);
  return items.empty() ? "over noise on one flight"
                       : fmt::format("over flights and noise ({})", fmt::join(items, ", "));
}

Scenario vary_flight(const Scenario &scenario, const FlightVariation &v, std::uint64_t seed) {
  Scenario s = scenario;
  std::mt19937_64 rng(sim::derive_seed(seed, sim::kFlightStream));
  if (auto *u = std::get_if<UavSource>(&s.source)) {
    u->initial[0] += within(rng, v.position);
    u->initial[1] += within(rng, v.position);
    u->initial[2] += within(rng, v.position);
    u->initial[5] += within(rng, v.heading);
    for (auto &segment : u->maneuvers) {
      if (segment.kind == "random") // below 2^53, as a scenario's seeds
        segment.values["seed"] = static_cast<double>(rng() >> 11);
      if (segment.kind == "waypoints")
        for (auto &p : segment.points) {
          // Uniform in the ball: a direction (three normals by Box-Muller)
          // and a radius r^(1/3).
          double g[3];
          for (double &x : g)
            x = std::sqrt(-2 * std::log(1 - sim::unit_uniform(rng))) *
                std::cos(2 * M_PI * sim::unit_uniform(rng));
          const double norm = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
          const double radius = v.waypoints * std::cbrt(sim::unit_uniform(rng));
          const char *keys[3] = {"x", "y", "z"};
          for (int a = 0; a < 3; ++a)
            if (norm > 0)
              p[keys[a]] += radius * g[a] / norm;
        }
    }
  } else if (auto *l = std::get_if<LorenzSource>(&s.source)) {
    for (double &x : l->initial)
      x += within(rng, v.lorenz);
  } else if (auto *c = std::get_if<CsvSource>(&s.source)) {
    c->start_share = v.track_start * sim::unit_uniform(rng);
  } else if (auto *k = std::get_if<KinematicSource>(&s.source)) {
    k->seed = sim::derive_seed(seed, sim::kTruthStream);
  }
  return s;
}

} // namespace chaostrack::scenarios
