#include "chaostrack/scenarios/tracks/flight_logs.hpp"

#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/sim/units.hpp"

#include <fmt/format.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace chaostrack::scenarios {

IgcAltitude parse_igc_altitude(const std::string &name) {
  if (name == "gps")
    return IgcAltitude::gps;
  if (name == "pressure")
    return IgcAltitude::pressure;
  throw std::invalid_argument(
      fmt::format("altitude '{}' is not gps or pressure (an IGC B record holds both)", name));
}

namespace {

// Appends a fix, with the checks every track reader makes.
void add_fix(RecordedTrack &track, double t, const std::string &time, double previous_t,
             std::string &previous_time, const std::array<double, 3> &geodetic,
             std::optional<std::array<double, 3>> &origin, const std::string &where) {
  if (!track.t.empty() && !(t > previous_t))
    throw ScenarioError(fmt::format("{}: time {} {} the previous fix's ({}): times must increase",
                                    where, time, t == previous_t ? "repeats" : "is before",
                                    previous_time));
  previous_time = time;
  if (!origin)
    origin = geodetic;
  track.position.push_back(geodetic_to_enu(geodetic, *origin));
  if (track.position.back().cwiseAbs().maxCoeff() > sim::kMaxLength)
    throw ScenarioError(
        fmt::format("{}: the fix is more than {:g} m from the origin", where, sim::kMaxLength));
  if (track.t.size() >= static_cast<std::size_t>(kMaxSamples))
    throw ScenarioError(fmt::format("{}: the track has more than {} fixes, the most a run takes",
                                    where, kMaxSamples));
  track.t.push_back(t);
}

// The digits line[from, from + n) as a number, or a ScenarioError at that column.
long digits(const std::string &line, std::size_t from, std::size_t n, const char *what,
            const std::string &where, bool sign = false) {
  long value = 0;
  bool negative = false;
  for (std::size_t i = from; i < from + n; ++i) {
    const char c = line[i];
    if (sign && i == from && c == '-') {
      negative = true;
      continue;
    }
    if (!std::isdigit(static_cast<unsigned char>(c)))
      throw ScenarioError(fmt::format("{}:{}: {} '{}' is not {} digits", where, from + 1, what,
                                      line.substr(from, n), n));
    value = value * 10 + (c - '0');
  }
  return negative ? -value : value;
}

} // namespace

