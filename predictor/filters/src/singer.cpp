#include "chaostrack/predictor/filters/singer.hpp"
#include "chaostrack/predictor/filters/kalman.hpp"

#include <Eigen/Dense>
#include <fmt/format.h>
#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <cmath>

namespace chaostrack::predictor {

namespace {
ParameterTable<SingerParameters> make_table(bool singer) {
  using S = SingerParameters;
  auto table = ParameterTable<S>()
                   .add(
                       "tau", [](S &s) -> double & { return s.tau; }, Range::above(0), "s",
                       "maneuver time constant (Singer: 60 lazy turn, 10-20 evasive, 1-2 "
                       "turbulence)",
                       true)
                   .add(
                       "max_acceleration", [](S &s) -> double & { return s.max_acceleration; },
                       Range::above(0), "m/s^2", "largest acceleration A_max", true);
  if (singer)
    table
        .add(
            "p_max", [](S &s) -> double & { return s.p_max; }, Range::between(0, 1), "",
            "probability of the largest acceleration (sigma_m^2 = A_max^2 (1 + 4 P_max - P_0) / 3)")
        .add(
            "p_zero", [](S &s) -> double & { return s.p_zero; }, Range::between(0, 1), "",
            "probability of no acceleration");
  table.add(
      "measurement_noise", [](S &s) -> double & { return s.measurement_noise; }, Range::above(0),
      "m", kMeasurementNoiseDoc, true);
  return table;
}
} // namespace

const ParameterTable<SingerParameters> &SingerParameters::parameters() {
  static const auto table = make_table(true);
  return table;
}

const ParameterTable<SingerParameters> &SingerParameters::current_statistical_parameters() {
  static const auto table = make_table(false);
  return table;
}

void SingerParameters::validate() const {
  parameters().check(*this);
  if (p_max + p_zero > 1)
    throw ParameterError("p_max", fmt::format("p_max {} + p_zero {} = {} is more than 1", p_max,
                                              p_zero, p_max + p_zero));
}

double SingerParameters::maneuver_variance() const {
  return max_acceleration * max_acceleration * (1 + 4 * p_max - p_zero) / 3;
}

SingerFilter::SingerFilter(SingerParameters parameters, Model model)
    : p_(parameters), model_(model), alpha_(1.0 / parameters.tau) {
  p_.validate();
  first_.reserve(3);
}

namespace {
// Van Loan (1978): with M = [[-A, G G^T], [0, A^T]] h, exp(M) = [[., E12],
// [0, E22]] gives F = E22^T and Q = F E12 per unit of the noise density. M
// holds e^{alpha h}: for alpha dt > 1/2, h = dt / 2^k and k doublings
// Q(2h) = F(h) Q(h) F(h)^T + Q(h), F(2h) = F(h)^2, all exact.
void discretise(double dt, double alpha, Eigen::Matrix3d &F, Eigen::Matrix3d &Q1) {
  int doublings = 0;
  double h = dt;
  while (alpha * h > 0.5 && doublings < 60) {
    h /= 2;
    ++doublings;
  }
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  A(0, 1) = 1;
  A(1, 2) = 1;
  A(2, 2) = -alpha;
  Eigen::Matrix<double, 6, 6> M = Eigen::Matrix<double, 6, 6>::Zero();
  M.topLeftCorner<3, 3>() = -A * h;
  M(2, 5) = h; // G G^T = e3 e3^T
  M.bottomRightCorner<3, 3>() = A.transpose() * h;
  const Eigen::Matrix<double, 6, 6> E = M.exp();
  F = E.bottomRightCorner<3, 3>().transpose();
  Q1 = F * E.topRightCorner<3, 3>();
  for (int k = 0; k < doublings; ++k) {
    Q1 = (F * Q1 * F.transpose() + Q1).eval();
    F = (F * F).eval();
  }
  Q1 = (Q1 + Q1.transpose()).eval() / 2;
}
} // namespace

SingerFilter::Matrix SingerFilter::transition(double dt, double alpha) {
  Matrix F, Q1;
  discretise(dt, alpha, F, Q1);
  return F;
}

SingerFilter::Matrix SingerFilter::process_covariance(double dt, double alpha, double q) {
  Matrix F, Q1;
  discretise(dt, alpha, F, Q1);
  return q * Q1;
}

double SingerFilter::acceleration_variance() const {
  if (model_ == Model::singer)
    return p_.maneuver_variance();
  const double a_max = p_.max_acceleration;
  const double a = std::min(std::abs(x_[2]), 0.9 * a_max);
  return (4 - M_PI) / M_PI * (a_max - a) * (a_max - a);
}

void SingerFilter::propagate(double dt, Vector &x, Matrix &P) const {
  if (dt != cached_dt_) {
    discretise(dt, alpha_, cached_F_, cached_Q1_);
    cached_dt_ = dt;
  }
  const double q = 2 * alpha_ * acceleration_variance(); // before x changes (CS: of a(k|k))
  if (model_ == Model::singer) {
    x = cached_F_ * x;
  } else { // about the mean a(k|k): the constant-acceleration extrapolation
    x[0] += dt * x[1] + dt * dt / 2 * x[2];
    x[1] += dt * x[2];
  }
  P = cached_F_ * P * cached_F_.transpose() + q * cached_Q1_;
}

void SingerFilter::initialise() {
  polynomial_initialisation(first_, first_r_, x_, P_);
  t_ = first_.back().first;
  initialised_ = true;
  first_.clear();
  first_r_.clear();
}

std::optional<double> SingerFilter::step(double t, std::optional<double> value, double t_next) {
  const bool observed = value && std::isfinite(*value);
  if (!initialised_) {
    if (observed) {
      first_.emplace_back(t, *value);
      first_r_.push_back(next_r_ ? *next_r_ : p_.measurement_noise * p_.measurement_noise);
    }
    if (first_.size() < 3) {
      next_r_.reset();
      return std::nullopt;
    }
    initialise();
  } else {
    if (t != t_)
      propagate(t - t_, x_, P_);
    t_ = t;
    if (observed) {
      const double r = next_r_ ? *next_r_ : p_.measurement_noise * p_.measurement_noise;
      const Vector K = P_.col(0) / (P_(0, 0) + r);
      x_ += K * (*value - x_[0]);
      Matrix I_KH = Matrix::Identity(); // Joseph form
      I_KH.col(0) -= K;
      P_ = I_KH * P_ * I_KH.transpose() + r * K * K.transpose();
      ++updates_;
    } else {
      ++coasts_;
    }
  }
  next_r_.reset();
  dt_next_ = t_next - t_;
  Vector x = x_;
  Matrix P = P_;
  propagate(dt_next_, x, P);
  return x[0];
}

bool SingerFilter::set_measurement_variance(double variance) {
  if (!(std::isfinite(variance) && variance > 0))
    return false;
  next_r_ = variance;
  return true;
}

std::optional<double> SingerFilter::variance() const {
  if (!initialised_)
    return std::nullopt;
  Vector x = x_;
  Matrix P = P_;
  propagate(dt_next_, x, P);
  return P(0, 0);
}

bool SingerFilter::forecast(const std::vector<double> &times, ScalarForecast &out) {
  if (!initialised_)
    return false;
  Vector x = x_;
  Matrix P = P_;
  const auto advance = [&](double dt, long steps) {
    for (long s = 0; s < steps; ++s)
      propagate(dt, x, P);
  };
  stepwise_forecast(
      times, t_, dt_next_, advance, [&] { return std::pair(x[0], P(0, 0)); }, out);
  return true;
}

std::vector<std::pair<std::string, double>> SingerFilter::counters() const {
  return {{"updates", static_cast<double>(updates_)},
          {"coasts", static_cast<double>(coasts_)},
          {"acceleration_sd", std::sqrt(acceleration_variance())}};
}

} // namespace chaostrack::predictor
