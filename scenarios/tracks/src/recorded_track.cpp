#include "chaostrack/scenarios/tracks/recorded_track.hpp"

#include "chaostrack/sim/simulator.hpp"
#include "chaostrack/sim/units.hpp"

#include "chaostrack/scenarios/file/scenario.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace chaostrack::scenarios {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kA = 6378137.0;           // WGS-84 semi-major axis, m
constexpr double kF = 1.0 / 298.257223563; // flattening
constexpr double kE2 = kF * (2.0 - kF);    // first eccentricity squared

Eigen::Vector3d ecef(const std::array<double, 3> &p) {
  const double lat = p[0] * kDeg, lon = p[1] * kDeg, h = p[2];
  const double n = kA / std::sqrt(1.0 - kE2 * std::sin(lat) * std::sin(lat));
  return {(n + h) * std::cos(lat) * std::cos(lon), (n + h) * std::cos(lat) * std::sin(lon),
          (n * (1.0 - kE2) + h) * std::sin(lat)};
}

std::string trim(const std::string &s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos)
    return {};
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

} // namespace

Eigen::Vector3d geodetic_to_enu(const std::array<double, 3> &point,
                                const std::array<double, 3> &origin) {
  const Eigen::Vector3d d = ecef(point) - ecef(origin);
  const double lat = origin[0] * kDeg, lon = origin[1] * kDeg;
  const double sl = std::sin(lat), cl = std::cos(lat), so = std::sin(lon), co = std::cos(lon);
  return {-so * d[0] + co * d[1], -sl * co * d[0] - sl * so * d[1] + cl * d[2],
          cl * co * d[0] + cl * so * d[1] + sl * d[2]};
}

namespace {

std::string lower(std::string s) {
  for (auto &c : s)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::vector<std::string> fields_of(const std::string &line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= line.size(); ++i)
    if (i == line.size() || line[i] == ',') {
      fields.push_back(trim(line.substr(start, i - start)));
      start = i + 1;
    }
  return fields;
}

// Days from 1970-01-01 of a proleptic Gregorian date (H. Hinnant's
// days_from_civil, exact for every year).
long long days_from_civil(long long y, unsigned m, unsigned d) {
  y -= m <= 2;
  const long long era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<long long>(doe) - 719468;
}

const std::map<std::string, std::vector<std::string>> &aliases() {
  static const std::map<std::string, std::vector<std::string>> a = {
      {"t", {"t", "time", "timestamp"}},
      {"x", {"x"}},
      {"y", {"y"}},
      {"z", {"z"}},
      {"lat", {"lat", "latitude"}},
      {"lon", {"lon", "lng", "longitude"}},
      {"alt", {"alt", "altitude", "height"}}};
  return a;
}

// Where each of t and the three coordinates is, and which kind they are.
struct Layout {
  bool geodetic = false;
  std::array<std::size_t, 4> index{};
  std::array<std::string, 4> role;
  std::array<bool, 4> used{true, true, true, true}; // a one-axis track reads t and its axis
};

} // namespace

