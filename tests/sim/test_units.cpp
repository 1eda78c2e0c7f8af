// Quantities with units: each unit converts by its defining factor, bare
// numbers are in the default unit, wrong units are named.
#include "chaostrack/sim/units.hpp"

#include "test_helpers.hpp"

#include <gtest/gtest.h>

#include <string>

using namespace chaostrack::sim;

namespace {

std::string error_of(const std::string &text, Quantity q) {
  return chaostrack::test::message_of([&] { parse_quantity(text, q); });
}

TEST(Units, EachUnitConvertsByItsDefinition) {
  constexpr double kPi = 3.14159265358979323846;
  EXPECT_EQ(parse_quantity("35 deg", Quantity::angle), 35.0);
  EXPECT_EQ(parse_quantity("35deg", Quantity::angle), 35.0);
  EXPECT_EQ(parse_quantity("35 degrees", Quantity::angle), 35.0);
  EXPECT_EQ(parse_quantity("35°", Quantity::angle), 35.0);
  EXPECT_EQ(parse_quantity("0.61 rad", Quantity::angle), 0.61 * (180.0 / kPi));
  EXPECT_EQ(parse_quantity("2 km", Quantity::length), 2000.0);
  EXPECT_EQ(parse_quantity("1000 ft", Quantity::length), 304.8);
  EXPECT_EQ(parse_quantity("1 nmi", Quantity::length), 1852.0);
  EXPECT_EQ(parse_quantity("-3.5 m", Quantity::length), -3.5);
  EXPECT_EQ(parse_quantity("60 kt", Quantity::speed), 60 * (1852.0 / 3600.0));
  EXPECT_EQ(parse_quantity("60 kn", Quantity::speed), 60 * (1852.0 / 3600.0));
  EXPECT_EQ(parse_quantity("108 km/h", Quantity::speed), 108 * (1000.0 / 3600.0));
  EXPECT_EQ(parse_quantity("10 mph", Quantity::speed), 4.4704);
  EXPECT_EQ(parse_quantity("30 m/s", Quantity::speed), 30.0);
  EXPECT_EQ(parse_quantity("90 s", Quantity::time), 90.0);
  EXPECT_EQ(parse_quantity("1.5 min", Quantity::time), 90.0);
  EXPECT_EQ(parse_quantity("250 ms", Quantity::time), 0.25);
  EXPECT_EQ(parse_quantity("2 h", Quantity::time), 7200.0);
  EXPECT_EQ(parse_quantity(" 12.5 ", Quantity::time), 12.5); // bare: the default unit
  EXPECT_EQ(std::string(default_unit(Quantity::speed)), "m/s");
}

TEST(Units, WrongTextIsNamedWithTheUnitsThatWouldDo) {
  EXPECT_EQ(error_of("fast", Quantity::speed),
            "'fast' is not a speed: expected a number and a unit, e.g. '35 m/s' (units: m/s, "
            "km/h, kt, kn, mph)");
  EXPECT_EQ(error_of("35 dgr", Quantity::angle),
            "unknown unit 'dgr' in '35 dgr' for an angle (units: deg, degree, degrees, rad)");
  EXPECT_EQ(error_of("2 km", Quantity::time),
            "'2 km' is a length, expected a time (units: s, ms, min, h)");
  EXPECT_EQ(error_of("1e999 m", Quantity::length), "'1e999 m' is not a finite number");
}

} // namespace
