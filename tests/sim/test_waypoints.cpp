// Waypoint routes: the arc law, capture, misses and times, load limits.
#include "chaostrack/sim/maneuver.hpp"
#include "chaostrack/sim/schedule_spec.hpp"
#include "chaostrack/sim/simulator.hpp"
#include "chaostrack/sim/waypoints.hpp"

#include "test_helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

using namespace chaostrack::sim;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double g = Uav3Dof::kStandardGravity;

Eigen::VectorXd start_state(double v = 30.0, double psi = 0.0) {
  Eigen::VectorXd s(6);
  s << 0, 0, 1000, v, 0, psi;
  return s;
}

Waypoint at(double x, double y, double z) { return {{x, y, z}, std::nullopt, std::nullopt}; }

Trajectory fly(const WaypointRoute &route, double interval = 0.2,
               const Eigen::VectorXd &x0 = start_state()) {
  const ControlSchedule schedule({{0.0, route}});
  return simulate_uav(Uav3Dof(), x0, schedule, SampleGrid{0.0, interval, 100000}, {}, true);
}

// Closest approach of the sampled flight to p over its sample chords,
// computed here from the states alone.
double closest_approach(const Trajectory &t, const Eigen::Vector3d &p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 1; k < t.size(); ++k) {
    const Eigen::Vector3d a = t.position(k - 1), b = t.position(k);
    const double u =
        std::clamp((p - a).dot(b - a) / std::max((b - a).squaredNorm(), 1e-300), 0.0, 1.0);
    best = std::min(best, (a + u * (b - a) - p).norm());
  }
  return best;
}

std::string joined(const std::vector<std::string> &lines) {
  std::string out;
  for (const auto &l : lines)
    out += l + "\n";
  return out;
}

TEST(Waypoints, AWaypointAheadIsReachedAtTheSampleItsChordEntersTheCaptureRadius) {
  WaypointRoute route;
  route.points = {at(300, 0, 1000)};
  const auto t = fly(route);
  // Wings level at 30 m/s: x = 30 t; x >= 290 first at t = 9.8 s (x = 294),
  // the chord from x = 288 passes 6 m from the waypoint.
  ASSERT_EQ(t.waypoints.size(), 1u);
  EXPECT_TRUE(t.waypoints[0].reached);
  EXPECT_NEAR(t.waypoints[0].t, 9.8, 1e-12);
  EXPECT_NEAR(t.waypoints[0].distance, 6.0, 1e-6);
  EXPECT_NEAR(t.t.back(), 9.8, 1e-12); // the route ends the flight
  for (std::size_t k = 0; k < t.size(); ++k) {
    EXPECT_NEAR(t.controls(k, 2), 0.0, 1e-12); // phi
    EXPECT_NEAR(t.controls(k, 1), 1.0, 1e-12); // T: level
  }
  EXPECT_TRUE(t.warnings.empty()) << joined(t.warnings);
  // Samples 30 m apart straddle it: x = 300 is 5 m short of x = 305, beyond a
  // 4 m capture radius, but the chord to x = 330 passes through it.
  route.points = {at(305, 0, 1000)};
  route.capture_radius = 4.0;
  const auto coarse = fly(route, 1.0);
  ASSERT_TRUE(coarse.waypoints.at(0).reached) << joined(coarse.warnings);
  EXPECT_NEAR(coarse.waypoints[0].t, 11.0, 1e-12);
  EXPECT_NEAR(coarse.waypoints[0].distance, 0.0, 1e-9);
}

TEST(Waypoints, AWaypointAbeamIsFlownToOnTheTangentArc) {
  // Heading east at the origin; (200, 200) lies on the circle of radius 200
  // about (0, 200), tangent to the velocity: the law flies that circle.
  WaypointRoute route;
  route.points = {at(200, 200, 1000)};
  const auto t = fly(route, 0.1);
  ASSERT_TRUE(t.waypoints.at(0).reached);
  for (std::size_t k = 0; k < t.size(); ++k)
    EXPECT_NEAR((t.position(k).head<2>() - Eigen::Vector2d(0, 200)).norm(), 200.0, 1e-3) << k;
  // Level turn of radius 200 m at 30 m/s: tan(phi) = v^2 / (g R).
  EXPECT_NEAR(t.controls(0, 2), std::atan(900.0 / (g * 200.0)), 1e-9);
}

TEST(Waypoints, AWaypointInsideTheTightestTurnIsFlownAwayFromAndBackTo) {
  // 30 m to the left, inside the 91.8 m circle at 45 deg of bank: pure
  // pursuit would orbit it forever.
  WaypointRoute route;
  route.points = {at(0, 30, 1000)};
  const auto t = fly(route);
  ASSERT_TRUE(t.waypoints.at(0).reached) << joined(t.warnings);
  EXPECT_LE(closest_approach(t, {0, 30, 1000}), route.capture_radius);
  EXPECT_LT(t.t.back(), 60.0);
}

