// The command-line schedule syntax.
#include "chaostrack/sim/schedule_spec.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

using namespace chaostrack::sim;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

TEST(ScheduleSpec, ParsesEveryKind) {
  const auto s =
      parse_schedule("level:10; turn:20,bank=30; climb:8,gamma=10; dive:6,gamma=5;"
                     " speed:10,v=40; maneuver:4,bank=-20,gamma=3; raw:5,F=0.1,T=1.2,phi=20");
  ASSERT_EQ(s.segments().size(), 7u);
  EXPECT_DOUBLE_EQ(s.duration(), 63.0);
  const auto guided = [&](int i) { return std::get<GuidedManeuver>(s.segments()[i].action); };
  EXPECT_DOUBLE_EQ(guided(1).bank, 30 * kDeg);
  EXPECT_DOUBLE_EQ(*guided(2).flight_path_angle, 10 * kDeg);
  EXPECT_DOUBLE_EQ(*guided(3).flight_path_angle, -5 * kDeg);
  EXPECT_DOUBLE_EQ(*guided(4).speed, 40.0);
  EXPECT_FALSE(guided(4).flight_path_angle.has_value());
  EXPECT_DOUBLE_EQ(guided(5).bank, -20 * kDeg);
  EXPECT_FALSE(guided(5).speed.has_value());
  const auto raw = std::get<RawControls>(s.segments()[6].action).control;
  EXPECT_DOUBLE_EQ(raw.F, 0.1);
  EXPECT_DOUBLE_EQ(raw.T, 1.2);
  EXPECT_DOUBLE_EQ(raw.phi, 20 * kDeg);
}

TEST(ScheduleSpec, RandomExpandsToTheGeneratorsSegments) {
  const auto s = parse_schedule("random:30,seed=4");
  RandomManeuverOptions o;
  o.duration = 30;
  o.seed = 4;
  const auto r = random_maneuvers(o);
  ASSERT_EQ(s.segments().size(), r.segments().size());
  EXPECT_DOUBLE_EQ(s.duration(), 30.0);
}

std::string error_of(const std::string &spec) {
  try {
    parse_schedule(spec);
  } catch (const std::invalid_argument &e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ScheduleSpec, ErrorsNameTheSegmentAndToken) {
  EXPECT_EQ(error_of("level:10; turn:20,bnk=30"),
            "schedule segment 2 'turn:20,bnk=30': unknown key 'bnk' for turn (allowed: bank, "
            "heading, heading_change)");
  EXPECT_EQ(error_of("level:-5"),
            "schedule segment 1 'level:-5': duration must be positive, got -5 s");
  EXPECT_EQ(error_of("turn:10"), "schedule segment 1 'turn:10': turn needs bank");
  EXPECT_NE(error_of("loop:10").find("unknown maneuver 'loop'"), std::string::npos);
  EXPECT_NE(error_of("level:abc").find("'abc' is not a finite number"), std::string::npos);
  EXPECT_NE(error_of("level:nan").find("not a finite number"), std::string::npos);
  EXPECT_NE(error_of("turn:5,bank=89").find("within +-85 deg"), std::string::npos);
  EXPECT_NE(error_of("turn:5,bank=10,bank=20").find("given twice"), std::string::npos);
  EXPECT_NE(error_of("random:5,seed=-1").find("seed"), std::string::npos);
  EXPECT_NE(error_of("").find("empty"), std::string::npos);
  EXPECT_EQ(error_of("level"), "schedule segment 1 'level': level needs a duration (s)");
  EXPECT_NE(error_of("a:b:c").find("expected kind:duration or"), std::string::npos);
  // Goals: a duration or a goal, one goal, and what each kind takes.
  EXPECT_EQ(error_of("turn,bank=30"),
            "schedule segment 1 'turn,bank=30': turn needs a duration (s) or a heading_change or "
            "heading");
  EXPECT_EQ(error_of("turn,bank=30,heading=10,heading_change=90"),
            "schedule segment 1 'turn,bank=30,heading=10,heading_change=90': give one goal: "
            "heading_change, heading or altitude");
  EXPECT_NE(error_of("climb,gamma=5,heading=3").find("unknown key 'heading'"), std::string::npos);
}

TEST(ScheduleSpec, GoalsWithoutDurationsBuildGoalSegments) {
  const auto script =
      parse_script("turn,bank=-30,heading_change=360; climb,gamma=5,altitude=1200; speed,v=40; "
                   "speed:10,v=30");
  EXPECT_EQ(script[0].duration, 0.0);
  const auto s = build_schedule(script);
  ASSERT_EQ(s.segments().size(), 4u);
  EXPECT_TRUE(s.has_goals());
  EXPECT_EQ(s.segments()[0].goal->kind, ManeuverGoal::heading_change);
  EXPECT_DOUBLE_EQ(s.segments()[0].goal->value, 2 * 3.14159265358979323846);
  EXPECT_EQ(s.segments()[1].goal->kind, ManeuverGoal::altitude);
  EXPECT_EQ(s.segments()[1].goal->value, 1200.0);
  EXPECT_EQ(s.segments()[2].goal->kind, ManeuverGoal::speed); // no duration: v is the goal
  EXPECT_FALSE(s.segments()[3].goal);                         // a duration: v is held to
  EXPECT_EQ(parse_script(format_script(script)), script);
  EXPECT_EQ(format_script(script).substr(0, 34), "turn,bank=-30,heading_change=360; ");
}

TEST(ScheduleSpec, FormatParsesBackToTheSameScript) {
  const auto script = parse_script("level:10; turn:20.5,bank=-30; raw:5,F=0.1,T=1.2,phi=20");
  EXPECT_EQ(parse_script(format_script(script)), script);
}

TEST(ScheduleSpec, BuildScheduleNamesTheScriptSegment) {
  std::vector<ScriptSegment> script = {{"level", 5, {}, {}}, {"turn", 5, {{"bank", 95}}, {}}};
  try {
    build_schedule(script);
    FAIL();
  } catch (const std::invalid_argument &e) {
    EXPECT_EQ(std::string(e.what()), "maneuver 2 (turn): bank 95 deg must be within +-85 deg");
  }
  EXPECT_THROW(build_schedule({}), std::invalid_argument);
  EXPECT_THROW(build_schedule({{"speed", 5, {{"v", std::nan("")}}, {}}}), std::invalid_argument);
}

} // namespace
