#pragma once
// Room filters: the reference predictors a tracking engineer uses (persistence, Kalman, IMM).
// Maneuvering-target filters per axis with state [p v a]:
//  - Singer (1970): the acceleration a first-order Gauss-Markov process,
//    a' = -a / tau + w, with E[w w] = 2 sigma_m^2 / tau, so a has the
//    stationary variance sigma_m^2. Singer's tuning rule: tau about 60 s for a
//    lazy turn, 10-20 s for an evasive maneuver, 1-2 s for atmospheric
//    turbulence; sigma_m^2 = A_max^2 (1 + 4 P_max - P_0) / 3 from the largest
//    acceleration A_max, its probability P_max and the probability P_0 of none.
//  - current statistical (Zhou and Kumar 1984): the same process about an
//    adaptive mean, the current estimate a(k|k), with the Rayleigh variance
//    sigma^2 = (4 - pi) / pi (A_max - |a(k|k)|)^2 (|a| held at 0.9 A_max at
//    most, so the process noise never vanishes). With the mean a(k|k), the
//    predicted state is exactly the constant-acceleration extrapolation; the
//    covariance is Singer's with that sigma.
// F and Q of a step dt come from Van Loan's (1978) matrix exponential of the
// continuous model (exact for every tau, with no cancellation as dt / tau -> 0);
// the tests check them against Singer's closed forms.
#include "chaostrack/predictor/parameter_table.hpp"
#include "chaostrack/predictor/predictor.hpp"

#include <Eigen/Core>

#include <vector>

namespace chaostrack::predictor {

struct SingerParameters {
  double tau = 10.0;                // maneuver time constant, s; > 0
  double max_acceleration = 20.0;   // A_max, m/s^2; > 0
  double p_max = 0.0, p_zero = 0.0; // Singer's P_max and P_0 (Singer only), p_max + p_zero <= 1
  double measurement_noise = 1.0;   // std of the position measurement, m; > 0
  void validate() const;            // throws ParameterError naming the key
  static const ParameterTable<SingerParameters> &parameters();
  // The same without p_max and p_zero (the current statistical model's variance is adaptive).
  static const ParameterTable<SingerParameters> &current_statistical_parameters();
  double maneuver_variance() const; // sigma_m^2 by Singer's rule
};

class SingerFilter final : public ScalarPredictor {
public:
  using Vector = Eigen::Vector3d;
  using Matrix = Eigen::Matrix3d;
  enum class Model { singer, current_statistical };

  explicit SingerFilter(SingerParameters parameters = {}, Model model = Model::singer);

  std::optional<double> step(double t, std::optional<double> value, double t_next) override;
  std::vector<std::pair<std::string, double>> counters() const override;
  std::optional<double> variance() const override;
  bool forecast(const std::vector<double> &times, ScalarForecast &out) override;
  // The next update's R instead of measurement_noise^2 (the initialisation
  // keeps measurement_noise); false for a value that is not finite and > 0.
  bool set_measurement_variance(double variance) override;

  const Vector &state() const { return x_; }
  const Matrix &covariance() const { return P_; }

  // The exact discretisation over dt of a' = -alpha a + w with E[w w] = q:
  // the transition F and the process covariance Q.
  static Matrix transition(double dt, double alpha);
  static Matrix process_covariance(double dt, double alpha, double q);

private:
  double acceleration_variance() const; // sigma^2 now (fixed: Singer; adaptive: CS)
  void propagate(double dt, Vector &x, Matrix &P) const;
  void initialise();

  SingerParameters p_;
  Model model_;
  double alpha_;
  bool initialised_ = false;
  double t_ = 0.0, dt_next_ = 0.0;
  Vector x_ = Vector::Zero();
  Matrix P_ = Matrix::Zero();
  std::optional<double> next_r_; // set_measurement_variance's, for the next step
  long updates_ = 0, coasts_ = 0;
  std::vector<std::pair<double, double>> first_; // (t, z) until initialised
  std::vector<double> first_r_;                  // their variances
  // The last step's discretisation, reused while dt is unchanged.
  mutable double cached_dt_ = -1.0;
  mutable Matrix cached_F_, cached_Q1_; // Q1: Q per unit of q
};

} // namespace chaostrack::predictor
