#pragma once
// A sensor's false alarms (clutter): per scan a Poisson number of
// detections, each uniform over the sensor's measurement space, as a
// radar's false alarms are (Bar-Shalom, Willett and Tian, "Tracking and
// Data Fusion", sec. 3.4: Poisson in number, uniform in the gate's volume).
// For a radar, uniform in range, azimuth and elevation within its coverage;
// for a position sensor, uniform in a box. Scan k draws from its own stream,
// derive_seed(seed, k): the same seed gives the same clutter bit for bit,
// whatever the other scans.
#include "chaostrack/sim/radar.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <random>
#include <vector>

namespace chaostrack::sim {

// The most false alarms a scan may hold: beyond, a run's detections alone
// would pass a gigabyte.
inline constexpr double kMaxClutterPerScan = 1e6;

struct ClutterModel {
  // Exactly one of: the mean number per scan, or the number per unit of the
  // measurement space's volume (radar: m rad^2 of range x azimuth x
  // elevation; a box: m^3), the mean then that density times the volume.
  std::optional<double> rate, density;
  std::uint64_t seed = 9;
  void validate() const; // throws std::invalid_argument naming the field and value
  // The mean per scan over a space of `volume`; throws past kMaxClutterPerScan.
  double mean(double volume) const;
};

// Uniform on [0, 1) from the top 53 bits of one draw: the same numbers on
// every standard library (std::uniform_real_distribution's are not specified).
inline double unit_uniform(std::mt19937_64 &rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// A Poisson count of mean `mean` from `rng`, by inversion of its CDF on
// uniforms taken from the top 53 bits (portable: std::poisson_distribution's
// numbers differ between standard libraries); means above 500 as a sum of
// counts of mean at most 500 (Poisson counts add), so exp(-mean) never
// underflows.
long poisson_count(double mean, std::mt19937_64 &rng);

// The radar's measurement space: range [0, max_range] (finite), azimuth
// boresight +- half width, elevation [min, max]; its volume in m rad^2.
double radar_space_volume(const RadarModel &radar);
// Scan `scan`'s false alarms of `radar`, as polar readings about its site.
std::vector<Polar> radar_clutter(const ClutterModel &model, const RadarModel &radar,
                                 std::uint64_t scan);
// Scan `scan`'s false alarms uniform in the box [lo, hi] (lo <= hi per axis).
std::vector<Eigen::Vector3d> box_clutter(const ClutterModel &model, const Eigen::Vector3d &lo,
                                         const Eigen::Vector3d &hi, std::uint64_t scan);

} // namespace chaostrack::sim
