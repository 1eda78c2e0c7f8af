#pragma once
// Room filters: the reference predictors a tracking engineer uses (persistence, Kalman, IMM).
// Filters on a radar's own readings: a motion model (constant velocity,
// constant acceleration, or the coordinated turn with its rate in the state)
// and a measurement update, one of
//   ekf        range, azimuth, elevation (and the range rate where the radar
//              reads it) with the measurement function's Jacobian at the
//              prediction (Bar-Shalom, Li and Kirubarajan 2001, sec. 10.3);
//   ukf        the same readings through sigma points (the scaled unscented
//              transform, Julier 2002; its default alpha 1, beta 0, kappa 0
//              is the cubature rule of Arasaratnam and Haykin 2009: 2n
//              points of equal positive weight, so the covariance it forms
//              cannot turn indefinite, and no tuning);
// and, with `measurement:` converted or unbiased, the Kalman filters on the
// converted point that the raw ones are compared with:
//   converted  the point with its linearised covariance J diag(s^2) J^T at the
//              reading (the converted-measurement Kalman filter);
//   unbiased   the decorrelated unbiased converted measurement (Bordonaro,
//              Willett and Bar-Shalom 2014, IEEE TAES 50(2)): the conversion
//              divided by the angles' bias factors e^{-s^2/2}, its covariance
//              the conversion's exact second moments about the prediction's
//              range and angles, not the reading's (so it does not correlate
//              with the error).
// The azimuth innovation is wrapped to (-pi, pi]. Where a sample has no raw
// reading the converted point is taken with the sensor's covariance, else
// measurement_noise^2 I. Started from its first two measurements (position,
// and the velocity of their difference; acceleration 0, turn rate 0).
#include "chaostrack/predictor/parameter_table.hpp"
#include "chaostrack/predictor/predictor.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

namespace chaostrack::predictor {

enum class MotionModel { cv, ca, ct };
enum class RadarUpdate { ekf, ukf };
enum class RadarMeasurement { polar, converted, unbiased };

struct RadarFilterParameters {
  MotionModel motion = MotionModel::cv; // set by the type
  RadarUpdate update = RadarUpdate::ekf;
  double process_noise = 1.0;     // cv, ct: acceleration std; ca: its increment per step
  double measurement_noise = 1.0; // m: a converted point's std where nothing states one
  RadarMeasurement measurement = RadarMeasurement::polar;
  bool range_rate = true;                // polar: use the range rate where the radar reads it
  double turn_rate_noise = 0.02;         // ct: rad/s per s, the turn rate's random walk
  double initial_turn_rate_std = 0.1;    // ct: rad/s
  double alpha = 1, beta = 0, kappa = 0; // ukf: the scaled unscented transform
  // The table of the type with this motion and update.
  static const ParameterTable<RadarFilterParameters> &parameters(MotionModel motion,
                                                                 RadarUpdate update);
};
const char *to_string(MotionModel motion);

// At most 9 states and 4 readings: storage on the stack, no allocation in a step.
using RadarState = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 9, 1>;
using RadarStateCov = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 9, 9>;
using RadarReading = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 4, 1>;
using RadarJacobian = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 4, 9>;

// The model's state size: cv [p v] 6, ct [p v w] 7, ca [p v a] 9.
int state_size(MotionModel motion);
// x over dt under the model (ct: the turn in x-y at rate w, z at constant
// velocity; Bar-Shalom et al. sec. 11.7), with its Jacobian into F if given.
RadarState motion_step(MotionModel motion, const RadarState &x, double dt,
                       RadarStateCov *F = nullptr);
// The process noise over dt (discrete white-noise acceleration per axis for
// cv and ct, Bar-Shalom 6.3.2, plus (turn_rate_noise dt)^2 on w; the Wiener
// process acceleration for ca, 6.3.3).
RadarStateCov process_covariance(const RadarFilterParameters &p, double dt);
// The reading (range, azimuth, elevation[, range rate]) of state x from
// `site`, and its Jacobian in the state.
RadarReading radar_reading(const RadarState &x, const Eigen::Vector3d &site, bool range_rate);
RadarJacobian radar_jacobian(const RadarState &x, const Eigen::Vector3d &site, bool range_rate);
// The point a reading converts to and its linearised covariance at the reading.
std::pair<Eigen::Vector3d, Eigen::Matrix3d> converted_point(const RawReading &r);
// The unbiased conversion of a reading, and its covariance given the true
// position is `about` (Bordonaro et al. 2014; exact for Gaussian errors).
Eigen::Vector3d unbiased_point(const RawReading &r);
Eigen::Matrix3d unbiased_covariance(const RawReading &r, const Eigen::Vector3d &about);
// A reading a filter can weigh: finite, a positive range and positive sigmas
// (a noise-free reading has no likelihood: the point is taken instead).
bool weighable(const RawReading &r);
// Whether the reading's range rate is to be used.
bool uses_range_rate(const RawReading &r, bool wanted);

// What a radar filter is told of its next measurement before its step: the
// sensor's covariance of the point and the radar's own reading.
struct PendingMeasurement {
  std::optional<RawReading> raw;
  std::optional<Eigen::Matrix3d> R;
  // A covariance a filter can use: 3 x 3 and finite.
  static bool accepts(const Eigen::Ref<const Eigen::MatrixXd> &R);
  // The raw reading converted with its linearised covariance, else `z` with
  // the sensor's covariance, else `noise`^2 I.
  std::pair<Eigen::Vector3d, Eigen::Matrix3d> point(const Eigen::Vector3d &z, double noise) const;
  void clear() {
    raw.reset();
    R.reset();
  }
};

// A measured point: time, position and its covariance.
using TimedPoint = std::pair<double, std::pair<Eigen::Vector3d, Eigen::Matrix3d>>;
// The constant-velocity start [p v] from two points: the second's position,
// the velocity of their difference, P from their covariances. `who` names
// the filter in the error when both are at one time.
std::pair<Eigen::Matrix<double, 6, 1>, Eigen::Matrix<double, 6, 6>>
two_point_start(const TimedPoint &a, const TimedPoint &b, const char *who);
// Carries a forecast to each of `times` from `now` in steps of `interval`
// (so the discrete noise stays the filter's own), writing the positions'
// mean and covariance; `predict(x, P, dt)` advances x, P.
template <class State, class Cov, class Predict>
void forecast_positions(State x, Cov P, double now, double interval,
                        const std::vector<double> &times, Forecast &out, Predict predict) {
  out.mean.resize(3, static_cast<Eigen::Index>(times.size()));
  out.covariance.resize(times.size());
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double span = times[i] - now;
    const long steps = interval > 0 ? std::max(1L, std::lround(span / interval)) : 1L;
    for (long k = 0; k < steps && span > 0; ++k)
      predict(x, P, span / static_cast<double>(steps));
    now = std::max(now, times[i]);
    out.mean.col(static_cast<Eigen::Index>(i)) = x.template head<3>();
    out.covariance[i] = P.template topLeftCorner<3, 3>();
  }
}

