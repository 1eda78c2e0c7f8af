#pragma once
// Control schedules: piecewise segments, each either raw controls held constant
// or a named maneuver whose guidance law computes the controls from the flight
// state. Controls are evaluated at each sample time and held until the next
// (zero-order hold), so a segment boundary takes effect at the first sample at
// or after it.
#include "chaostrack/sim/models.hpp"
#include "chaostrack/sim/waypoints.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace chaostrack::sim {

// Raw controls F, T, phi (phi in radians).
struct RawControls {
  UavControl control;
};

// A guided maneuver: bank at a fixed roll angle, steer the flight-path angle
// theta to a target and the speed v to a target. An absent target means hold:
// theta' = 0 (T cos(phi) = cos(theta)) or v' = 0 (F = sin(theta)).
struct GuidedManeuver {
  std::string name = "maneuver";
  double bank = 0.0;                       // phi, rad
  std::optional<double> flight_path_angle; // theta target, rad
  std::optional<double> speed;             // v target, m/s
};

// Named maneuvers, as presets of GuidedManeuver (angles in degrees).
GuidedManeuver level_flight();
GuidedManeuver level_turn(double bank_deg);
GuidedManeuver climb(double flight_path_angle_deg); // negative: dive
GuidedManeuver speed_change(double target_speed);

// A schedule flies at most one day in at most 100000 segments: longer ones are
// refused before any work (a typo of 1e9 s would otherwise exhaust memory).
inline constexpr double kMaxFlightDuration = 86400.0; // s
inline constexpr std::size_t kMaxSegments = 100000;

// What ends a guided segment besides its duration: the first sample at which
// the goal is crossed (the next segment's controls apply from that sample).
// heading_change: |psi - psi_start| turned in the bank's direction (rad, > 0);
// heading: psi reached modulo 2 pi, turning the bank's way; altitude: z
// reached (climbing if above the start, else descending; the flight-path
// target's sign must agree); speed: |v - target| <= speed_tolerance.
struct ManeuverGoal {
  enum Kind { heading_change, heading, altitude, speed } kind = heading_change;
  double value = 0.0;                            // rad, rad, m or m/s
  static constexpr double speed_tolerance = 0.1; // m/s
};

// A segment without a duration ends at its goal; one with both ends at the
// first of the two. A goal not reached within kMaxGoalDuration ends there.
inline constexpr double kMaxGoalDuration = 3600.0; // s

struct ManeuverSegment {
  ManeuverSegment() = default;
  ManeuverSegment(double d, std::variant<RawControls, GuidedManeuver, WaypointRoute> a,
                  std::optional<ManeuverGoal> g = std::nullopt)
      : duration(d), action(std::move(a)), goal(g) {}
  double duration = 0.0; // s, > 0; 0 with a goal or route: until the goal or last waypoint
  // A route ends at its last waypoint (waypoints.hpp); each leg at most kMaxGoalDuration.
  std::variant<RawControls, GuidedManeuver, WaypointRoute> action;
  std::optional<ManeuverGoal> goal; // guided segments only
};

// Gains and limits of the guidance law. First-order loops: theta' = k_theta
// (theta_c - theta), v' = k_v (v_c - v); with the controls held for a sample
// interval dt the discrete loops are stable for k dt < 2.
struct GuidanceLaw {
  double k_theta = 1.0;         // 1/s
  double k_speed = 0.5;         // 1/s
  double max_climb_rate = 0.35; // |theta'| limit, rad/s
  double F_min = -1.0, F_max = 2.0;
  double T_min = -2.0, T_max = 8.0;
  void validate() const;
  UavControl control(const GuidedManeuver &m, const Eigen::Ref<const Eigen::VectorXd> &x,
                     double gravity) const;
};

class ControlSchedule {
public:
  ControlSchedule() = default;
  explicit ControlSchedule(std::vector<ManeuverSegment> segments, GuidanceLaw law = {});

  void append(ManeuverSegment segment);
  void append(const ControlSchedule &other);
  const std::vector<ManeuverSegment> &segments() const { return segments_; }
  const GuidanceLaw &guidance() const { return law_; }
  // The sum of the durations; with goals, their flight time is known only
  // once flown (ScheduleCursor).
  double duration() const;
  bool has_goals() const { return goals_ > 0; } // goals or waypoint routes
  bool empty() const { return segments_.empty(); }
  // Index of the segment in force at time t (t >= 0; the last one at the end).
  std::size_t segment_at(double t) const;
  UavControl control_at(double t, const Eigen::Ref<const Eigen::VectorXd> &x, double gravity) const;

private:
  std::vector<ManeuverSegment> segments_;
  std::vector<double> ends_; // cumulative end times
  GuidanceLaw law_;
  std::size_t goals_ = 0;
};

// Flies a schedule sample by sample: a segment ends at its duration (at the
// exact sum of the durations, as ControlSchedule::segment_at) or at the first
// sample that crosses its goal, and the next starts there.
class ScheduleCursor {
public:
  explicit ScheduleCursor(const ControlSchedule &schedule);
  // The control at sample time t (non-decreasing over calls) from state x.
  // Throws std::invalid_argument where a goal cannot be flown from where its
  // segment starts (an altitude goal behind the flight-path angle's sign).
  UavControl control(double t, const Eigen::Ref<const Eigen::VectorXd> &x, double gravity);
  bool finished() const { return finished_; } // the last segment has ended
  // A note per goal not reached because its duration or kMaxGoalDuration
  // ended it first, and per waypoint missed or off its time.
  std::vector<std::string> warnings() const;
  // How each waypoint of the routes flown so far was flown.
  std::vector<WaypointPass> waypoint_passes() const;
  // A note if the flight ends at t while a segment still flies to its goal.
  std::optional<std::string> unfinished(double t) const;

private:
  bool time_up(double t) const;
  bool goal_reached(const Eigen::Ref<const Eigen::VectorXd> &x) const;
  void start(std::size_t index, double t, const Eigen::Ref<const Eigen::VectorXd> &x);
  void end_route();
  std::string describe(std::size_t index) const;
  const ControlSchedule &schedule_;
  std::size_t index_ = 0;
  double start_ = 0.0, target_ = 0.0; // goal target in the state's terms
  double direction_ = 1.0;            // +1 / -1: the goal is crossed increasing / decreasing
  bool started_ = false, finished_ = false;
  std::vector<std::string> warnings_;
  RouteFollower route_; // the route in force, if the segment is one
  bool in_route_ = false;
  std::vector<WaypointPass> passes_;
};

// The paper's "randomly generated maneuvering trajectory": a seeded sequence of
// guided maneuvers (level, turns, climbs and dives, speed changes, and their
// combinations) with random parameters and durations within the limits.
struct RandomManeuverOptions {
  double duration = 60.0;                       // total, s
  double min_segment = 3.0, max_segment = 10.0; // s
  double max_bank_deg = 60.0;
  double max_flight_path_deg = 20.0;
  double min_speed = 20.0, max_speed = 45.0; // m/s
  std::uint64_t seed = 1;
  void validate() const;
};
ControlSchedule random_maneuvers(const RandomManeuverOptions &options);

} // namespace chaostrack::sim