RecordedTrack load_track_igc(const std::filesystem::path &path, IgcAltitude altitude,
                             const std::optional<std::array<double, 3>> &origin) {
  const std::string file = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw ScenarioError(fmt::format("{}: cannot open the IGC file", file));
  RecordedTrack track;
  std::optional<std::array<double, 3>> first = origin;
  std::string line;
  long line_no = 0, previous_day_seconds = -1, day = 0;
  std::string previous_time;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r')
      line.pop_back();
    if (line.empty() || line[0] != 'B')
      continue;
    const std::string where = fmt::format("{}:{}", file, line_no);
    if (line.size() < 35)
      throw ScenarioError(fmt::format("{}:1: B record of {} characters; it needs 35 (B, HHMMSS, "
                                      "DDMMmmmN, DDDMMmmmE, A or V, pressure and GPS altitude)",
                                      where, line.size()));
    const long hh = digits(line, 1, 2, "hours", where), mm = digits(line, 3, 2, "minutes", where),
               ss = digits(line, 5, 2, "seconds", where);
    if (hh > 23 || mm > 59 || ss > 59)
      throw ScenarioError(
          fmt::format("{}:2: time {} is not a time of day", where, line.substr(1, 6)));
    const long lat_deg = digits(line, 7, 2, "latitude degrees", where),
               lat_min = digits(line, 9, 5, "latitude minutes", where),
               lon_deg = digits(line, 15, 3, "longitude degrees", where),
               lon_min = digits(line, 18, 5, "longitude minutes", where);
    const char ns = line[14], ew = line[23], validity = line[24];
    if ((ns != 'N' && ns != 'S') || (ew != 'E' && ew != 'W'))
      throw ScenarioError(fmt::format(
          "{}:{}: hemisphere '{}' is not {}", where, ns != 'N' && ns != 'S' ? 15 : 24,
          ns != 'N' && ns != 'S' ? ns : ew, ns != 'N' && ns != 'S' ? "N or S" : "E or W"));
    if (validity != 'A' && validity != 'V')
      throw ScenarioError(fmt::format("{}:25: fix validity '{}' is not A (3-D) or V (2-D or none)",
                                      where, validity));
    const long pressure = digits(line, 25, 5, "pressure altitude", where, true),
               gps = digits(line, 30, 5, "GPS altitude", where, true);
    const double lat = (lat_deg + lat_min / 60000.0) * (ns == 'S' ? -1 : 1);
    const double lon = (lon_deg + lon_min / 60000.0) * (ew == 'W' ? -1 : 1);
    if (lat_min >= 60000 || lon_min >= 60000 || std::abs(lat) > 90 || std::abs(lon) > 180)
      throw ScenarioError(fmt::format("{}:8: position {} {} is not a latitude and longitude", where,
                                      line.substr(7, 8), line.substr(15, 9)));
    const long seconds = hh * 3600 + mm * 60 + ss;
    if (previous_day_seconds >= 0 && seconds < previous_day_seconds)
      ++day; // past UTC midnight
    previous_day_seconds = seconds;
    if (validity == 'V')
      continue; // no 3-D fix: missing
    const double t = static_cast<double>(day * 86400 + seconds);
    const double alt = static_cast<double>(altitude == IgcAltitude::gps ? gps : pressure);
    add_fix(track, t, line.substr(1, 2) + ":" + line.substr(3, 2) + ":" + line.substr(5, 2),
            track.t.empty() ? 0.0 : track.t.back(), previous_time, {lat, lon, alt}, first, where);
  }
  if (track.t.size() < 2)
    throw ScenarioError(
        fmt::format("{}: needs at least 2 valid B records (fixes), has {}", file, track.t.size()));
  const double t0 = track.t.front();
  for (double &t : track.t)
    t -= t0;
  return track;
}

