#pragma once
// Room filters: the reference predictors a tracking engineer uses (persistence, Kalman, IMM).
// A constant-velocity extended Kalman filter on a radar's own readings:
// the state [p, v] in 3-D with the discrete white-noise acceleration model
// per axis (cv-kalman's, Bar-Shalom, Li and Kirubarajan 2001, sec. 6.3.2),
// measured as range, azimuth and elevation about the radar's site, and the
// range rate where the radar reads it (Bar-Shalom et al., sec. 10.3: the EKF
// with the measurement function's Jacobian at the prediction). The azimuth
// innovation is wrapped to (-pi, pi]. `measurement: converted` ignores the
// raw readings and updates on the converted point with its full 3 x 3
// covariance: the converted-measurement Kalman filter on the same model,
// the filter the raw one is to be compared with. Where a sample has no raw
// reading the converted point is taken (its covariance the sensor's, else
// measurement_noise^2 I). Started from its first two measurements (their
// positions and the difference of them, P from their covariances).
#include "chaostrack/predictor/parameter_table.hpp"
#include "chaostrack/predictor/predictor.hpp"

#include <Eigen/Core>

#include <optional>
#include <utility>
#include <vector>

namespace chaostrack::predictor {

struct PolarEkfParameters {
  double process_noise = 1.0;     // acceleration std per step, m/s^2
  double measurement_noise = 1.0; // m: the converted point's std where nothing states one
  bool polar = true;              // measurement: polar (the raw readings) | converted
  bool range_rate = true;         // use the range rate where the radar reads it
  static const ParameterTable<PolarEkfParameters> &parameters();
};

class PolarEkf final : public Predictor {
public:
  using State = Eigen::Matrix<double, 6, 1>;
  using StateCov = Eigen::Matrix<double, 6, 6>;
  explicit PolarEkf(PolarEkfParameters parameters = {});
  int dimension() const override { return 3; }
  Counters counters() const override;
  const Eigen::VectorXd *step(double t, const Eigen::Ref<const Eigen::VectorXd> &observation,
                              bool valid, double t_next) override;
  const Eigen::MatrixXd *covariance() const override {
    return initialised_ ? &covariance_ : nullptr;
  }
  bool forecast(const std::vector<double> &times, Forecast &out) override;
  bool set_measurement_covariance(const Eigen::Ref<const Eigen::MatrixXd> &R) override;
  bool takes_raw_readings() const override { return p_.polar; }
  bool set_raw_reading(const RawReading &reading) override;
  const Eigen::VectorXd *estimate() const override;

  const State &state() const { return x_; }
  const StateCov &state_covariance() const { return P_; }
  // The reading (range, azimuth, elevation[, range rate]) of state x from
  // `site`, and its Jacobian (for tests).
  static Eigen::VectorXd measure(const State &x, const Eigen::Vector3d &site, bool range_rate);
  static Eigen::MatrixXd jacobian(const State &x, const Eigen::Vector3d &site, bool range_rate);

private:
  void predict_to(double t);
  void update_polar(const RawReading &r);
  void update_converted(const Eigen::Vector3d &z, const Eigen::Matrix3d &R);
  // The next measurement's position and covariance, converted from its raw
  // reading where there is one.
  std::pair<Eigen::Vector3d, Eigen::Matrix3d> point(const Eigen::Vector3d &z) const;

  PolarEkfParameters p_;
  bool initialised_ = false;
  double t_ = 0, dt_next_ = 0;
  State x_ = State::Zero();
  StateCov P_ = StateCov::Zero();
  std::optional<RawReading> next_raw_;
  std::optional<Eigen::Matrix3d> next_R_;
  std::vector<std::pair<double, std::pair<Eigen::Vector3d, Eigen::Matrix3d>>> first_;
  long polar_updates_ = 0, converted_updates_ = 0, coasts_ = 0;
  Eigen::VectorXd prediction_ = Eigen::VectorXd::Zero(3);
  Eigen::MatrixXd covariance_ = Eigen::MatrixXd::Zero(3, 3);
  mutable Eigen::VectorXd estimate_ = Eigen::VectorXd::Zero(3);
};

} // namespace chaostrack::predictor
