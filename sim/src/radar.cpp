#include "chaostrack/sim/radar.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace chaostrack::sim {
namespace {

void require(bool ok, const std::string &message) {
  if (!ok)
    throw std::invalid_argument("sensor: " + message);
}

bool finite_nonnegative(double v) { return std::isfinite(v) && v >= 0.0; }

// The angle a - b wrapped into [-pi, pi].
double angle_difference(double a, double b) { return std::remainder(a - b, 2.0 * kPi); }

} // namespace

Polar to_polar(const Eigen::Vector3d &r) {
  const double ground = std::hypot(r.x(), r.y());
  return {r.norm(), std::atan2(r.y(), r.x()), std::atan2(r.z(), ground)};
}

Eigen::Vector3d to_cartesian(const Polar &p) {
  const double ce = std::cos(p.elevation), se = std::sin(p.elevation);
  const double ca = std::cos(p.azimuth), sa = std::sin(p.azimuth);
  return {p.range * ce * ca, p.range * ce * sa, p.range * se};
}

Eigen::Matrix3d conversion_jacobian(const Polar &p) {
  const double ce = std::cos(p.elevation), se = std::sin(p.elevation);
  const double ca = std::cos(p.azimuth), sa = std::sin(p.azimuth);
  const double r = p.range;
  Eigen::Matrix3d J;
  J << ce * ca, -r * ce * sa, -r * se * ca, //
      ce * sa, r * ce * ca, -r * se * sa,   //
      se, 0.0, r * ce;
  return J;
}

Eigen::Matrix3d converted_covariance(const Polar &measured, double range_sigma,
                                     double azimuth_sigma, double elevation_sigma) {
  const Eigen::Matrix3d J = conversion_jacobian(measured);
  const Eigen::Vector3d s(range_sigma * range_sigma, azimuth_sigma * azimuth_sigma,
                          elevation_sigma * elevation_sigma);
  return J * s.asDiagonal() * J.transpose();
}

void RadarModel::validate() const {
  require(site.allFinite(), "radar site must be finite");
  require(finite_nonnegative(range_sigma),
          fmt::format("radar range sigma must be >= 0, got {} m", range_sigma));
  require(finite_nonnegative(azimuth_sigma) && finite_nonnegative(elevation_sigma),
          fmt::format("radar angle sigmas must be >= 0, got azimuth {} and elevation {} rad",
                      azimuth_sigma, elevation_sigma));
  if (range_rate_sigma)
    require(finite_nonnegative(*range_rate_sigma),
            fmt::format("radar range-rate sigma must be >= 0, got {} m/s", *range_rate_sigma));
  require(
      std::isfinite(detection_probability) && detection_probability >= 0.0 &&
          detection_probability <= 1.0,
      fmt::format("radar detection probability must be in [0, 1], got {}", detection_probability));
  require(max_range > 0.0 && !std::isnan(max_range),
          fmt::format("radar max range must be > 0, got {} m", max_range));
  require(
      std::isfinite(boresight_azimuth) && azimuth_half_width > 0.0 && azimuth_half_width <= kPi,
      fmt::format("radar azimuth half width must be in (0, pi], got {} rad", azimuth_half_width));
  require(
      min_elevation >= -kPi / 2 && max_elevation <= kPi / 2 && min_elevation < max_elevation,
      fmt::format("radar elevation limits must satisfy -pi/2 <= min < max <= pi/2, got [{}, {}] "
                  "rad",
                  min_elevation, max_elevation));
}

bool RadarModel::covers(const Polar &p) const {
  return p.range <= max_range &&
         std::abs(angle_difference(p.azimuth, boresight_azimuth)) <= azimuth_half_width &&
         p.elevation >= min_elevation && p.elevation <= max_elevation;
}

void LatencyModel::validate() const {
  require(finite_nonnegative(delay) && finite_nonnegative(jitter),
          fmt::format("latency delay and jitter must be >= 0, got {} and {} s", delay, jitter));
}

} // namespace chaostrack::sim
