#include "chaostrack/predictor/filters/kalman.hpp"

#include <Eigen/Dense>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace chaostrack::predictor {

const ParameterTable<KalmanParameters> &KalmanParameters::parameters() {
  static const auto table =
      ParameterTable<KalmanParameters>()
          .add(
              "process_noise", [](KalmanParameters &k) -> double & { return k.process_noise; },
              Range::at_least(0), "m/s^2",
              "std of the white process noise: acceleration (CV), acceleration increment per "
              "step (CA)",
              true)
          .add(
              "measurement_noise",
              [](KalmanParameters &k) -> double & { return k.measurement_noise; }, Range::above(0),
              "m", kMeasurementNoiseDoc, true);
  return table;
}

void KalmanParameters::validate() const { parameters().check(*this); }

template <int N>
KinematicKalmanFilter<N>::KinematicKalmanFilter(KalmanParameters parameters) : p_(parameters) {
  p_.validate();
  first_.reserve(N);
}

template <int N>
typename KinematicKalmanFilter<N>::Matrix KinematicKalmanFilter<N>::transition(double dt) {
  Matrix F = Matrix::Identity();
  F(0, 1) = dt;
  if constexpr (N == 3) {
    F(0, 2) = dt * dt / 2;
    F(1, 2) = dt;
  }
  return F;
}

template <int N>
typename KinematicKalmanFilter<N>::Matrix
KinematicKalmanFilter<N>::process_covariance(double dt, double sigma) {
  // Q = sigma^2 G G^T with the noise gain G = [dt^2/2, dt] (CV) or [dt^2/2, dt, 1] (CA).
  Vector G;
  if constexpr (N == 2)
    G << dt * dt / 2, dt;
  else
    G << dt * dt / 2, dt, 1.0;
  return sigma * sigma * G * G.transpose();
}

template <int N> void KinematicKalmanFilter<N>::predict_to(double t) {
  const double dt = t - t_;
  if (dt == 0.0)
    return;
  const Matrix F = transition(dt);
  x_ = F * x_;
  P_ = F * P_ * F.transpose() + process_covariance(dt, p_.process_noise);
  t_ = t;
}

template <int N> double KinematicKalmanFilter<N>::measurement_variance() const {
  return next_r_ ? *next_r_ : p_.measurement_noise * p_.measurement_noise;
}

template <int N> void KinematicKalmanFilter<N>::update(double z) {
  const double r = measurement_variance();
  const double S = P_(0, 0) + r; // H = [1 0 ...]
  K_ = P_.col(0) / S;
  x_ += K_ * (z - x_[0]);
  // Joseph form keeps P symmetric positive semi-definite.
  Matrix I_KH = Matrix::Identity();
  I_KH.col(0) -= K_;
  P_ = I_KH * P_ * I_KH.transpose() + r * K_ * K_.transpose();
}

void polynomial_initialisation(const std::vector<std::pair<double, double>> &first,
                               const std::vector<double> &r, Eigen::Ref<Eigen::VectorXd> x,
                               Eigen::Ref<Eigen::MatrixXd> P) {
  // Derivatives at the last time of the polynomial through the N samples:
  // state = J z, with J from the Vandermonde system in (t - t_last).
  const int N = static_cast<int>(first.size());
  Eigen::MatrixXd V(N, N);
  for (int i = 0; i < N; ++i) {
    const double s = first[i].first - first[N - 1].first;
    double power = 1.0;
    for (int j = 0; j < N; ++j) {
      V(i, j) = power; // coefficient c_j of s^j; derivative j at s = 0 is j! c_j
      power *= s;
    }
  }
  Eigen::MatrixXd J = V.inverse();
  double factorial = 1.0;
  for (int j = 2; j < N; ++j)
    J.row(j) *= (factorial *= j);
  Eigen::VectorXd z(N);
  for (int i = 0; i < N; ++i)
    z[i] = first[i].second;
  x = J * z;
  P = J * Eigen::Map<const Eigen::VectorXd>(r.data(), N).asDiagonal() * J.transpose();
}

