#pragma once
// A position sensor: samples the truth at its own interval and corrupts the
// position with composable noise models, each seeded on its own so that
// changing one model never changes another's draws.
#include "chaostrack/sim/radar.hpp"
#include "chaostrack/sim/simulator.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <vector>

namespace chaostrack::sim {

struct Measurement {
  double t = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero(); // meaningful only if valid
  bool valid = false;
  double arrival = 0.0;              // when it reaches the predictors: t without latency
  std::optional<RadarReading> radar; // a radar's reading, where detected
  // A radar's converted covariance (RadarModel::covariance), where detected.
  std::optional<Eigen::Matrix3d> covariance;
};

struct GaussianNoise {
  Eigen::Vector3d sigma = Eigen::Vector3d::Zero(); // per axis, >= 0
  std::uint64_t seed = 1;
};

// Heavy-tailed errors added on top of the Gaussian noise.
struct OutlierNoise {
  enum class Kind {
    contamination, // with probability `rate` a sample gets N(0, scale^2) per axis
    student_t      // every sample gets scale * t(dof) per axis
  };
  Kind kind = Kind::contamination;
  double rate = 0.0;  // contamination probability in [0, 1]
  double scale = 0.0; // m, >= 0
  double dof = 3.0;   // Student-t degrees of freedom, > 0
  std::uint64_t seed = 2;
};

// Gilbert-style dropouts: from a valid sample, a burst of `burst_length`
// missing samples starts with probability `probability`. The expected missing
// fraction is p L / (1 - p + p L).
struct DropoutModel {
  double probability = 0.0; // in [0, 1)
  int burst_length = 1;     // samples, >= 1
  std::uint64_t seed = 3;
  // The start probability whose expected missing fraction is f (in [0, 1)):
  // f = p L / (1 - p + p L)  <=>  p = f / (L (1 - f) + f).
  static double probability_for(double missing_fraction, int burst_length);
  double missing_fraction() const;
};

struct SensorModel {
  double interval = 0.2; // s; a positive multiple of the truth's sample interval
  Eigen::Vector3d bias = Eigen::Vector3d::Zero(); // constant offset, m
  std::optional<GaussianNoise> gaussian;
  std::optional<OutlierNoise> outliers;
  std::optional<DropoutModel> dropout;
  double quantization = 0.0; // m; 0 = none, else positions are rounded to multiples
  // A radar replaces the Gaussian noise (the two are exclusive): the truth is
  // read in polar coordinates from its site, with its noise, and converted.
  std::optional<RadarModel> radar;
  std::optional<LatencyModel> latency;
  void validate() const;
};

// A seed for stream `stream` of a run seeded with `base` (SplitMix64 of both),
// so that the noise models' streams are distinct and reproducible.
std::uint64_t derive_seed(std::uint64_t base, std::uint64_t stream);
enum NoiseStream : std::uint64_t {
  kGaussianStream = 1,
  kOutlierStream = 2,
  kDropoutStream = 3,
  kTruthStream = 4, // a random truth (the kinematic source)
  kRadarNoiseStream = 5,
  kDetectionStream = 6,
  kLatencyStream = 7,
  kFlightStream = 8,  // a flight varied per run (vary: all)
  kClutterStream = 9, // a sensor's false alarms
  kTargetStream = 10  // the noise of a tracker scenario's second target on
};

// Applies, per valid sample: truth + bias + Gaussian (or the radar's converted
// reading + bias) + outlier, then quantisation; dropouts, and a radar's
// missed detections and coverage, clear the validity flag. Each sample's
// arrival is its time plus the latency's delay.
std::vector<Measurement> sense(const SensorModel &model, const Trajectory &truth);

} // namespace chaostrack::sim