TEST(Waypoints, ARacetrackPassesWithinTheCaptureRadiusOfEachWaypointWithinTheLoadLimits) {
  WaypointRoute route;
  route.max_bank = 40 * kDeg;
  route.max_flight_path = 10 * kDeg;
  route.points = {at(800, 0, 1000), at(800, 300, 1000),         at(0, 300, 1040),
                  at(0, 0, 1040),   {{800, 0, 1000}, 40.0, {}}, at(800, 300, 1000)};
  const auto t = fly(route);
  ASSERT_EQ(t.waypoints.size(), route.points.size());
  const GuidanceLaw law;
  for (std::size_t i = 0; i < route.points.size(); ++i) {
    EXPECT_TRUE(t.waypoints[i].reached) << i;
    EXPECT_LE(closest_approach(t, route.points[i].position), route.capture_radius) << i;
  }
  for (std::size_t k = 0; k < t.size(); ++k) {
    EXPECT_LE(std::abs(t.controls(k, 2)), route.max_bank + 1e-12) << k;
    EXPECT_GE(t.controls(k, 1), law.T_min);
    EXPECT_LE(t.controls(k, 1), law.T_max);
    EXPECT_GE(t.controls(k, 0), law.F_min);
    EXPECT_LE(t.controls(k, 0), law.F_max);
    // The flight-path loop is first order with k dt = 0.2: no overshoot.
    EXPECT_LE(std::abs(t.states(k, 4)), route.max_flight_path + 1e-9) << k;
  }
  // The fifth waypoint's speed: reached with the speed loop's 2 s lag.
  const auto k5 = static_cast<std::size_t>(std::lround(t.waypoints[4].t / 0.2));
  EXPECT_NEAR(t.states(k5, 3), 40.0, 0.5);
  EXPECT_TRUE(t.warnings.empty()) << joined(t.warnings);
}

TEST(Waypoints, ATimedWaypointIsReachedAtItsTime) {
  WaypointRoute route;
  route.points = {{{600, 0, 1000}, std::nullopt, 25.0}}; // 590 m to capture in 25 s: 23.6 m/s
  const auto t = fly(route);
  ASSERT_TRUE(t.waypoints.at(0).reached);
  ASSERT_TRUE(t.waypoints[0].time_error);
  EXPECT_LE(std::abs(*t.waypoints[0].time_error), route.time_tolerance);
  // The value, not only the tolerance: captured within one 0.2 s sample of
  // 25 s, and the error is the arrival minus the time asked.
  EXPECT_NEAR(t.waypoints[0].t, 25.0, 0.2);
  EXPECT_DOUBLE_EQ(*t.waypoints[0].time_error, t.waypoints[0].t - 25.0);
  EXPECT_TRUE(t.warnings.empty()) << joined(t.warnings);
}

TEST(Waypoints, ATimeTheSpeedLimitsCannotMeetIsReported) {
  WaypointRoute route;
  route.max_speed = 40.0;
  route.points = {{{1000, 0, 1000}, std::nullopt, 10.0}}; // needs 99 m/s
  const auto t = fly(route);
  ASSERT_TRUE(t.waypoints.at(0).reached);
  EXPECT_GT(*t.waypoints[0].time_error, 10.0);
  ASSERT_EQ(t.warnings.size(), 1u);
  EXPECT_NE(t.warnings[0].find("after its time 10 s"), std::string::npos) << t.warnings[0];
  EXPECT_NE(t.warnings[0].find("[15, 40] m/s"), std::string::npos) << t.warnings[0];
}

TEST(Waypoints, AClimbSteeperThanTheLimitIsAMissNamingTheAngle) {
  WaypointRoute route;
  route.points = {at(300, 0, 1200), at(600, 0, 1200)}; // 33.7 deg needed, 15 allowed
  const auto t = fly(route);
  ASSERT_EQ(t.waypoints.size(), 2u);
  EXPECT_FALSE(t.waypoints[0].reached);
  EXPECT_GT(t.waypoints[0].distance, route.capture_radius);
  EXPECT_GT(closest_approach(t, route.points[0].position), route.capture_radius);
  ASSERT_FALSE(t.warnings.empty());
  const auto &w = t.warnings[0];
  EXPECT_NE(w.find("waypoint 1 at (300, 0, 1200) m missed"), std::string::npos) << w;
  EXPECT_NE(w.find("needs a flight-path angle of 33.7 deg, max_gamma is 15 deg"), std::string::npos)
      << w;
}

