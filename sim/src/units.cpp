#include "chaostrack/sim/units.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <utility>

namespace chaostrack::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Unit {
  const char *name;
  Quantity quantity;
  double factor; // to the default unit
};

// Exact factors where the definition is exact: 1 ft = 0.3048 m, 1 nmi =
// 1852 m, 1 kt = 1852/3600 m/s, 1 mph = 0.44704 m/s (international yard).
const Unit kUnits[] = {
    {"deg", Quantity::angle, 1.0},
    {"degree", Quantity::angle, 1.0},
    {"degrees", Quantity::angle, 1.0},
    {"°", Quantity::angle, 1.0},
    {"rad", Quantity::angle, 180.0 / kPi},
    {"m", Quantity::length, 1.0},
    {"km", Quantity::length, 1000.0},
    {"cm", Quantity::length, 0.01},
    {"mm", Quantity::length, 0.001},
    {"ft", Quantity::length, 0.3048},
    {"nmi", Quantity::length, 1852.0},
    {"m/s", Quantity::speed, 1.0},
    {"km/h", Quantity::speed, 1000.0 / 3600.0},
    {"kt", Quantity::speed, 1852.0 / 3600.0},
    {"kn", Quantity::speed, 1852.0 / 3600.0},
    {"mph", Quantity::speed, 0.44704},
    {"s", Quantity::time, 1.0},
    {"ms", Quantity::time, 1e-3},
    {"min", Quantity::time, 60.0},
    {"h", Quantity::time, 3600.0},
};

std::string trim(const std::string &s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos)
    return {};
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

std::string units_of(Quantity q) {
  std::string out;
  for (const auto &u : kUnits)
    if (u.quantity == q && std::string(u.name) != "°")
      out += (out.empty() ? "" : ", ") + std::string(u.name);
  return out;
}

} // namespace

// By Quantity: the default unit and the name in messages.
const char *const kDefaultUnit[] = {"deg", "m", "m/s", "s"};
const char *const kQuantityName[] = {"an angle", "a length", "a speed", "a time"};

const char *default_unit(Quantity q) { return kDefaultUnit[static_cast<int>(q)]; }
const char *quantity_name(Quantity q) { return kQuantityName[static_cast<int>(q)]; }

double parse_quantity(const std::string &text, Quantity q) {
  const std::string s = trim(text);
  errno = 0;
  char *end = nullptr;
  const double value = std::strtod(s.c_str(), &end);
  if (end == s.c_str())
    throw std::invalid_argument(fmt::format("'{}' is not {}: expected a number and a unit, "
                                            "e.g. '35 {}' (units: {})",
                                            text, quantity_name(q), default_unit(q), units_of(q)));
  if (errno == ERANGE || !std::isfinite(value))
    throw std::invalid_argument(fmt::format("'{}' is not a finite number", text));
  const std::string unit = trim(end);
  if (unit.empty())
    return value;
  for (const auto &u : kUnits)
    if (unit == u.name) {
      if (u.quantity != q)
        throw std::invalid_argument(fmt::format("'{}' is {}, expected {} (units: {})", text,
                                                quantity_name(u.quantity), quantity_name(q),
                                                units_of(q)));
      return value * u.factor;
    }
  throw std::invalid_argument(fmt::format("unknown unit '{}' in '{}' for {} (units: {})", unit,
                                          text, quantity_name(q), units_of(q)));
}

} // namespace chaostrack::sim