namespace {

constexpr std::uintmax_t kMaxGpxBytes = 1ull << 30;

// The text of <tag>...</tag> inside body, or nullopt.
std::optional<std::string> child(const std::string &body, const std::string &tag) {
  const auto open = body.find("<" + tag);
  if (open == std::string::npos)
    return std::nullopt;
  const auto start = body.find('>', open);
  const auto close = body.find("</" + tag + ">", start);
  if (start == std::string::npos || close == std::string::npos)
    return std::nullopt;
  std::string text = body.substr(start + 1, close - start - 1);
  const auto b = text.find_first_not_of(" \t\r\n");
  if (b == std::string::npos)
    return std::string();
  return text.substr(b, text.find_last_not_of(" \t\r\n") - b + 1);
}

// The value of attribute `name` in a start tag, or nullopt.
std::optional<std::string> attribute(const std::string &tag, const std::string &name) {
  for (std::size_t at = tag.find(name); at != std::string::npos; at = tag.find(name, at + 1)) {
    if (at > 0 && !std::isspace(static_cast<unsigned char>(tag[at - 1])))
      continue;
    std::size_t i = at + name.size();
    while (i < tag.size() && std::isspace(static_cast<unsigned char>(tag[i])))
      ++i;
    if (i >= tag.size() || tag[i] != '=')
      continue;
    ++i;
    while (i < tag.size() && std::isspace(static_cast<unsigned char>(tag[i])))
      ++i;
    if (i >= tag.size() || (tag[i] != '"' && tag[i] != '\''))
      return std::nullopt;
    const auto end = tag.find(tag[i], i + 1);
    if (end == std::string::npos)
      return std::nullopt;
    return tag.substr(i + 1, end - i - 1);
  }
  return std::nullopt;
}

double number(const std::optional<std::string> &text, const char *what, const std::string &where) {
  if (!text)
    throw ScenarioError(fmt::format("{}: the track point has no {}", where, what));
  errno = 0;
  char *end = nullptr;
  const double v = std::strtod(text->c_str(), &end);
  if (text->empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
    throw ScenarioError(fmt::format("{}: {} '{}' is not a finite number", where, what, *text));
  return v;
}

} // namespace

RecordedTrack load_track_gpx(const std::filesystem::path &path,
                             const std::optional<std::array<double, 3>> &origin) {
  const std::string file = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw ScenarioError(fmt::format("{}: cannot open the GPX file", file));
  std::error_code size_error;
  const auto size = std::filesystem::file_size(path, size_error);
  if (!size_error && size > kMaxGpxBytes)
    throw ScenarioError(
        fmt::format("{}: {} bytes, more than the 1 GiB a GPX track may have", file, size));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  RecordedTrack track;
  std::optional<std::array<double, 3>> first = origin;
  std::optional<double> t_first;
  std::string previous_time;
  std::size_t pos = 0, line = 1, counted = 0;
  const auto line_at = [&](std::size_t at) { // lines counted incrementally: O(n) overall
    for (; counted < at; ++counted)
      line += text[counted] == '\n';
    return line;
  };
  while ((pos = text.find('<', pos)) != std::string::npos) {
    if (text.compare(pos, 4, "<!--") == 0) { // a comment: skipped whole
      const auto end = text.find("-->", pos + 4);
      if (end == std::string::npos)
        throw ScenarioError(fmt::format("{}:{}: a comment that never ends", file, line_at(pos)));
      pos = end + 3;
      continue;
    }
    const bool point = text.compare(pos, 6, "<trkpt") == 0 && pos + 6 < text.size() &&
                       (std::isspace(static_cast<unsigned char>(text[pos + 6])) ||
                        text[pos + 6] == '>' || text[pos + 6] == '/');
    if (!point) {
      ++pos;
      continue;
    }
    const std::string where = fmt::format("{}:{}", file, line_at(pos));
    const auto tag_end = text.find('>', pos);
    if (tag_end == std::string::npos)
      throw ScenarioError(fmt::format("{}: a <trkpt> tag that never closes", where));
    const std::string tag = text.substr(pos, tag_end - pos);
    if (!tag.empty() && tag.back() == '/')
      throw ScenarioError(fmt::format("{}: a track point without <time> and <ele>", where));
    const auto close = text.find("</trkpt>", tag_end);
    if (close == std::string::npos)
      throw ScenarioError(fmt::format("{}: a <trkpt> without </trkpt>", where));
    const std::string body = text.substr(tag_end + 1, close - tag_end - 1);
    if (body.find("<![CDATA[") != std::string::npos)
      throw ScenarioError(fmt::format("{}: CDATA in a track point is not read", where));
    const double lat = number(attribute(tag, "lat"), "lat", where);
    const double lon = number(attribute(tag, "lon"), "lon", where);
    if (std::abs(lat) > 90 || std::abs(lon) > 180)
      throw ScenarioError(fmt::format("{}: lat {} or lon {} out of range", where, lat, lon));
    const double ele = number(child(body, "ele"), "<ele>", where);
    const auto time = child(body, "time");
    if (!time)
      throw ScenarioError(fmt::format("{}: the track point has no <time>", where));
    double t = 0;
    try {
      t = iso8601_seconds(*time);
    } catch (const std::invalid_argument &e) {
      throw ScenarioError(fmt::format("{}: <time>: {}", where, e.what()));
    }
    if (!t_first)
      t_first = t;
    add_fix(track, t - *t_first, *time, track.t.empty() ? 0.0 : track.t.back(), previous_time,
            {lat, lon, ele}, first, where);
    pos = close + 8;
  }
  if (track.t.size() < 2)
    throw ScenarioError(
        fmt::format("{}: needs at least 2 track points (<trkpt>), has {}", file, track.t.size()));
  return track;
}

} // namespace chaostrack::scenarios
