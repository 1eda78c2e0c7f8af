#include "chaostrack/sim/waypoints.hpp"

#include "chaostrack/sim/maneuver.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace chaostrack::sim {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kInf = std::numeric_limits<double>::infinity();

double wrap(double angle) { return std::remainder(angle, 2 * kPi); } // (-pi, pi]

std::string xyz(const Eigen::Vector3d &p) {
  return fmt::format("({:.6g}, {:.6g}, {:.6g}) m", p.x(), p.y(), p.z());
}
} // namespace

void WaypointRoute::validate() const {
  const auto fail = [](const std::string &what) {
    throw std::invalid_argument(fmt::format("waypoints: {}", what));
  };
  if (points.empty())
    fail("give at least one waypoint, e.g. points: [{x: 500, y: 0, z: 1000}]");
  if (!std::isfinite(max_bank) || !(max_bank > 0.0) || max_bank > 85 * kDeg)
    fail(fmt::format("max_bank {} deg must be in (0, 85] deg", max_bank / kDeg));
  if (!std::isfinite(max_flight_path) || !(max_flight_path > 0.0) || max_flight_path > 85 * kDeg)
    fail(fmt::format("max_gamma {} deg must be in (0, 85] deg", max_flight_path / kDeg));
  if (!std::isfinite(min_speed) || !std::isfinite(max_speed) || !(min_speed > 0.0) ||
      !(min_speed < max_speed))
    fail(fmt::format("need 0 < min_speed < max_speed, got {} and {} m/s", min_speed, max_speed));
  if (!std::isfinite(capture_radius) || !(capture_radius > 0.0))
    fail(fmt::format("capture_radius must be positive, got {} m", capture_radius));
  if (!std::isfinite(time_tolerance) || !(time_tolerance > 0.0))
    fail(fmt::format("time_tolerance must be positive, got {} s", time_tolerance));
  double last_time = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto &w = points[i];
    const auto bad = [&](const std::string &what) {
      fail(fmt::format("waypoint {}: {}", i + 1, what));
    };
    if (!w.position.allFinite())
      bad("its position must be finite");
    if (w.speed && w.time)
      bad("give a speed or a time, not both");
    if (w.speed && (!std::isfinite(*w.speed) || *w.speed < min_speed || *w.speed > max_speed))
      bad(fmt::format("speed {} m/s must be within [min_speed, max_speed] = [{}, {}] m/s", *w.speed,
                      min_speed, max_speed));
    if (w.time) {
      if (!std::isfinite(*w.time) || !(*w.time > last_time) || *w.time > kMaxFlightDuration)
        bad(fmt::format("time {} s must be after the flight's start and the waypoints before "
                        "({} s), and within {} s",
                        *w.time, last_time, kMaxFlightDuration));
      last_time = *w.time;
    }
  }
}

std::string describe(const WaypointPass &p) {
  std::string out = fmt::format("waypoint {} of maneuver {} at {}: {} at t = {:.6g} s, closest "
                                "{:.3g} m",
                                p.number, p.maneuver, xyz(p.position),
                                p.reached ? "reached" : "MISSED, leg ended", p.t, p.distance);
  if (p.time_error)
    out += fmt::format(", {:+.3g} s from its time", *p.time_error);
  return out;
}

void RouteFollower::start(const WaypointRoute &route, std::size_t maneuver, double t,
                          const Eigen::Ref<const Eigen::VectorXd> &x) {
  route_ = &route;
  maneuver_ = maneuver;
  leg_ = 0;
  leg_start_t_ = t;
  leg_start_ = previous_ = x.head<3>();
  closest_ = kInf;
  passes_.clear();
  warnings_.clear();
}

std::string RouteFollower::label(std::size_t leg) const {
  return fmt::format("maneuver {} (waypoints): waypoint {} at {}", maneuver_, leg + 1,
                     xyz(route_->points[leg].position));
}

// Ends the current leg at sample (t, p); the next starts there.
void RouteFollower::end_leg(double t, bool reached, const Eigen::Vector3d &p) {
  const auto &r = *route_;
  const auto &w = r.points[leg_];
  WaypointPass pass{maneuver_, leg_ + 1, w.position, reached, t, closest_, std::nullopt};
  if (w.time)
    pass.time_error = t - *w.time;
  const Eigen::Vector3d leg = w.position - leg_start_;
  if (!reached && t - leg_start_t_ >= kMaxGoalDuration * (1 - 1e-12)) {
    warnings_.push_back(fmt::format("{} not reached within {} s (closest {:.3g} m)", label(leg_),
                                    kMaxGoalDuration, closest_));
  } else if (!reached) {
    const double dz = w.position.z() - p.z();
    warnings_.push_back(fmt::format(
        "{} missed: passed {:.3g} m {} it at t = {:.6g} s (closest {:.3g} m); the leg needs a "
        "flight-path angle of {:.3g} deg, max_gamma is {:.3g} deg",
        label(leg_), std::abs(dz), dz > 0 ? "below" : "above", t, closest_,
        std::atan2(std::abs(leg.z()), leg.head<2>().norm()) / kDeg, r.max_flight_path / kDeg));
  } else if (pass.time_error && std::abs(*pass.time_error) > r.time_tolerance) {
    warnings_.push_back(fmt::format(
        "{} reached at t = {:.6g} s, {:.3g} s {} its time {:.6g} s (the leg needs {:.3g} m/s; "
        "speeds are within [{}, {}] m/s)",
        label(leg_), t, std::abs(*pass.time_error), *pass.time_error > 0 ? "after" : "before",
        *w.time, leg.norm() / std::max(*w.time - leg_start_t_, 1e-9), r.min_speed, r.max_speed));
  }
  passes_.push_back(pass);
  ++leg_;
  leg_start_t_ = t;
  leg_start_ = previous_ = p;
  closest_ = kInf;
}