TEST(Waypoints, ARouteEndedByItsDurationReportsTheWaypointsLeft) {
  WaypointRoute route;
  route.points = {at(300, 0, 1000), at(900, 0, 1000), at(1500, 0, 1000)};
  const ControlSchedule schedule({{15.0, route}, {5.0, level_flight()}});
  const auto t = simulate_uav(Uav3Dof(), start_state(), schedule, SampleGrid{0.0, 0.2, 101});
  ASSERT_EQ(t.waypoints.size(), 3u);
  EXPECT_TRUE(t.waypoints[0].reached);
  EXPECT_FALSE(t.waypoints[1].reached);
  EXPECT_FALSE(t.waypoints[2].reached);
  EXPECT_NEAR(t.waypoints[1].t, 15.0, 1e-9);
  ASSERT_EQ(t.warnings.size(), 1u);
  EXPECT_NE(t.warnings[0].find("ended by its duration at t = 15 s: waypoints 2-3 not reached"),
            std::string::npos)
      << t.warnings[0];
}

TEST(Waypoints, AFlightEndingMidRouteSaysWhichWaypointWasNext) {
  WaypointRoute route;
  route.points = {at(300, 0, 1000), at(3000, 0, 1000)};
  const ControlSchedule schedule({{0.0, route}});
  const auto t = simulate_uav(Uav3Dof(), start_state(), schedule, SampleGrid{0.0, 0.2, 100});
  ASSERT_TRUE(t.unfinished_goal);
  EXPECT_NE(t.unfinished_goal->find("had not reached waypoint 2 of 2"), std::string::npos)
      << *t.unfinished_goal;
}

TEST(Waypoints, BadRoutesAreRefusedNamingTheValue) {
  const auto message = [](const WaypointRoute &r) {
    return chaostrack::test::message_of([&] { r.validate(); });
  };
  WaypointRoute r;
  EXPECT_NE(message(r).find("give at least one waypoint"), std::string::npos);
  r.points = {at(1, 2, 3)};
  EXPECT_EQ(message(r), ""); // accepted
  auto bank = r;
  bank.max_bank = 90 * kDeg;
  EXPECT_NE(message(bank).find("max_bank 90 deg must be in (0, 85] deg"), std::string::npos);
  // Both angles at their limit, 85 deg, are accepted; a degree more is not.
  auto steep = r;
  steep.max_bank = steep.max_flight_path = 85 * kDeg;
  EXPECT_EQ(message(steep), "");
  steep.max_flight_path = 86 * kDeg;
  EXPECT_NE(message(steep).find("max_gamma 86 deg must be in (0, 85] deg"), std::string::npos)
      << message(steep);
  auto both = r;
  both.points[0].speed = 30.0;
  both.points[0].time = 10.0;
  EXPECT_NE(message(both).find("waypoint 1: give a speed or a time, not both"), std::string::npos);
  auto fast = r;
  fast.points[0].speed = 90.0;
  EXPECT_NE(message(fast).find("speed 90 m/s must be within [min_speed, max_speed] = [15, 60]"),
            std::string::npos);
  auto times = r;
  times.points = {{{1, 0, 0}, {}, 20.0}, {{2, 0, 0}, {}, 10.0}};
  EXPECT_NE(message(times).find("waypoint 2: time 10 s must be after"), std::string::npos);
  auto capture = r;
  capture.capture_radius = 0;
  EXPECT_NE(message(capture).find("capture_radius must be positive"), std::string::npos);
  // In a schedule: the segment is named, and a route takes no other goal.
  EXPECT_THROW(ControlSchedule({{0.0, WaypointRoute{}}}), std::invalid_argument);
  EXPECT_THROW(ControlSchedule({{0.0, r, ManeuverGoal{ManeuverGoal::altitude, 1.0}}}),
               std::invalid_argument);
}

TEST(Waypoints, TheTextFormReadsAndWritesRoutes) {
  const auto script = parse_script("level:2; waypoints,max_bank=40,to=500/0/1000,"
                                   "to=500/500/1000/v=35,to=0/0/1000/t=90");
  ASSERT_EQ(script.size(), 2u);
  const auto &s = script[1];
  ASSERT_EQ(s.points.size(), 3u);
  EXPECT_EQ(s.points[1].at("v"), 35.0);
  EXPECT_EQ(s.points[2].at("t"), 90.0);
  EXPECT_EQ(s.values.at("max_bank"), 40.0);
  EXPECT_EQ(parse_script(format_script(script)), script);
  const auto schedule = build_schedule(script);
  const auto &route = std::get<WaypointRoute>(schedule.segments()[1].action);
  EXPECT_NEAR(route.max_bank, 40 * kDeg, 1e-15);
  EXPECT_EQ(route.points[2].position, Eigen::Vector3d(0, 0, 1000));
  EXPECT_TRUE(schedule.has_goals());
  for (const char *bad : {"waypoints,to=1/2", "waypoints,to=1/2/3/q=4", "waypoints",
                          "waypoints,to=1/2/3/v=20/t=3", "turn:5,bank=10,to=1/2/3"})
    EXPECT_THROW(parse_script(bad), std::invalid_argument) << bad;
}

} // namespace
