// Guidance law, schedules and the random maneuver generator.
#include "chaostrack/sim/maneuver.hpp"
#include "chaostrack/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

using namespace chaostrack::sim;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double g = Uav3Dof::kStandardGravity;

Eigen::VectorXd state(double v, double theta) {
  Eigen::VectorXd s(6);
  s << 0, 0, 1000, v, theta, 0;
  return s;
}

TEST(GuidanceLaw, HoldsGiveZeroSpeedAndPathRates) {
  const GuidanceLaw law;
  GuidedManeuver hold;
  hold.bank = 20 * kDeg;
  const auto x = state(32.0, 7 * kDeg);
  const UavControl u = law.control(hold, x, g);
  EXPECT_DOUBLE_EQ(u.F, std::sin(7 * kDeg));                       // v' = 0
  EXPECT_DOUBLE_EQ(u.T, std::cos(7 * kDeg) / std::cos(20 * kDeg)); // theta' = 0
  EXPECT_DOUBLE_EQ(u.phi, 20 * kDeg);
}

TEST(GuidanceLaw, SteersWithFirstOrderLoopsAndRespectsLimits) {
  const GuidanceLaw law; // k_theta 1, k_speed 0.5
  const auto x = state(30.0, 0.0);
  const UavControl up = law.control(climb(10.0), x, g);
  // theta' = k (10 deg - 0) = 0.1745 rad/s < max rate: T = 1 + v theta'/g.
  EXPECT_NEAR(up.T, 1.0 + 30.0 * (10 * kDeg) / g, 1e-12);
  const UavControl steep = law.control(climb(60.0), x, g);
  EXPECT_NEAR(steep.T, 1.0 + 30.0 * law.max_climb_rate / g, 1e-12); // rate-limited
  const UavControl faster = law.control(speed_change(40.0), x, g);
  EXPECT_NEAR(faster.F, 0.5 * 10.0 / g, 1e-12);
  const UavControl much_faster = law.control(speed_change(400.0), x, g);
  EXPECT_EQ(much_faster.F, law.F_max);
}

TEST(ControlSchedule, SegmentLookupUsesCumulativeDurations) {
  const ControlSchedule s({{1.0, level_flight()}, {2.5, level_turn(30)}, {0.5, climb(5)}});
  EXPECT_DOUBLE_EQ(s.duration(), 4.0);
  EXPECT_EQ(s.segment_at(0.0), 0u);
  EXPECT_EQ(s.segment_at(0.99), 0u);
  EXPECT_EQ(s.segment_at(1.0), 1u); // a boundary belongs to the next segment
  EXPECT_EQ(s.segment_at(3.49), 1u);
  EXPECT_EQ(s.segment_at(3.5), 2u);
  EXPECT_EQ(s.segment_at(4.0), 2u); // the last sample uses the last segment
}

TEST(ControlSchedule, BadSegmentsThrowNamingTheValue) {
  EXPECT_THROW(ControlSchedule({{-1.0, level_flight()}}), std::invalid_argument);
  EXPECT_THROW(ControlSchedule({{0.0, level_flight()}}), std::invalid_argument);
  EXPECT_THROW(ControlSchedule({{std::nan(""), level_flight()}}), std::invalid_argument);
  EXPECT_THROW(ControlSchedule({{1.0, level_turn(89.0)}}), std::invalid_argument);
  EXPECT_THROW(ControlSchedule({{1.0, speed_change(-5.0)}}), std::invalid_argument);
  EXPECT_THROW(ControlSchedule({{1.0, RawControls{{std::nan(""), 1.0, 0.0}}}}),
               std::invalid_argument);
  try {
    ControlSchedule({{1.0, level_flight()}, {-2.0, level_flight()}});
    FAIL();
  } catch (const std::invalid_argument &e) {
    EXPECT_NE(std::string(e.what()).find("-2"), std::string::npos) << e.what();
  }
  GuidanceLaw inverted;
  inverted.T_min = 5.0;
  inverted.T_max = 1.0;
  EXPECT_THROW(ControlSchedule({{1.0, level_flight()}}, inverted), std::invalid_argument);
}

