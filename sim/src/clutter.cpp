#include "chaostrack/sim/clutter.hpp"

#include "chaostrack/sim/sensor.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace chaostrack::sim {
void ClutterModel::validate() const {
  if (rate.has_value() == density.has_value())
    throw std::invalid_argument("clutter: give exactly one of rate (per scan) and density");
  if (rate && !(*rate >= 0 && std::isfinite(*rate)))
    throw std::invalid_argument(fmt::format("clutter rate must be finite and >= 0, got {}", *rate));
  if (density && !(*density >= 0 && std::isfinite(*density)))
    throw std::invalid_argument(
        fmt::format("clutter density must be finite and >= 0, got {}", *density));
}

double ClutterModel::mean(double volume) const {
  validate();
  const double m = rate ? *rate : *density * volume;
  if (!(m <= kMaxClutterPerScan))
    throw std::invalid_argument(fmt::format(
        "clutter: {:g} false alarms per scan on average (density {:g} x volume {:g}) is past the "
        "{:g} a scan may hold",
        m, density.value_or(0), volume, kMaxClutterPerScan));
  return m;
}

long poisson_count(double mean, std::mt19937_64 &rng) {
  long total = 0;
  while (mean > 0) {
    const double part = std::min(mean, 500.0);
    mean -= part;
    // Inversion: the smallest k with P(X <= k) >= u.
    const double u = unit_uniform(rng);
    double p = std::exp(-part), cdf = p;
    long k = 0;
    while (cdf < u && p > 0) {
      ++k;
      p *= part / static_cast<double>(k);
      cdf += p;
    }
    total += k;
  }
  return total;
}

double radar_space_volume(const RadarModel &r) {
  if (!std::isfinite(r.max_range))
    throw std::invalid_argument(
        "clutter under a radar needs its max_range: false alarms are uniform in range up to it");
  return r.max_range * 2 * r.azimuth_half_width * (r.max_elevation - r.min_elevation);
}

std::vector<Polar> radar_clutter(const ClutterModel &model, const RadarModel &radar,
                                 std::uint64_t scan) {
  const double mean = model.mean(radar_space_volume(radar));
  std::mt19937_64 rng(derive_seed(model.seed, scan));
  const long n = poisson_count(mean, rng);
  std::vector<Polar> out(static_cast<std::size_t>(n));
  for (auto &p : out) {
    p.range = radar.max_range * unit_uniform(rng);
    p.azimuth = radar.boresight_azimuth + radar.azimuth_half_width * (2 * unit_uniform(rng) - 1);
    p.elevation =
        radar.min_elevation + (radar.max_elevation - radar.min_elevation) * unit_uniform(rng);
  }
  return out;
}

std::vector<Eigen::Vector3d> box_clutter(const ClutterModel &model, const Eigen::Vector3d &lo,
                                         const Eigen::Vector3d &hi, std::uint64_t scan) {
  if (!(lo.allFinite() && hi.allFinite() && (hi.array() >= lo.array()).all()))
    throw std::invalid_argument("clutter: the box's lower corner must be finite and below its "
                                "upper one on every axis");
  const Eigen::Vector3d side = hi - lo;
  const double mean = model.mean(side.prod());
  std::mt19937_64 rng(derive_seed(model.seed, scan));
  const long n = poisson_count(mean, rng);
  std::vector<Eigen::Vector3d> out(static_cast<std::size_t>(n));
  for (auto &x : out)
    for (int a = 0; a < 3; ++a)
      x[a] = lo[a] + side[a] * unit_uniform(rng);
  return out;
}

} // namespace chaostrack::sim
