#pragma once
// The tracks room: IGC and GPX flight logs.
// Recorded flights as loggers write them, converted to the local east-north-up
// frame like geodetic CSV (recorded_track.hpp):
//  - IGC (the FAI flight recorder format): B records, HHMMSS UTC,
//    DDMMmmm[NS], DDDMMmmm[EW], validity A (3-D fix) or V (2-D or none),
//    pressure and GPS altitude (m, 5 characters each); other records are
//    skipped. Times count from the first fix and roll over at UTC midnight
//    (a time earlier than the one before is on the next day). Fixes marked V
//    are left out (missing: resampling bridges no gap longer than max_gap).
//  - GPX 1.0/1.1: every <trkpt lat=".." lon=".."> with its <time> (ISO
//    8601) and <ele> (m; required), in document order; waypoints and routes
//    are not tracks and are skipped.
// Why GPX by hand: no XML library is among the project's dependencies, and
// a track point needs two attributes and two child elements; the reader
// refuses what it does not understand (CDATA, entities in numbers) rather
// than guess.
#include "chaostrack/scenarios/tracks/recorded_track.hpp"

#include <array>
#include <filesystem>
#include <optional>
#include <string>

namespace chaostrack::scenarios {

enum class IgcAltitude { gps, pressure };
IgcAltitude parse_igc_altitude(const std::string &name); // throws std::invalid_argument

// Both throw ScenarioError naming file:line (and the field) for a malformed
// record, coordinates out of range, times that do not increase, or fewer
// than 2 fixes.
RecordedTrack load_track_igc(const std::filesystem::path &path, IgcAltitude altitude,
                             const std::optional<std::array<double, 3>> &origin);
RecordedTrack load_track_gpx(const std::filesystem::path &path,
                             const std::optional<std::array<double, 3>> &origin);

} // namespace chaostrack::scenarios