class RadarFilter final : public Predictor {
public:
  explicit RadarFilter(RadarFilterParameters parameters = {});
  int dimension() const override { return 3; }
  Counters counters() const override;
  const Eigen::VectorXd *step(double t, const Eigen::Ref<const Eigen::VectorXd> &observation,
                              bool valid, double t_next) override;
  const Eigen::MatrixXd *covariance() const override {
    return initialised_ ? &covariance_ : nullptr;
  }
  bool forecast(const std::vector<double> &times, Forecast &out) override;
  bool set_measurement_covariance(const Eigen::Ref<const Eigen::MatrixXd> &R) override;
  bool takes_raw_readings() const override;
  bool set_raw_reading(const RawReading &reading) override;
  const Eigen::VectorXd *estimate() const override;
  // Whether the setters above would take these (for re-filtering, without a copy).
  bool accepts_measurement_covariance(const Eigen::Ref<const Eigen::MatrixXd> &R) const {
    return PendingMeasurement::accepts(R);
  }
  bool accepts_raw_reading(const RawReading &reading) const {
    return takes_raw_readings() && weighable(reading);
  }

  const RadarState &state() const { return x_; }
  const RadarStateCov &state_covariance() const { return P_; }

private:
  void predict(RadarState &x, RadarStateCov &P, double dt) const;
  void update_polar(const RawReading &r);
  void update_point(const Eigen::Vector3d &z, const Eigen::Matrix3d &R);
  // The next measurement's position and covariance: converted (or unbiased)
  // from its raw reading where there is one.
  std::pair<Eigen::Vector3d, Eigen::Matrix3d> point(const Eigen::Vector3d &z) const;

  RadarFilterParameters p_;
  int n_;
  bool initialised_ = false;
  double t_ = 0, dt_next_ = 0;
  RadarState x_;
  RadarStateCov P_;
  PendingMeasurement next_;
  std::vector<TimedPoint> first_;
  long polar_updates_ = 0, converted_updates_ = 0, coasts_ = 0;
  Eigen::VectorXd prediction_ = Eigen::VectorXd::Zero(3);
  Eigen::MatrixXd covariance_ = Eigen::MatrixXd::Zero(3, 3);
  mutable Eigen::VectorXd estimate_ = Eigen::VectorXd::Zero(3);
};

} // namespace chaostrack::predictor
