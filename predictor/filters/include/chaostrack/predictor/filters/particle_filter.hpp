#pragma once
// Room filters: the reference predictors a tracking engineer uses (persistence, Kalman, IMM).
// The bootstrap particle filter (Gordon, Salmond and Smith 1993) on a radar's
// own readings: particles of the constant-velocity state [p v] drawn through
// the white-noise-acceleration model (cv-kalman's), weighed by the Gaussian
// likelihood of the range, azimuth, elevation (and range rate) with the
// radar's sigmas; where a sample has no raw reading, by the converted point's
// Gaussian. Resampled systematically (Kitagawa 1996) when the effective
// sample size 1 / sum w^2 falls below resample_threshold x particles, then
// roughened (jittered in proportion to the particles' spread). Its
// prediction and covariance are the particles' weighted mean and covariance,
// carried ahead by the model (exact for its linear model). Started from its
// first two measurements as the radar filters are, drawn from that Gaussian.
#include "chaostrack/predictor/filters/radar_filter.hpp"
#include "chaostrack/predictor/parameter_table.hpp"
#include "chaostrack/predictor/predictor.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <random>
#include <utility>
#include <vector>

namespace chaostrack::predictor {

struct ParticleFilterParameters {
  int particles = 2000;
  double resample_threshold = 0.5;
  double roughening = 0.2;
  double process_noise = 1.0;     // m/s^2
  double measurement_noise = 1.0; // m
  bool range_rate = true;
  std::uint64_t seed = 1;
  static const ParameterTable<ParticleFilterParameters> &parameters();
};

class ParticleFilter final : public Predictor {
public:
  using Particles = Eigen::Matrix<double, 6, Eigen::Dynamic>;
  explicit ParticleFilter(ParticleFilterParameters parameters = {});
  int dimension() const override { return 3; }
  Counters counters() const override;
  const Eigen::VectorXd *step(double t, const Eigen::Ref<const Eigen::VectorXd> &observation,
                              bool valid, double t_next) override;
  const Eigen::MatrixXd *covariance() const override {
    return initialised_ ? &covariance_ : nullptr;
  }
  bool forecast(const std::vector<double> &times, Forecast &out) override;
  bool set_measurement_covariance(const Eigen::Ref<const Eigen::MatrixXd> &R) override;
  bool takes_raw_readings() const override { return true; }
  bool set_raw_reading(const RawReading &reading) override;
  const Eigen::VectorXd *estimate() const override;
  // Whether the setters above would take these (for re-filtering, without a copy).
  bool accepts_measurement_covariance(const Eigen::Ref<const Eigen::MatrixXd> &R) const {
    return PendingMeasurement::accepts(R);
  }
  bool accepts_raw_reading(const RawReading &reading) const { return weighable(reading); }

  const Particles &particles() const { return x_; }
  const Eigen::VectorXd &weights() const { return w_; }
  // The weighted mean and covariance of the particles.
  std::pair<Eigen::Matrix<double, 6, 1>, Eigen::Matrix<double, 6, 6>> moments() const;

private:
  void propagate(double dt);
  void weigh(const Eigen::Vector3d &z);
  void resample();

  ParticleFilterParameters p_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  bool initialised_ = false;
  double t_ = 0, dt_next_ = 0;
  Particles x_;
  Eigen::VectorXd w_;
  PendingMeasurement next_;
  std::vector<TimedPoint> first_;
  long updates_ = 0, resamples_ = 0, coasts_ = 0;
  Eigen::VectorXd prediction_ = Eigen::VectorXd::Zero(3);
  Eigen::MatrixXd covariance_ = Eigen::MatrixXd::Zero(3, 3);
  mutable Eigen::VectorXd estimate_ = Eigen::VectorXd::Zero(3);
};

} // namespace chaostrack::predictor
