#pragma once
// Quantities with explicit units in scenario files: a number is in the
// default unit (degrees, metres, metres per second, seconds); a string names
// its unit ("35 deg", "0.61 rad", "2 km", "90 s", "60 kt").
#include <string>

namespace chaostrack::sim {

enum class Quantity { angle, length, speed, time };

// The largest length (m) a scenario or track may hold: 1e9 m, beyond the
// Moon. Farther, the squares of errors in the metrics come near overflow
// (they overflow from 1.3e154 m) and no flight the project models is there.
inline constexpr double kMaxLength = 1e9;

// The default unit of `q` ("deg", "m", "m/s", "s") and its name in messages.
const char *default_unit(Quantity q);
const char *quantity_name(Quantity q); // "an angle", "a length", ...

// "35 deg" -> 35 (in the default unit). A bare number is in the default
// unit. Throws std::invalid_argument saying what was wrong: no number, an
// unknown unit (with the units of `q`), a unit of another quantity.
double parse_quantity(const std::string &text, Quantity q);

} // namespace chaostrack::sim