TEST(RandomManeuvers, SameSeedSameScheduleAndBitIdenticalFlight) {
  RandomManeuverOptions o;
  o.duration = 60.0;
  o.seed = 11;
  const auto a = random_maneuvers(o);
  const auto b = random_maneuvers(o);
  ASSERT_EQ(a.segments().size(), b.segments().size());
  EXPECT_DOUBLE_EQ(a.duration(), 60.0);
  Eigen::VectorXd x0(6);
  x0 << 0, 0, 1000, 30, 0, 0;
  const SampleGrid grid{0.0, 0.2, 301};
  const auto ta = simulate_uav(Uav3Dof(), x0, a, grid);
  const auto tb = simulate_uav(Uav3Dof(), x0, b, grid);
  EXPECT_TRUE((ta.states.array() == tb.states.array()).all());
  o.seed = 12;
  const auto tc = simulate_uav(Uav3Dof(), x0, random_maneuvers(o), grid);
  EXPECT_FALSE((ta.states.array() == tc.states.array()).all());
}

TEST(RandomManeuvers, StayWithinTheirLimitsAndManeuver) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    RandomManeuverOptions o;
    o.seed = seed;
    const auto s = random_maneuvers(o);
    for (const auto &seg : s.segments()) {
      EXPECT_GE(seg.duration, 0.0);
      const auto &m = std::get<GuidedManeuver>(seg.action);
      EXPECT_LE(std::abs(m.bank), o.max_bank_deg * kDeg + 1e-12);
      if (m.flight_path_angle) {
        EXPECT_LE(std::abs(*m.flight_path_angle), o.max_flight_path_deg * kDeg + 1e-12);
      }
      if (m.speed) {
        EXPECT_GE(*m.speed, o.min_speed);
        EXPECT_LE(*m.speed, o.max_speed);
      }
    }
    Eigen::VectorXd x0(6);
    x0 << 0, 0, 1000, 30, 0, 0;
    const auto traj = simulate_uav(Uav3Dof(), x0, s, SampleGrid{0.0, 0.2, 300});
    const double heading_range = traj.states.col(5).maxCoeff() - traj.states.col(5).minCoeff();
    const double height_range = traj.states.col(2).maxCoeff() - traj.states.col(2).minCoeff();
    EXPECT_GT(heading_range + height_range / 100.0, 0.1) << "seed " << seed << " never maneuvers";
  }
}

TEST(RandomManeuvers, BadOptionsThrow) {
  RandomManeuverOptions o;
  o.min_segment = 5;
  o.max_segment = 2;
  EXPECT_THROW(random_maneuvers(o), std::invalid_argument);
  o = {};
  o.duration = -1;
  EXPECT_THROW(random_maneuvers(o), std::invalid_argument);
  o = {};
  o.max_bank_deg = 95;
  EXPECT_THROW(random_maneuvers(o), std::invalid_argument);
  o = {};
  o.min_speed = 50;
  o.max_speed = 40;
  EXPECT_THROW(random_maneuvers(o), std::invalid_argument);
}

// The flight's limits are checked before any segment is made: a typo of 1e20 s
// or a tiny min_segment would otherwise fill the memory.
TEST(RandomManeuvers, TooLongOrTooManySegmentsAreRefusedFirst) {
  RandomManeuverOptions o;
  o.duration = 1e20;
  EXPECT_THROW(random_maneuvers(o), std::invalid_argument);
  o = {};
  o.duration = kMaxFlightDuration;
  o.min_segment = 0.5; // 172800 segments
  o.max_segment = 1.0;
  EXPECT_THROW(random_maneuvers(o), std::invalid_argument);
  o.min_segment = 1.0; // 86400 at most
  o.max_segment = 2.0;
  EXPECT_NEAR(random_maneuvers(o).duration(), kMaxFlightDuration, 1e-6);
}

