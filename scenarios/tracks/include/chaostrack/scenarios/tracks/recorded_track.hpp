#pragma once
// The tracks room: CSV tracks, resampling and local frames.
// Recorded trajectories from CSV: a time and x, y, z in a local metric frame,
// or lat, lon, alt (degrees, metres above the WGS-84 ellipsoid) converted to
// a local east-north-up frame.
#include <Eigen/Core>

#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace chaostrack::scenarios {

struct RecordedTrack {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> position; // ENU or x,y,z, m
};

// WGS-84 geodetic (lat, lon in deg, alt in m) to east-north-up about `origin`.
Eigen::Vector3d geodetic_to_enu(const std::array<double, 3> &point,
                                const std::array<double, 3> &origin);

// Which columns hold what. `columns`: "auto" finds them by name in the
// header, case-insensitively, in any order, other columns ignored (t: t,
// time or timestamp; x, y, z; lat or latitude, lon, lng or longitude, alt,
// altitude or height); "xyz" or "geodetic" do the same for that kind only;
// "map" takes `column_map`: role (t, and x, y, z or lat, lon, alt) to a
// header name (any case) or a column number counted from 1 ("#3").
// time_unit: s, ms, or iso8601 (2024-05-01T12:00:00.25Z, a space for the
// T, Z or +hh:mm or none for UTC), in seconds from the first.
struct TrackFormat {
  std::string columns = "auto";
  std::map<std::string, std::string> column_map;
  std::string time_unit = "s";
  // xyz, or one axis (x, y or z): a one-axis track needs only t and that
  // column; the other coordinates are 0 and not observed.
  std::string observe = "xyz";
};

// Throws ScenarioError naming file:line:column for a bad header, a missing
// column, a non-number, NaN, or timestamps that are unsorted or duplicated.
RecordedTrack load_track_csv(const std::filesystem::path &path, const TrackFormat &format,
                             const std::optional<std::array<double, 3>> &origin);
// Seconds since 1970-01-01T00:00:00Z of an ISO 8601 date and time (see
// TrackFormat); throws std::invalid_argument saying what is wrong.
double iso8601_seconds(const std::string &text);

// The track on the grid t0 + k dt (t0 = first timestamp): linear interpolation
// between recorded samples at most `max_gap` apart; where the recording has a
// longer gap the grid sample is missing (valid = false).
struct ResampledTrack {
  std::vector<double> t;
  Eigen::MatrixXd position; // rows; zero where missing
  std::vector<bool> valid;
};
ResampledTrack resample(const RecordedTrack &track, double dt, double max_gap,
                        std::optional<int> samples);

} // namespace chaostrack::scenarios
