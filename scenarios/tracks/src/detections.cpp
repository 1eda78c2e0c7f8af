#include "chaostrack/scenarios/tracks/detections.hpp"

#include "chaostrack/sim/radar.hpp"

#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/sim/csv_output.hpp"

#include <Eigen/Eigenvalues>
#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>

namespace chaostrack::scenarios {
namespace {

std::string lower(std::string s) {
  for (auto &c : s)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const std::string &s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos)
    return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

std::vector<std::string> fields_of(const std::string &line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma == std::string::npos ? comma : comma - start)));
    if (comma == std::string::npos)
      return out;
    start = comma + 1;
  }
}

// A CSV file read row by row, its header's columns found by name.
class Table {
public:
  explicit Table(const std::filesystem::path &path) : file_(path.string()), in_(path) {
    if (!in_)
      throw ScenarioError(fmt::format("{}: cannot open the file", file_));
    std::string line;
    while (std::getline(in_, line) && trim(line).empty())
      ++line_;
    ++line_;
    header_line_ = line_;
    header_ = fields_of(line);
    for (auto &h : header_)
      h = lower(h);
  }
  int header_line() const { return header_line_; }
  std::optional<std::size_t> column(const std::string &name) const {
    const auto it = std::find(header_.begin(), header_.end(), name);
    return it == header_.end() ? std::nullopt : std::optional<std::size_t>(it - header_.begin());
  }
  std::size_t need(const std::string &name, const std::string &what) const {
    if (const auto c = column(name))
      return *c;
    throw ScenarioError(
        fmt::format("{}:{}:1: the header lacks a column {} ({})", file_, header_line_, name, what));
  }
  bool next() {
    std::string line;
    while (std::getline(in_, line)) {
      ++line_;
      if (trim(line).empty())
        continue;
      fields_ = fields_of(line);
      if (fields_.size() != header_.size())
        throw error(fmt::format("{} fields, the header has {}", fields_.size(), header_.size()));
      return true;
    }
    return false;
  }
  const std::string &text(std::size_t c) const { return fields_[c]; }
  double number(std::size_t c) const {
    const std::string &token = fields_[c];
    char *end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (token.empty() || *end != '\0')
      throw error(fmt::format("{} '{}' is not a number", header_[c], token), c);
    if (!std::isfinite(v))
      throw error(fmt::format("{} is {}, not a finite number", header_[c], token), c);
    return v;
  }
  ScenarioError error(const std::string &what, std::optional<std::size_t> c = {}) const {
    return ScenarioError(c ? fmt::format("{}:{}:{}: {}", file_, line_, *c + 1, what)
                           : fmt::format("{}:{}: {}", file_, line_, what));
  }

private:
  std::string file_;
  std::ifstream in_;
  int line_ = 0, header_line_ = 1;
  std::vector<std::string> header_, fields_;
};

const char *const kSix[6] = {"sxx", "sxy", "sxz", "syy", "syz", "szz"};

} // namespace