TEST(ControlSchedule, AFlightLastsAtMostADay) {
  EXPECT_THROW(ControlSchedule({{kMaxFlightDuration + 1, level_flight()}}), std::invalid_argument);
  ControlSchedule s({{kMaxFlightDuration - 1, level_flight()}});
  try {
    s.append({2.0, level_flight()});
    FAIL();
  } catch (const std::invalid_argument &e) {
    EXPECT_STREQ(e.what(), "maneuver segment 1: the flight would last 86401 s, longer than the "
                           "longest flight, 86400 s");
  }
  EXPECT_DOUBLE_EQ(s.duration(), kMaxFlightDuration - 1); // unchanged
}

} // namespace

// Goals: a segment ends at the first sample that crosses its goal.
namespace {

constexpr double kPi = 3.14159265358979323846;

// The sample at which segment `index`'s controls first apply: where phi,
// the only control that differs between the test's segments, changes.
std::size_t first_sample_of_phi(const Trajectory &t, double phi, std::size_t from = 0) {
  for (std::size_t k = from; k < t.size(); ++k)
    if (t.controls(k, 2) == phi)
      return k;
  return t.size();
}

Trajectory fly(const ControlSchedule &s, double v = 30.0, int max_samples = 20000) {
  Eigen::VectorXd x0(6);
  x0 << 0, 0, 1000, v, 0, 0;
  return simulate_uav(Uav3Dof(), x0, s, SampleGrid{0.0, 0.2, max_samples}, {}, true);
}

} // namespace

TEST(ManeuverGoals, ATurnByHeadingChangeEndsWithinOneSampleOfTurn) {
  for (double bank : {35.0, -35.0}) {
    ControlSchedule s;
    s.append({2.0, level_flight()});
    s.append({0.0, level_turn(bank), ManeuverGoal{ManeuverGoal::heading_change, 2 * kPi}});
    s.append({3.0, level_flight()});
    const auto t = fly(s);
    const std::size_t start = first_sample_of_phi(t, bank * kDeg);
    const std::size_t end = first_sample_of_phi(t, 0.0, start);
    ASSERT_LT(end, t.size());
    EXPECT_EQ(start, 10u); // 2 s at 0.2 s
    // In a level coordinated turn psi' = g tan(phi) / v: one sample turns this much.
    const double per_sample = g * std::tan(std::abs(bank) * kDeg) / 30.0 * 0.2;
    const double turned = std::abs(t.states(end, 5) - t.states(start, 5));
    EXPECT_GE(turned, 2 * kPi);
    EXPECT_LT(turned, 2 * kPi + per_sample * 1.01) << "bank " << bank;
    EXPECT_LT(std::abs(t.states(end - 1, 5) - t.states(start, 5)), 2 * kPi);
    // The turn is counterclockwise seen from above for a positive bank.
    EXPECT_EQ(t.states(start + 5, 5) > 0, bank > 0);
    // The flight ends where the last segment does: 3 s after the turn.
    EXPECT_EQ(t.size(), end + 16);
    EXPECT_TRUE(t.warnings.empty());
    EXPECT_FALSE(t.unfinished_goal);
  }
}

TEST(ManeuverGoals, ATurnToAHeadingTurnsTheBanksWay) {
  // From psi = 0, a right (negative) bank reaches 90 deg after 270 deg of turn.
  ControlSchedule s;
  s.append({0.0, level_turn(-30), ManeuverGoal{ManeuverGoal::heading, 90 * kDeg}});
  s.append({1.0, level_flight()});
  const auto t = fly(s);
  const std::size_t end = first_sample_of_phi(t, 0.0);
  const double per_sample = g * std::tan(30 * kDeg) / 30.0 * 0.2;
  EXPECT_LE(t.states(end, 5), -270 * kDeg);
  EXPECT_GT(t.states(end, 5), -270 * kDeg - per_sample * 1.01);
}

