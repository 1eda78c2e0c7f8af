#pragma once
// Maneuver scripts: the user-level description of a control schedule, shared
// by the command line and the YAML scenarios. A script is a list of segments
// `kind` + duration + numeric keys (angles in degrees, lengths in m, speeds
// in m/s):
//   level | turn (bank; goal heading_change or heading) |
//   climb, dive (gamma; goal altitude) | speed (v; without a duration, v is
//   the goal) | maneuver (any of bank, gamma, v; an absent target is held;
//   any one goal) | raw (F, T, phi) |
//   random (seed, max_bank, max_gamma, min_speed, max_speed) |
//   waypoints (max_bank, max_gamma, min_speed, max_speed, capture_radius,
//   time_tolerance; points: x, y, z and optionally v or t each)
// A segment with a goal may leave out its duration (0): it ends at the goal.
// Positive bank turns counterclockwise seen from above (psi grows, Eq. 38).
// Text form, for the command line:
//   "level:10; turn:20,bank=30; turn,bank=-30,heading_change=360; raw:5,F=0.1,T=1.2,phi=20"
//   "waypoints,max_bank=40,to=500/0/1000,to=500/500/1000/v=35,to=0/0/1000/t=90"
#include "chaostrack/sim/maneuver.hpp"
#include "chaostrack/sim/units.hpp"

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace chaostrack::sim {

struct ScriptSegment {
  std::string kind;
  double duration = 0.0; // s; 0: none given (a goal ends the segment)
  std::map<std::string, double> values;
  std::vector<std::map<std::string, double>> points; // waypoints: x, y, z, v, t
  bool operator==(const ScriptSegment &o) const {
    return kind == o.kind && duration == o.duration && values == o.values && points == o.points;
  }
};

// The kinds and, per kind, the keys it accepts.
const std::map<std::string, std::set<std::string>> &script_keys();
// The keys of a waypoint, and x, y, z the ones it needs.
const std::set<std::string> &waypoint_keys();
// The quantity of a key (its default unit: deg, m, m/s, s), if it has one.
std::optional<Quantity> script_key_quantity(const std::string &key);

// Builds the schedule; throws std::invalid_argument naming the segment (1-based).
ControlSchedule build_schedule(const std::vector<ScriptSegment> &script,
                               const GuidanceLaw &guidance = {});

// Parses the text form; throws std::invalid_argument naming segment and token.
std::vector<ScriptSegment> parse_script(const std::string &text);
std::string format_script(const std::vector<ScriptSegment> &script);

inline ControlSchedule parse_schedule(const std::string &text) {
  return build_schedule(parse_script(text));
}

} // namespace chaostrack::sim
