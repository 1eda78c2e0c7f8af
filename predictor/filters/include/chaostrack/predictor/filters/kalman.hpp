#pragma once
// Room filters: the reference predictors a tracking engineer uses (persistence, Kalman, IMM).
// Kinematic Kalman filters per axis, the tracking engineer's yardstick:
// constant velocity (state [p v], discrete white-noise acceleration) and
// constant acceleration (state [p v a], discrete Wiener-process acceleration),
// Bar-Shalom, Li, Kirubarajan, "Estimation with Applications to Tracking and
// Navigation", Sections 6.3.2-6.3.3. Each predicts the next sample and, by
// its model propagated in steps of the sample interval (so the discrete
// process noise stays the filter's own), any later time, with the variance
// F P F^T + Q of the predicted position.
#include "chaostrack/predictor/parameter_table.hpp"
#include "chaostrack/predictor/predictor.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace chaostrack::predictor {

struct KalmanParameters {
  // Std of the white process noise per step: acceleration (CV, m/s^2) or
  // acceleration increment (CA, m/s^2 per step).
  double process_noise = 1.0;
  double measurement_noise = 1.0; // std of the position measurement, m; > 0
  void validate() const;          // throws ParameterError naming the key
  static const ParameterTable<KalmanParameters> &parameters();
};

// Order N = 2 (constant velocity) or 3 (constant acceleration). Initialised
// from the first N valid samples by the exact polynomial through them (two-
// and three-point initialisation), with P = r J J^T for that linear map J.
template <int N> class KinematicKalmanFilter final : public ScalarPredictor {
public:
  static_assert(N == 2 || N == 3, "constant velocity (2) or constant acceleration (3)");
  using Vector = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, N, N>;

  explicit KinematicKalmanFilter(KalmanParameters parameters = {});

  std::optional<double> step(double t, std::optional<double> value, double t_next) override;
  std::vector<std::pair<std::string, double>> counters() const override;
  std::optional<double> variance() const override;
  bool forecast(const std::vector<double> &times, ScalarForecast &out) override;
  // The next update's R instead of measurement_noise^2 (the initialisation
  // keeps measurement_noise); false for a value that is not finite and > 0.
  bool set_measurement_variance(double variance) override;
  // The filtered position; PDA exactly once initialised (before, the
  // weighted mean of the values starts it).
  std::optional<double> estimate() const override {
    return initialised_ ? std::optional<double>(x_[0]) : std::nullopt;
  }
  bool takes_associated() const override { return true; }
  std::optional<double> step_associated(double t, const std::vector<double> &values,
                                        const std::vector<double> &beta, double beta_none,
                                        double t_next) override;

  bool initialised() const { return initialised_; }
  const Vector &state() const { return x_; }
  const Matrix &covariance() const { return P_; }
  const Vector &gain() const { return K_; } // of the last update

  static Matrix transition(double dt);
  static Matrix process_covariance(double dt, double sigma);

private:
  void predict_to(double t);
  void update(double z);
  double measurement_variance() const; // R of the next update
  void initialise();

  KalmanParameters p_;
  bool initialised_ = false;
  double t_ = 0.0, dt_next_ = 0.0; // dt_next_: t_next - t of the last step
  Vector x_ = Vector::Zero();
  Matrix P_ = Matrix::Zero();
  Vector K_ = Vector::Zero();
  std::optional<double> next_r_;                 // set_measurement_variance's, for the next step
  long updates_ = 0, coasts_ = 0;                // steps with and without a measurement
  std::vector<std::pair<double, double>> first_; // (t, z) until initialised
  std::vector<double> first_r_;                  // their variances
};

// The state [p, p', p'', ...] at the last of the N samples `first` (t, z)
// from the polynomial through them, and P = J diag(r) J^T for that linear
// map J, r[i] the variance of sample i.
void polynomial_initialisation(const std::vector<std::pair<double, double>> &first,
                               const std::vector<double> &r, Eigen::Ref<Eigen::VectorXd> x,
                               Eigen::Ref<Eigen::MatrixXd> P);

// The forecast of a filter at `times` from its state at `now`, propagated in
// steps of the sample interval dt_next (so its discrete process noise stays
// its own): advance(dt, steps) propagates the filter's copy `steps` times by
// dt; read() gives the predicted position's (mean, variance).
template <class Advance, class Read>
void stepwise_forecast(const std::vector<double> &times, double now, double dt_next,
                       Advance &&advance, Read &&read, ScalarForecast &out) {
  out.mean.resize(times.size());
  out.variance.resize(times.size());
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double span = times[i] - now;
    if (span > 0) {
      const long steps = dt_next > 0 ? std::max(1L, std::lround(span / dt_next)) : 1L;
      advance(span / static_cast<double>(steps), steps);
      now = times[i];
    }
    const std::pair<double, double> position = read();
    out.mean[i] = position.first;
    out.variance[i] = position.second;
  }
}

using ConstantVelocityKalman = KinematicKalmanFilter<2>;
using ConstantAccelerationKalman = KinematicKalmanFilter<3>;

} // namespace chaostrack::predictor