std::vector<DetectionScan> load_detections_csv(const std::filesystem::path &path,
                                               const std::optional<RadarForm> &radar) {
  Table table(path);
  const std::size_t t = table.need("t", "the time of the scan, s");
  const bool polar = table.column("range") && !table.column("x");
  if (polar && !radar)
    throw ScenarioError(fmt::format("{}:{}:1: range, azimuth and elevation are a radar's: give "
                                    "its site (detections: {{site: [x, y, z]}})",
                                    path.string(), table.header_line()));
  const std::size_t x = table.need(polar ? "range" : "x", "m"),
                    y = table.need(polar ? "azimuth" : "y", polar ? "deg" : "m"),
                    z = table.need(polar ? "elevation" : "z", polar ? "deg" : "m");
  const auto origin = table.column("origin"), sigma = table.column("sigma");
  const std::optional<std::size_t> polar_sigma[3] = {
      table.column("range_sigma"), table.column("azimuth_sigma"), table.column("elevation_sigma")};
  std::optional<std::size_t> six[6];
  int given = 0;
  for (int k = 0; k < 6; ++k)
    given += (six[k] = table.column(kSix[k])) ? 1 : 0;
  if (given != 0 && given != 6)
    throw ScenarioError(fmt::format("{}:{}:1: give all six of sxx, sxy, sxz, syy, syz, szz, or "
                                    "one sigma, or no covariance",
                                    path.string(), table.header_line()));
  std::vector<DetectionScan> scans;
  while (table.next()) {
    const double time = table.number(t);
    if (!scans.empty() && time < scans.back().t)
      throw table.error(fmt::format("time {} is before the previous row's ({}): rows are in time "
                                    "order, a scan's rows at one time",
                                    time, scans.back().t),
                        t);
    if (scans.empty() || time != scans.back().t)
      scans.push_back({time, {}});
    Detection d;
    d.position = {table.number(x), table.number(y), table.number(z)};
    if (origin)
      d.origin = table.text(*origin);
    if (polar) { // about the site; the covariance converted from the polar sigmas
      constexpr double kDeg = sim::kPi / 180;
      const sim::Polar p{d.position[0], d.position[1] * kDeg, d.position[2] * kDeg};
      if (p.range < 0)
        throw table.error(fmt::format("range {} is negative", p.range), x);
      double sd[3] = {radar->range_sigma, radar->azimuth_sigma, radar->elevation_sigma};
      for (int k = 0; k < 3; ++k)
        if (polar_sigma[k] && (sd[k] = table.number(*polar_sigma[k])) < 0)
          throw table.error(fmt::format("a sigma of {} is negative", sd[k]), *polar_sigma[k]);
      d.position = radar->site + sim::to_cartesian(p);
      if (sd[0] > 0 || sd[1] > 0 || sd[2] > 0)
        d.covariance = sim::converted_covariance(p, sd[0], sd[1] * kDeg, sd[2] * kDeg);
    } else if (given == 6) {
      const double v[6] = {table.number(*six[0]), table.number(*six[1]), table.number(*six[2]),
                           table.number(*six[3]), table.number(*six[4]), table.number(*six[5])};
      Eigen::Matrix3d c;
      c << v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5];
      const double scale = c.diagonal().cwiseAbs().maxCoeff();
      const double least = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(c, Eigen::EigenvaluesOnly)
                               .eigenvalues()
                               .minCoeff();
      if (least < -1e-9 * std::max(scale, 1e-300))
        throw table.error(fmt::format("the covariance is not positive semi-definite (its least "
                                      "eigenvalue is {:.3g})",
                                      least),
                          *six[0]);
      d.covariance = c;
    } else if (sigma) {
      const double s = table.number(*sigma);
      if (s < 0)
        throw table.error(fmt::format("sigma {} is negative", s), *sigma);
      d.covariance = Eigen::Matrix3d::Identity() * s * s;
    }
    scans.back().detections.push_back(std::move(d));
  }
  return scans;
}

void write_detections_csv(const std::filesystem::path &path,
                          const std::vector<DetectionScan> &scans) {
  bool any = false, isotropic = true;
  for (const auto &s : scans)
    for (const auto &d : s.detections)
      if (d.covariance) {
        any = true;
        const Eigen::Matrix3d &c = *d.covariance;
        isotropic = isotropic && c.isDiagonal(0) && c(0, 0) == c(1, 1) && c(1, 1) == c(2, 2);
      }
  sim::AtomicOutputFile out(path);
  auto &o = out.stream();
  o << "t,x,y,z,origin" << (!any ? "" : isotropic ? ",sigma" : ",sxx,sxy,sxz,syy,syz,szz") << "\n";
  for (const auto &s : scans)
    for (const auto &d : s.detections) {
      fmt::print(o, "{},{},{},{},{}", s.t, d.position.x(), d.position.y(), d.position.z(),
                 d.origin);
      if (any) {
        const Eigen::Matrix3d c = d.covariance.value_or(Eigen::Matrix3d::Zero());
        if (isotropic)
          fmt::print(o, ",{}", std::sqrt(c(0, 0)));
        else
          fmt::print(o, ",{},{},{},{},{},{}", c(0, 0), c(0, 1), c(0, 2), c(1, 1), c(1, 2), c(2, 2));
      }
      o << "\n";
    }
  out.commit();
}

std::map<std::string, TargetTruth> load_truths_csv(const std::filesystem::path &path) {
  Table table(path);
  const std::size_t t = table.need("t", "s"), target = table.need("target", "a target id");
  const std::size_t x = table.need("x", "m"), y = table.need("y", "m"), z = table.need("z", "m");
  std::map<std::string, TargetTruth> out;
  while (table.next()) {
    const double time = table.number(t);
    const std::string id = table.text(target);
    if (id.empty())
      throw table.error("the target id is empty", target);
    auto &truth = out[id];
    if (!truth.t.empty() && !(time > truth.t.back()))
      throw table.error(fmt::format("target {}'s time {} is not after its previous one ({})", id,
                                    time, truth.t.back()),
                        t);
    truth.t.push_back(time);
    truth.position.emplace_back(table.number(x), table.number(y), table.number(z));
  }
  return out;
}

} // namespace chaostrack::scenarios
