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