template <int N> void KinematicKalmanFilter<N>::initialise() {
  polynomial_initialisation(first_, first_r_, x_, P_);
  t_ = first_[N - 1].first;
  initialised_ = true;
  first_.clear();
  first_r_.clear();
}

template <int N>
std::optional<double> KinematicKalmanFilter<N>::step(double t, std::optional<double> value,
                                                     double t_next) {
  if (!initialised_) {
    if (value && std::isfinite(*value)) {
      first_.emplace_back(t, *value);
      first_r_.push_back(next_r_ ? *next_r_ : p_.measurement_noise * p_.measurement_noise);
    }
    if (static_cast<int>(first_.size()) < N) {
      next_r_.reset();
      return std::nullopt;
    }
    initialise();
  } else {
    predict_to(t);
    if (value && std::isfinite(*value)) {
      update(*value);
      ++updates_;
    } else {
      ++coasts_;
    }
  }
  next_r_.reset();
  // One-step-ahead position prediction, without changing the filter's state.
  dt_next_ = t_next - t_;
  return transition(dt_next_).row(0).dot(x_);
}

template <int N> bool KinematicKalmanFilter<N>::set_measurement_variance(double variance) {
  if (!(std::isfinite(variance) && variance > 0))
    return false;
  next_r_ = variance;
  return true;
}

template <int N>
std::optional<double> KinematicKalmanFilter<N>::step_associated(double t,
                                                                const std::vector<double> &values,
                                                                const std::vector<double> &beta,
                                                                double beta_none, double t_next) {
  if (!initialised_ || values.size() != beta.size()) // the two-point start takes one value
    return ScalarPredictor::step_associated(t, values, beta, beta_none, t_next);
  predict_to(t);
  // PDA (Bar-Shalom, Daum and Huang 2009, Eqs. (32)-(37)): the combined
  // innovation nu and the spread of the innovations about it.
  const double r = measurement_variance();
  const double S = P_(0, 0) + r;
  K_ = P_.col(0) / S;
  double nu = 0, second = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double innovation = values[i] - x_[0];
    nu += beta[i] * innovation;
    second += beta[i] * innovation * innovation;
  }
  x_ += K_ * nu;
  Matrix I_KH = Matrix::Identity();
  I_KH.col(0) -= K_;
  const Matrix updated = I_KH * P_ * I_KH.transpose() + r * K_ * K_.transpose();
  P_ = beta_none * P_ + (1 - beta_none) * updated + (second - nu * nu) * K_ * K_.transpose();
  ++(beta_none < 1 ? updates_ : coasts_);
  next_r_.reset();
  dt_next_ = t_next - t_;
  return transition(dt_next_).row(0).dot(x_);
}

template <int N> std::optional<double> KinematicKalmanFilter<N>::variance() const {
  if (!initialised_)
    return std::nullopt;
  const Matrix F = transition(dt_next_);
  return (F * P_ * F.transpose() + process_covariance(dt_next_, p_.process_noise))(0, 0);
}

template <int N>
bool KinematicKalmanFilter<N>::forecast(const std::vector<double> &times, ScalarForecast &out) {
  if (!initialised_)
    return false;
  Vector x = x_;
  Matrix P = P_;
  const auto advance = [&](double dt, long steps) {
    const Matrix F = transition(dt), Q = process_covariance(dt, p_.process_noise);
    for (long s = 0; s < steps; ++s) {
      x = F * x;
      P = F * P * F.transpose() + Q;
    }
  };
  stepwise_forecast(
      times, t_, dt_next_, advance, [&] { return std::pair(x[0], P(0, 0)); }, out);
  return true;
}

template <int N>
std::vector<std::pair<std::string, double>> KinematicKalmanFilter<N>::counters() const {
  return {{"updates", static_cast<double>(updates_)}, {"coasts", static_cast<double>(coasts_)}};
}

template class KinematicKalmanFilter<2>;
template class KinematicKalmanFilter<3>;

} // namespace chaostrack::predictor
