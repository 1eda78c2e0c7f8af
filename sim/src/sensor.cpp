#include "chaostrack/sim/sensor.hpp"

#include <fmt/format.h>

#include <cmath>
#include <random>
#include <stdexcept>

namespace chaostrack::sim {

double DropoutModel::probability_for(double f, int burst) {
  if (!(f >= 0.0 && f < 1.0) || burst < 1)
    throw std::invalid_argument(fmt::format(
        "dropout missing fraction must be in [0, 1) and burst >= 1, got {} and {}", f, burst));
  return f / (burst * (1.0 - f) + f);
}

double DropoutModel::missing_fraction() const {
  const double pl = probability * burst_length;
  return pl / (1.0 - probability + pl);
}
namespace {

void require(bool ok, const std::string &message) {
  if (!ok)
    throw std::invalid_argument("sensor: " + message);
}

bool finite_nonnegative(double v) { return std::isfinite(v) && v >= 0.0; }

// Indices of the truth samples the sensor sees: every `stride`-th one.
int stride_of(double sensor_interval, const Trajectory &truth) {
  if (truth.size() < 2)
    return 1;
  const double truth_interval = truth.t[1] - truth.t[0];
  const double ratio = sensor_interval / truth_interval;
  const long n = std::lround(ratio);
  require(n >= 1 && std::abs(ratio - static_cast<double>(n)) <= 1e-6 * ratio,
          fmt::format("interval {} s is not a whole multiple of the truth's sample interval {} s",
                      sensor_interval, truth_interval));
  return static_cast<int>(n);
}

} // namespace

std::uint64_t derive_seed(std::uint64_t base, std::uint64_t stream) {
  std::uint64_t z = base + 0x9e3779b97f4a7c15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

void SensorModel::validate() const {
  require(std::isfinite(interval) && interval > 0.0,
          fmt::format("interval must be positive and finite, got {} s", interval));
  require(bias.allFinite(), "bias must be finite");
  require(finite_nonnegative(quantization),
          fmt::format("quantization step must be >= 0, got {}", quantization));
  if (gaussian)
    require(gaussian->sigma.allFinite() && (gaussian->sigma.array() >= 0.0).all(),
            fmt::format("Gaussian sigma must be >= 0 per axis, got ({}, {}, {})",
                        gaussian->sigma[0], gaussian->sigma[1], gaussian->sigma[2]));
  if (outliers) {
    require(finite_nonnegative(outliers->scale),
            fmt::format("outlier scale must be >= 0, got {}", outliers->scale));
    if (outliers->kind == OutlierNoise::Kind::contamination)
      require(std::isfinite(outliers->rate) && outliers->rate >= 0.0 && outliers->rate <= 1.0,
              fmt::format("outlier rate must be in [0, 1], got {}", outliers->rate));
    else
      require(std::isfinite(outliers->dof) && outliers->dof > 0.0,
              fmt::format("Student-t degrees of freedom must be > 0, got {}", outliers->dof));
  }
  if (dropout) {
    require(std::isfinite(dropout->probability) && dropout->probability >= 0.0 &&
                dropout->probability < 1.0,
            fmt::format("dropout probability must be in [0, 1), got {}", dropout->probability));
    require(dropout->burst_length >= 1,
            fmt::format("dropout burst length must be >= 1, got {}", dropout->burst_length));
  }
  if (radar) {
    radar->validate();
    require(!gaussian, "a radar's noise is polar: give the radar's sigmas or a Gaussian sigma, "
                       "not both");
  }
  if (latency)
    latency->validate();
}

namespace {

// The truth's velocity at sample k by central differences (one-sided at the
// ends): O(dt^2), for a radar's range rate whatever the source.
Eigen::Vector3d velocity(const Trajectory &truth, std::size_t k) {
  if (truth.size() < 2)
    return Eigen::Vector3d::Zero();
  const std::size_t a = k == 0 ? 0 : k - 1, b = k + 1 == truth.size() ? k : k + 1;
  return (truth.position(b) - truth.position(a)) / (truth.t[b] - truth.t[a]);
}

// The radar's noisy reading of the truth at sample k, drawn whether or not
// it is detected (so that the streams stay independent of the coverage).
struct RadarDraw {
  RadarReading reading;
  bool detected = false;
};
RadarDraw read_radar(const RadarModel &radar, const Trajectory &truth, std::size_t k,
                     std::mt19937_64 &noise, std::mt19937_64 &detection) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::Vector3d relative = truth.position(k) - radar.site;
  const Polar exact = to_polar(relative);
  RadarDraw d;
  d.reading.polar = {exact.range + radar.range_sigma * normal(noise),
                     exact.azimuth + radar.azimuth_sigma * normal(noise),
                     exact.elevation + radar.elevation_sigma * normal(noise)};
  const double e = normal(noise);
  if (radar.range_rate_sigma) {
    const double rate = exact.range > 0 ? velocity(truth, k).dot(relative) / exact.range : 0.0;
    d.reading.range_rate = rate + *radar.range_rate_sigma * e;
  }
  const double u = unit(detection);
  d.detected = radar.covers(exact) && u < radar.detection_probability;
  return d;
}

} // namespace

std::vector<Measurement> sense(const SensorModel &model, const Trajectory &truth) {
  model.validate();
  const int stride = stride_of(model.interval, truth);
  std::mt19937_64 gauss_rng(model.gaussian ? model.gaussian->seed : 0);
  std::mt19937_64 outlier_rng(model.outliers ? model.outliers->seed : 0);
  std::mt19937_64 dropout_rng(model.dropout ? model.dropout->seed : 0);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::normal_distribution<double> outlier_normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::student_t_distribution<double> student(model.outliers ? model.outliers->dof : 1.0);
  std::mt19937_64 radar_rng(model.radar ? model.radar->noise_seed : 0);
  std::mt19937_64 detection_rng(model.radar ? model.radar->detection_seed : 0);
  std::mt19937_64 latency_rng(model.latency ? model.latency->seed : 0);

  std::vector<Measurement> out;
  out.reserve(truth.size() / stride + 1);
  int burst_left = 0;
  for (std::size_t k = 0; k < truth.size(); k += stride) {
    Measurement m;
    m.t = truth.t[k];
    Eigen::Vector3d p = truth.position(k) + model.bias;
    std::optional<RadarDraw> radar;
    if (model.radar) {
      radar = read_radar(*model.radar, truth, k, radar_rng, detection_rng);
      p = model.radar->site + to_cartesian(radar->reading.polar) + model.bias;
    }
    // Every model draws for every sample, so each one's stream is independent
    // of the others' settings and of dropouts.
    if (model.gaussian)
      for (int a = 0; a < 3; ++a)
        p[a] += model.gaussian->sigma[a] * normal(gauss_rng);
    if (model.outliers) {
      const auto &o = *model.outliers;
      if (o.kind == OutlierNoise::Kind::contamination) {
        const bool hit = unit(outlier_rng) < o.rate;
        for (int a = 0; a < 3; ++a) {
          const double e = o.scale * outlier_normal(outlier_rng);
          if (hit)
            p[a] += e;
        }
      } else {
        for (int a = 0; a < 3; ++a)
          p[a] += o.scale * student(outlier_rng);
      }
    }
    if (model.quantization > 0.0)
      for (int a = 0; a < 3; ++a)
        p[a] = model.quantization * std::round(p[a] / model.quantization);
    m.valid = true;
    if (model.dropout) {
      const double u = unit(dropout_rng);
      if (burst_left == 0 && u < model.dropout->probability)
        burst_left = model.dropout->burst_length;
      if (burst_left > 0) {
        m.valid = false;
        --burst_left;
      }
    }
    if (radar && !radar->detected)
      m.valid = false;
    m.position = m.valid ? p : Eigen::Vector3d::Zero();
    if (radar && m.valid) {
      m.radar = radar->reading;
      if (model.radar->covariance)
        m.covariance =
            converted_covariance(radar->reading.polar, model.radar->range_sigma,
                                 model.radar->azimuth_sigma, model.radar->elevation_sigma);
    }
    m.arrival = m.t;
    if (model.latency) {
      const auto &l = *model.latency;
      const double u = unit(latency_rng);
      const double jitter = l.distribution == LatencyModel::Jitter::uniform
                                ? l.jitter * u
                                : -l.jitter * std::log1p(-u); // Exp(mean jitter), u in [0, 1)
      m.arrival = m.t + l.delay + jitter;
    }
    out.push_back(m);
  }
  return out;
}

} // namespace chaostrack::sim