double iso8601_seconds(const std::string &text) {
  const auto bad = [&](const char *what) {
    return std::invalid_argument(
        fmt::format("'{}' is not an ISO 8601 time ({}; e.g. 2024-05-01T12:00:00.25Z)", text, what));
  };
  int year = 0, month = 0, day = 0, hour = 0, minute = 0, consumed = 0;
  char sep = 0;
  if (std::sscanf(text.c_str(), "%4d-%2d-%2d%c%2d:%2d%n", &year, &month, &day, &sep, &hour, &minute,
                  &consumed) != 6 ||
      (sep != 'T' && sep != ' ') || consumed != 16)
    throw bad("expected YYYY-MM-DDThh:mm:ss");
  static const int month_days[] = {31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  if (month < 1 || month > 12 || day < 1 || day > month_days[month - 1] || hour > 23 || minute > 59)
    throw bad("a field is out of range");
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  if (month == 2 && day == 29 && !leap)
    throw bad("February 29 of a common year");
  std::size_t i = 16;
  double seconds = 0;
  if (i < text.size() && text[i] == ':') { // seconds, maybe with a fraction
    std::size_t j = i + 1;
    while (j < text.size() && (std::isdigit(static_cast<unsigned char>(text[j])) || text[j] == '.'))
      ++j;
    const std::string sec = text.substr(i + 1, j - i - 1);
    char *end = nullptr;
    seconds = std::strtod(sec.c_str(), &end);
    if (sec.size() < 2 || !std::isdigit(static_cast<unsigned char>(sec[1])) || *end != '\0' ||
        seconds >= 61)
      throw bad("seconds must be ss or ss.fff");
    i = j;
  }
  double offset = 0; // of local time from UTC, s
  if (i < text.size()) {
    const std::string zone = text.substr(i);
    int zh = 0, zm = 0;
    if (zone == "Z") {
    } else if ((zone[0] == '+' || zone[0] == '-') &&
               (std::sscanf(zone.c_str() + 1, "%2d:%2d", &zh, &zm) == 2 ||
                std::sscanf(zone.c_str() + 1, "%2d%2d", &zh, &zm) == 2) &&
               (zone.size() == 6 || zone.size() == 5) && zh <= 23 && zm <= 59) {
      offset = (zone[0] == '+' ? 1 : -1) * (zh * 3600.0 + zm * 60.0);
    } else {
      throw bad("the zone must be Z, +hh:mm or -hh:mm");
    }
  }
  return static_cast<double>(days_from_civil(year, month, day)) * 86400.0 + hour * 3600.0 +
         minute * 60.0 + seconds - offset;
}

RecordedTrack load_track_csv(const std::filesystem::path &path, const TrackFormat &format,
                             const std::optional<std::array<double, 3>> &origin) {
  const std::string file = path.string();
  std::ifstream in(path);
  if (!in)
    throw ScenarioError(fmt::format("{}: cannot open the track file", file));
  std::string line;
  int line_no = 0;
  while (std::getline(in, line) && trim(line).empty())
    ++line_no;
  ++line_no;
  const auto header = fields_of(line);
  const auto fail = [&](const std::string &what) -> ScenarioError {
    return ScenarioError(fmt::format("{}:{}:1: {}", file, line_no, what));
  };
  // Column index of `role`: from the map, or by its names in the header.
  const auto column = [&](const std::string &role) -> std::optional<std::size_t> {
    if (format.columns == "map") {
      const auto it = format.column_map.find(role);
      if (it == format.column_map.end())
        return std::nullopt;
      const std::string &want = it->second;
      if (!want.empty() && want[0] == '#') {
        const long n = std::strtol(want.c_str() + 1, nullptr, 10);
        if (n < 1 || static_cast<std::size_t>(n) > header.size())
          throw fail(fmt::format("column {} (for {}) is not among the header's {} columns", want,
                                 role, header.size()));
        return static_cast<std::size_t>(n - 1);
      }
      for (std::size_t i = 0; i < header.size(); ++i)
        if (lower(header[i]) == lower(want))
          return i;
      throw fail(
          fmt::format("column '{}' (for {}) is not in the header '{}'", want, role, trim(line)));
    }
    std::optional<std::size_t> found;
    for (std::size_t i = 0; i < header.size(); ++i)
      for (const auto &name : aliases().at(role))
        if (lower(header[i]) == name) {
          if (found)
            throw fail(fmt::format("header '{}' has two {} columns ('{}' and '{}'): give columns: "
                                   "{{{}: ...}}",
                                   trim(line), role, header[*found], header[i], role));
          found = i;
        }
    return found;
  };
  const auto t = column("t");
  const std::array<std::optional<std::size_t>, 3> xyz{column("x"), column("y"), column("z")};
  const std::array<std::optional<std::size_t>, 3> geo{column("lat"), column("lon"), column("alt")};
  const auto all = [](const auto &c) { return c[0] && c[1] && c[2]; };
  Layout layout;
  if (format.observe != "xyz") { // one axis: t and that column
    const int a = format.observe == "x" ? 0 : format.observe == "y" ? 1 : 2;
    if (!t || !xyz[static_cast<std::size_t>(a)])
      throw fail(fmt::format("header '{}' lacks {} (observe: {}: a one-axis track needs a time "
                             "column, t, time or timestamp, and a column {})",
                             trim(line), !t ? "a time column" : "the column " + format.observe,
                             format.observe, format.observe));
    layout.index = {*t, *t, *t, *t};
    layout.index[static_cast<std::size_t>(a) + 1] = *xyz[static_cast<std::size_t>(a)];
    layout.used = {true, a == 0, a == 1, a == 2};
    layout.role = {header[*t], "x", "y", "z"};
    layout.role[static_cast<std::size_t>(a) + 1] = header[*xyz[static_cast<std::size_t>(a)]];
  }
  const bool one_axis = format.observe != "xyz";
  const bool want_geo = !one_axis && (format.columns == "geodetic" ||
                                      (format.columns != "xyz" && !all(xyz) && all(geo)));
  const int present = (xyz[0] ? 1 : 0) + (xyz[1] ? 1 : 0) + (xyz[2] ? 1 : 0);
  if (!one_axis && (!t || !(want_geo ? all(geo) : all(xyz))))
    throw fail(fmt::format(
        "header '{}' lacks {} (columns: {}; names are found in any case and order: t, time or "
        "timestamp; x, y, z; or lat, lon, alt; else give columns: {{t: time, x: X, y: Y, z: Z}})",
        trim(line),
        !t         ? "a time column"
        : want_geo ? "one of lat, lon, alt"
        : present == 1
            ? "one of x, y, z (for a track of one axis, give the source observe: x, y or z)"
            : "one of x, y, z",
        format.columns));
  layout.geodetic = want_geo;
  if (!one_axis) {
    layout.index = {*t, *(want_geo ? geo : xyz)[0], *(want_geo ? geo : xyz)[1],
                    *(want_geo ? geo : xyz)[2]};
    layout.role = {header[*t], header[layout.index[1]], header[layout.index[2]],
                   header[layout.index[3]]};
  }

  RecordedTrack track;
  std::optional<std::array<double, 3>> first;
  std::optional<double> t_first; // ISO times count from the first
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty())
      continue;
    const auto fields = fields_of(line);
    if (fields.size() != header.size())
      throw ScenarioError(fmt::format("{}:{}: {} fields, the header has {}", file, line_no,
                                      fields.size(), header.size()));
    double v[4];
    for (int f = 0; f < 4; ++f) {
      if (!layout.used[static_cast<std::size_t>(f)]) { // a one-axis track's other coordinates
        v[f] = 0;
        continue;
      }
      const std::size_t c = layout.index[f];
      const std::string &token = fields[c];
      std::size_t at = 1; // the field's column in the line, for the message
      for (std::size_t i = 0, commas = 0; i < line.size() && commas < c; ++i)
        if (line[i] == ',' && ++commas == c)
          at = i + 2;
      if (f == 0 && format.time_unit == "iso8601") {
        try {
          v[0] = iso8601_seconds(token);
        } catch (const std::invalid_argument &e) {
          throw ScenarioError(fmt::format("{}:{}:{}: {}", file, line_no, at, e.what()));
        }
        if (!t_first)
          t_first = v[0];
        v[0] -= *t_first;
        continue;
      }
      errno = 0;
      char *end = nullptr;
      const double x = std::strtod(token.c_str(), &end);
      if (token.empty() || *end != '\0')
        throw ScenarioError(fmt::format("{}:{}:{}: {} '{}' is not a number", file, line_no, at,
                                        layout.role[f], token));
      if (errno == ERANGE && std::abs(x) > 1)
        throw ScenarioError(fmt::format("{}:{}:{}: {} '{}' is beyond the range of a double", file,
                                        line_no, at, layout.role[f], token));
      if (!std::isfinite(x))
        throw ScenarioError(fmt::format("{}:{}:{}: {} is {}, not a finite number", file, line_no,
                                        at, layout.role[f], token));
      v[f] = f == 0 && format.time_unit == "ms" ? x / 1000.0 : x;
    }
    if (!track.t.empty() && !(v[0] > track.t.back()))
      throw ScenarioError(fmt::format(
          "{}:{}:1: timestamp {} {} the previous one ({}): timestamps must increase", file, line_no,
          v[0], v[0] == track.t.back() ? "duplicates" : "is before", track.t.back()));
    if (layout.geodetic) {
      if (std::abs(v[1]) > 90 || std::abs(v[2]) > 180)
        throw ScenarioError(
            fmt::format("{}:{}: lat {} or lon {} out of range", file, line_no, v[1], v[2]));
      const std::array<double, 3> p{v[1], v[2], v[3]};
      if (!first)
        first = origin ? *origin : p;
      track.position.push_back(geodetic_to_enu(p, *first));
    } else {
      track.position.emplace_back(v[1], v[2], v[3]);
    }
    if (track.position.back().cwiseAbs().maxCoeff() > sim::kMaxLength)
      throw ScenarioError(fmt::format(
          "{}:{}: position ({:.6g}, {:.6g}, {:.6g}) m is beyond +-{:g} m, the largest coordinate "
          "a track may hold",
          file, line_no, track.position.back().x(), track.position.back().y(),
          track.position.back().z(), sim::kMaxLength));
    if (track.t.size() >= static_cast<std::size_t>(kMaxSamples))
      throw ScenarioError(fmt::format("{}:{}: the track has more than {} samples, the most a run "
                                      "takes",
                                      file, line_no, kMaxSamples));
    track.t.push_back(v[0]);
  }
  if (track.t.size() < 2)
    throw ScenarioError(fmt::format("{}: needs at least 2 samples, has {}", file, track.t.size()));
  return track;
}