TEST(ManeuverGoals, AClimbToAnAltitudeEndsAtTheSampleThatCrossesIt) {
  ControlSchedule s;
  s.append({0.0, climb(10), ManeuverGoal{ManeuverGoal::altitude, 1100.0}});
  s.append({0.0, speed_change(36.0), ManeuverGoal{ManeuverGoal::speed, 36.0}});
  const auto t = fly(s);
  std::size_t end = 0; // the climb's end: the first sample at or above 1100 m
  while (end < t.size() && t.states(end, 2) < 1100.0)
    ++end;
  ASSERT_LT(end, t.size());
  // The next segment (speed) takes over there: its F holds theta' = 0 no more,
  // so the flight-path target is released; T stops steering up.
  EXPECT_NE(t.controls(end, 1), t.controls(end - 1, 1));
  EXPECT_LT(t.states(end - 1, 2), 1100.0);
  // The speed goal: the flight ends at the first sample within 0.1 m/s of 36.
  EXPECT_LE(std::abs(t.states(t.size() - 1, 3) - 36.0), ManeuverGoal::speed_tolerance);
  EXPECT_GT(std::abs(t.states(t.size() - 2, 3) - 36.0), ManeuverGoal::speed_tolerance);
}

TEST(ManeuverGoals, GoalsNotReachedAreReportedAndImpossibleOnesRefused) {
  ControlSchedule short_turn;
  short_turn.append({5.0, level_turn(30), ManeuverGoal{ManeuverGoal::heading_change, kPi}});
  const auto t = fly(short_turn);
  ASSERT_EQ(t.warnings.size(), 1u);
  EXPECT_EQ(t.warnings[0], "maneuver 1 (turn) did not reach its goal: it ended by its duration "
                           "at t = 5 s");
  ControlSchedule endless;
  endless.append({0.0, level_turn(30), ManeuverGoal{ManeuverGoal::heading_change, 100.0}});
  const auto cut = fly(endless, 30.0, 51);
  EXPECT_EQ(cut.size(), 51u);
  EXPECT_EQ(cut.unfinished_goal.value_or(""),
            "maneuver 1 (turn) had not reached its goal when the flight ended at t = 10 s");
  ControlSchedule down;
  down.append({0.0, climb(5), ManeuverGoal{ManeuverGoal::altitude, 900.0}});
  try {
    fly(down);
    FAIL();
  } catch (const std::invalid_argument &e) {
    EXPECT_EQ(std::string(e.what()), "maneuver 1 (climb) starts at z = 1000 m, above its target "
                                     "900 m, but its flight-path angle 5 deg flies away from it");
  }
  EXPECT_THROW(ControlSchedule({{0.0, level_turn(0), ManeuverGoal{ManeuverGoal::heading, 1.0}}}),
               std::invalid_argument);
  EXPECT_THROW(ControlSchedule({{0.0, level_flight()}}), std::invalid_argument);
  EXPECT_THROW(
      ControlSchedule({{0.0, level_turn(20), ManeuverGoal{ManeuverGoal::heading_change, -1.0}}}),
      std::invalid_argument);
  EXPECT_THROW(ControlSchedule({{1.0, RawControls{{0, 1, 0}},
                                 ManeuverGoal{ManeuverGoal::heading_change, 1.0}}}),
               std::invalid_argument);
}

TEST(ManeuverGoals, ATimedScheduleFliesTheSameBitsEitherWay) {
  const ControlSchedule s({{3.0, level_flight()}, {7.4, level_turn(30)}, {2.0, climb(5)}});
  Eigen::VectorXd x0(6);
  x0 << 0, 0, 1000, 30, 0, 0;
  const auto fixed = simulate_uav(Uav3Dof(), x0, s, SampleGrid{0.0, 0.2, 63});
  const auto open = fly(s);
  ASSERT_EQ(open.size(), 63u); // 12.4 s: samples 0 .. 62
  EXPECT_EQ(open.states, fixed.states);
  EXPECT_EQ(open.controls, fixed.controls);
}
