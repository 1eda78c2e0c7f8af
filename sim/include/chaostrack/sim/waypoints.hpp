#pragma once
// Waypoint routes flown through the UAV 3-DOF model (Eq. 38) by a guidance
// law within load limits, as MATLAB's waypointTrajectory offers kinematically.
//
// Lateral: the circular arc tangent to the velocity through the waypoint,
// psi_c' = 2 v cos(theta) sin(eta) / d (eta: bearing minus heading, d:
// horizontal distance; the L1 law of Park, Deyst and How 2004 with L1 = d).
// Its radius d / (2 |sin eta|) must not be below the tightest turn at the
// bank limit, R = v^2 cos(theta) / (g tan(max_bank)): a waypoint inside that
// circle is flown away from, wings level, until the arc fits; one behind
// (|eta| > 90 deg) is turned toward at the bank limit.
// Vertical: theta_c = atan(dz / s) over the arc's length s, within
// +-max_gamma, by the schedule's flight-path loop (GuidanceLaw).
// Speed: the waypoint's speed, or the speed that arrives at its time, within
// [min_speed, max_speed]; with neither, the speed is held.
// Bank and normal load follow from the wanted turn and climb rates
// (T sin(phi) = psi' v cos(theta) / g, T cos(phi) = cos(theta) + v theta' / g),
// phi within +-max_bank, T and F within the GuidanceLaw's limits.
//
// A waypoint is reached at the first sample whose chord from the sample
// before comes within capture_radius of it. It is missed (and reported) when
// it is abeam or behind within capture_radius horizontally but not in 3-D
// (the climb or descent to it was steeper than max_gamma allows), or when
// its leg is not flown within kMaxGoalDuration.
#include "chaostrack/sim/models.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace chaostrack::sim {

struct GuidanceLaw;

struct Waypoint {
  Eigen::Vector3d position{0.0, 0.0, 0.0}; // x east, y north, z up (m)
  std::optional<double> speed;             // m/s: the leg to it flies at this speed
  std::optional<double> time;              // s from the flight's start: arrive then
  bool operator==(const Waypoint &o) const {
    return position == o.position && speed == o.speed && time == o.time;
  }
};

struct WaypointRoute {
  std::vector<Waypoint> points;
  double max_bank = 0.7853981633974483;        // rad (45 deg)
  double max_flight_path = 0.2617993877991494; // rad (15 deg), |theta_c|
  double min_speed = 15.0, max_speed = 60.0;   // m/s, for legs to a time
  double capture_radius = 10.0;                // m
  double time_tolerance = 1.0;                 // s: an arrival further off is reported
  // Throws std::invalid_argument naming the offending value (and waypoint, 1-based).
  void validate() const;
};

// How each waypoint was flown.
struct WaypointPass {
  std::size_t maneuver = 0; // 1-based segment of the schedule
  std::size_t number = 0;   // 1-based within its route
  Eigen::Vector3d position{0.0, 0.0, 0.0};
  bool reached = false;
  double t = 0.0;                   // the sample at which its leg ended, s
  double distance = 0.0;            // closest approach over the leg's sample chords, m
  std::optional<double> time_error; // arrival minus its time, s (timed waypoints)
};

// One line: "waypoint 2 of maneuver 1 at (500, 0, 1000) m: reached at t = 20.4 s,
// closest 1.2 m".
std::string describe(const WaypointPass &pass);

// The state of one route in flight; ScheduleCursor drives it.
class RouteFollower {
public:
  void start(const WaypointRoute &route, std::size_t maneuver, double t,
             const Eigen::Ref<const Eigen::VectorXd> &x);
  // Checks sample (t, x); returns true when the last leg has ended.
  bool advance(double t, const Eigen::Ref<const Eigen::VectorXd> &x);
  // Ends the route early (its duration is up): the waypoints left are reported.
  void abandon(double t, const std::string &why);
  UavControl control(const GuidanceLaw &law, double t, const Eigen::Ref<const Eigen::VectorXd> &x,
                     double gravity) const;
  std::size_t leg() const { return leg_; } // 0-based waypoint being flown to
  const std::vector<WaypointPass> &passes() const { return passes_; }
  const std::vector<std::string> &warnings() const { return warnings_; }

private:
  void end_leg(double t, bool reached, const Eigen::Vector3d &p);
  std::string label(std::size_t leg) const;
  const WaypointRoute *route_ = nullptr;
  std::size_t maneuver_ = 0, leg_ = 0;
  double leg_start_t_ = 0.0, closest_ = 0.0;
  Eigen::Vector3d leg_start_{0.0, 0.0, 0.0}, previous_{0.0, 0.0, 0.0};
  std::vector<WaypointPass> passes_;
  std::vector<std::string> warnings_;
};

} // namespace chaostrack::sim
