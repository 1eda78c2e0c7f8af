#pragma once
// A radar-like sensor: range, azimuth and elevation from a fixed
// site, each with its own Gaussian noise, optionally the range rate; a
// detection probability, a maximum range and a field of view. Predictors
// get the measurement converted to Cartesian, and optionally its linearised
// covariance J diag(sr^2, sa^2, se^2) J^T (Bar-Shalom, Willett & Tian,
// "Tracking and Data Fusion", sec. 9.1: the standard conversion), J the
// Jacobian of to_cartesian at the measured polar point.
//
// Angles: azimuth from the x axis towards y, elevation above the x-y plane;
// both in radians.
#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <optional>

namespace chaostrack::sim {

struct Polar {
  double range = 0, azimuth = 0, elevation = 0;
};
Polar to_polar(const Eigen::Vector3d &relative);
Eigen::Vector3d to_cartesian(const Polar &p);
// d(x, y, z) / d(range, azimuth, elevation) at p.
Eigen::Matrix3d conversion_jacobian(const Polar &p);
Eigen::Matrix3d converted_covariance(const Polar &measured, double range_sigma,
                                     double azimuth_sigma, double elevation_sigma);

constexpr double kPi = 3.14159265358979323846;

struct RadarModel {
  Eigen::Vector3d site = Eigen::Vector3d::Zero(); // m, in the truth's frame
  double range_sigma = 0;                         // m, >= 0
  double azimuth_sigma = 0, elevation_sigma = 0;  // rad, >= 0
  std::optional<double> range_rate_sigma;         // m/s; given: the range rate is measured
  double detection_probability = 1;               // in [0, 1], inside the coverage
  double max_range = std::numeric_limits<double>::infinity(); // m, > 0
  // Field of view: |azimuth - boresight| <= half width, elevation in [min, max].
  double boresight_azimuth = 0, azimuth_half_width = kPi; // rad
  double min_elevation = -kPi / 2, max_elevation = kPi / 2;
  bool covariance = false; // also state each measurement's converted covariance
  std::uint64_t noise_seed = 5, detection_seed = 6;
  void validate() const; // throws std::invalid_argument naming the field and value
  // Whether a target at `relative` to the site is inside the range and field of view.
  bool covers(const Polar &truth) const;
};

// What the radar read (noisy), for the outputs.
struct RadarReading {
  Polar polar;
  std::optional<double> range_rate; // m/s
};

// Latency: a measurement taken at t arrives at t + delay + jitter, the
// jitter drawn per sample (uniform on [0, jitter], or exponential of mean
// jitter), so measurements can arrive out of order.
struct LatencyModel {
  enum class Jitter { uniform, exponential };
  double delay = 0, jitter = 0; // s, >= 0
  Jitter distribution = Jitter::uniform;
  std::uint64_t seed = 7;
  void validate() const;
};

} // namespace chaostrack::sim