bool RouteFollower::advance(double t, const Eigen::Ref<const Eigen::VectorXd> &x) {
  const auto &r = *route_;
  const Eigen::Vector3d p = x.head<3>();
  const Eigen::Vector2d heading(std::cos(x[5]), std::sin(x[5]));
  while (leg_ < r.points.size()) {
    const Eigen::Vector3d &w = r.points[leg_].position;
    // Closest approach on the chord from the sample before: the samples may
    // straddle the waypoint.
    const Eigen::Vector3d chord = p - previous_;
    const double len2 = chord.squaredNorm();
    const double u = len2 > 0 ? std::clamp((w - previous_).dot(chord) / len2, 0.0, 1.0) : 0.0;
    closest_ = std::min(closest_, (previous_ + u * chord - w).norm());
    const Eigen::Vector2d rel = (w - p).head<2>();
    const bool over = rel.dot(heading) <= 0 &&
                      std::abs(rel.x() * heading.y() - rel.y() * heading.x()) <= r.capture_radius;
    if (closest_ <= r.capture_radius)
      end_leg(t, true, p);
    else if (over || t - leg_start_t_ >= kMaxGoalDuration * (1 - 1e-12))
      end_leg(t, false, p);
    else
      break;
  }
  previous_ = p;
  return leg_ >= r.points.size();
}

void RouteFollower::abandon(double t, const std::string &why) {
  if (!route_ || leg_ >= route_->points.size())
    return;
  const std::size_t first = leg_ + 1, last = route_->points.size();
  warnings_.push_back(
      fmt::format("maneuver {} (waypoints) {} at t = {:.6g} s: waypoint{} {} not "
                  "reached",
                  maneuver_, why, t, first == last ? "" : "s",
                  first == last ? fmt::format("{}", first) : fmt::format("{}-{}", first, last)));
  for (std::size_t i = leg_; i < last; ++i) {
    const auto &w = route_->points[i];
    passes_.push_back({maneuver_, i + 1, w.position, false, t,
                       i == leg_ ? closest_ : (w.position - previous_).norm(), std::nullopt});
  }
  leg_ = last;
}

UavControl RouteFollower::control(const GuidanceLaw &law, double t,
                                  const Eigen::Ref<const Eigen::VectorXd> &x, double g) const {
  const auto &r = *route_;
  const Waypoint &w = r.points[std::min(leg_, r.points.size() - 1)];
  const double v = x[3], theta = x[4], ct = std::cos(theta);
  const Eigen::Vector3d d = w.position - x.head<3>();
  const double dh = d.head<2>().norm();
  const double eta = wrap(std::atan2(d.y(), d.x()) - x[5]);
  const double s = std::abs(std::sin(eta));
  const double rate_limit = g * std::tan(r.max_bank) / v; // psi' at the bank limit
  const double radius = v * ct / rate_limit;              // the tightest turn
  double turn_rate = 0.0, path = dh;
  if (dh > 1e-9 && dh >= 2 * s * radius) { // the arc fits (else: extend, wings level)
    if (std::abs(eta) <= kPi / 2) {
      turn_rate = 2 * v * ct * std::sin(eta) / dh;
      path = s > 1e-12 ? dh * std::abs(eta) / s : dh; // the arc's length
    } else {
      turn_rate = eta >= 0 ? rate_limit : -rate_limit;
    }
  }
  GuidedManeuver m;
  m.name = "waypoints";
  m.flight_path_angle = std::clamp(std::atan2(d.z(), path), -r.max_flight_path, r.max_flight_path);
  m.speed = w.speed;
  if (w.time) {
    const double left = *w.time - t;
    // Arrive at the capture radius, where the waypoint counts as reached, at its time.
    const double to_go = std::max(std::hypot(path, d.z()) - r.capture_radius, 0.0);
    // No faster than the arc allows (R = 0.8 rho at the bank limit): a
    // late aircraft that sped up would fly past the turn and lose more time.
    double fastest = r.max_speed;
    if (s > 1e-9 && dh > 1e-9)
      fastest = std::sqrt(0.8 * dh / (2 * s) * g * std::tan(r.max_bank) / ct);
    fastest = std::clamp(fastest, r.min_speed, r.max_speed);
    m.speed = left > 0 ? std::clamp(to_go / left, r.min_speed, fastest) : fastest;
  }
  // The bank that gives the turn rate at the climb rate the law will command.
  const double climb_rate = std::clamp(law.k_theta * (*m.flight_path_angle - theta),
                                       -law.max_climb_rate, law.max_climb_rate);
  const double lateral = turn_rate * v * ct / g; // T sin(phi)
  const double normal = ct + v * climb_rate / g; // T cos(phi)
  m.bank = std::clamp(std::atan2(lateral, std::max(normal, 1e-3)), -r.max_bank, r.max_bank);
  return law.control(m, x, g);
}

} // namespace chaostrack::sim
