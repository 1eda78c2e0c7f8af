#pragma once
// The scenario file room: flights that vary per run. `vary: all` in a
// comparison, a sweep or `tune` redraws the truth from each run's seed,
// within stated spreads, for every source kind that can vary, so that the
// runs are replications over flights as well as noise. Without it a
// scenario's flight is the same in every run.
#include "chaostrack/scenarios/file/scenario.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace YAML {
class Node;
}

namespace chaostrack::scenarios {
namespace detail {
class YamlReader;
}

// The spreads a varied flight is drawn within; each uniform, from the run's seed.
struct FlightVariation {
  double position = 100;    // m: a UAV's initial x, y and z, each within +-position
  double heading = 10;      // deg: a UAV's initial heading psi within +-heading
  double waypoints = 50;    // m: each waypoint moved within a ball of this radius
  double lorenz = 1;        // a Lorenz initial state's coordinates, each within +-lorenz
  double track_start = 0.2; // a recording starts at a seeded point of its first share
  bool operator==(const FlightVariation &o) const {
    return position == o.position && heading == o.heading && waypoints == o.waypoints &&
           lorenz == o.lorenz && track_start == o.track_start;
  }
};

// A `variation:` map (position, heading, waypoints, lorenz, track_start),
// the defaults above for what it leaves out; ScenarioError at a bad value.
FlightVariation read_variation(const detail::YamlReader &reader, const YAML::Node &node);

// What `variation` varies in `scenario`'s flight, in words, one item each
// ("random maneuvers redrawn", "the initial position within +-100 m"); empty
// if nothing (the caller refuses such a `vary: all`).
std::vector<std::string> what_varies(const Scenario &scenario, const FlightVariation &variation);

// "over flights and noise (...)" or "over noise on one flight", for runs
// seeded one by one (sweeps, tune: each seed is the run's --seed, which
// also draws a kinematic truth afresh) with vary: all or not.
std::string varied_in_words(const Scenario &scenario, const FlightVariation &variation, bool vary);

// The scenario with its flight redrawn from `seed`: random maneuvers'
// seeds, the UAV's or Lorenz system's initial state, waypoints, a
// recording's start. The same seed gives the same flight, bit for bit.
Scenario vary_flight(const Scenario &scenario, const FlightVariation &variation,
                     std::uint64_t seed);

} // namespace chaostrack::scenarios