ResampledTrack resample(const RecordedTrack &track, double dt, double max_gap,
                        std::optional<int> samples) {
  if (!(dt > 0) || !std::isfinite(dt) || !(max_gap > 0) || !std::isfinite(max_gap))
    throw std::invalid_argument(
        fmt::format("resampling interval {} and max gap {} must be positive", dt, max_gap));
  const double t0 = track.t.front();
  // Counted in floating point and bounded before the conversion to int.
  const double count = std::floor((track.t.back() - t0) / dt + 1e-9) + 1;
  if (!samples && !(count <= kMaxSamples))
    throw std::invalid_argument(
        fmt::format("a track of {} s resampled every {} s makes {} samples, "
                    "more than {}",
                    track.t.back() - t0, dt, count, kMaxSamples));
  const int n = samples ? *samples : static_cast<int>(count);
  ResampledTrack out;
  out.t.resize(n);
  out.position = Eigen::MatrixXd::Zero(n, 3);
  out.valid.assign(n, false);
  const double tolerance = 1e-9 * std::max(1.0, std::abs(t0) + n * dt);
  std::size_t j = 0;
  for (int k = 0; k < n; ++k) {
    const double t = sim::sample_time(t0, dt, k);
    out.t[k] = t;
    while (j + 1 < track.t.size() && track.t[j + 1] <= t + tolerance)
      ++j;
    if (std::abs(track.t[j] - t) <= tolerance) {
      out.position.row(k) = track.position[j].transpose();
      out.valid[k] = true;
    } else if (j + 1 < track.t.size() && track.t[j] < t &&
               track.t[j + 1] - track.t[j] <= max_gap + tolerance) {
      const double w = (t - track.t[j]) / (track.t[j + 1] - track.t[j]);
      out.position.row(k) = ((1 - w) * track.position[j] + w * track.position[j + 1]).transpose();
      out.valid[k] = true;
    }
  }
  return out;
}

} // namespace chaostrack::scenarios
