#include "chaostrack/predictor/filters/radar_filter.hpp"

#include <Eigen/Cholesky>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace chaostrack::predictor {
namespace {

using Sigmas = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 9, 19>;
using SigmaReadings = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 4, 19>;
using Gain = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 9, 4>;
using ReadingCov = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 4, 4>;

double wrapped(double angle) { return std::remainder(angle, 2 * M_PI); }

// The 2n + 1 points of the scaled unscented transform of (x, P) (Julier
// 2002), x + sqrt(n + lambda) L and x - sqrt(n + lambda) L, L L^T = P, and
// their weights: the central point's for the mean and the covariance, and
// every other point's.
struct SigmaPoints {
  Sigmas X;
  double wm0, wc0, wi;
};
SigmaPoints sigma_points(const RadarState &x, const RadarStateCov &P,
                         const RadarFilterParameters &p, const char *who) {
  const auto n = static_cast<int>(x.size());
  const double lambda = p.alpha * p.alpha * (n + p.kappa) - n;
  const Eigen::LLT<RadarStateCov> llt(P);
  if (llt.info() != Eigen::Success)
    throw std::runtime_error(fmt::format("{}: the state covariance is not positive definite", who));
  const RadarStateCov L = llt.matrixL();
  const double c = std::sqrt(n + lambda), wm0 = lambda / (n + lambda);
  SigmaPoints sp{Sigmas(n, 2 * n + 1), wm0, wm0 + 1 - p.alpha * p.alpha + p.beta,
                 1 / (2 * (n + lambda))};
  sp.X.col(0) = x;
  for (int i = 0; i < n; ++i) {
    sp.X.col(1 + i) = x + c * L.col(i);
    sp.X.col(1 + n + i) = x - c * L.col(i);
  }
  return sp;
}

const char *name_of(RadarMeasurement m) {
  return m == RadarMeasurement::polar       ? "polar"
         : m == RadarMeasurement::converted ? "converted"
                                            : "unbiased";
}

ParameterTable<RadarFilterParameters> make_table(MotionModel motion, RadarUpdate update) {
  using P = RadarFilterParameters;
  ParameterTable<P> t;
  t.add(
       "process_noise", [](P &p) -> double & { return p.process_noise; }, Range::at_least(0),
       motion == MotionModel::ca ? "m/s^2 per step" : "m/s^2",
       motion == MotionModel::ca ? "std of the acceleration's increment per step (Wiener process)"
                                 : "acceleration std per step (white-noise acceleration)")
      .add(
          "measurement_noise", [](P &p) -> double & { return p.measurement_noise; },
          Range::above(0), "m",
          "std of a converted point where neither a raw reading nor the sensor states one")
      .choice(
          "measurement", {"polar", "converted", "unbiased"},
          [](const P &p) { return name_of(p.measurement); },
          [](P &p, const std::string &v) {
            p.measurement = v == "polar"       ? RadarMeasurement::polar
                            : v == "converted" ? RadarMeasurement::converted
                                               : RadarMeasurement::unbiased;
          },
          "polar: update on the radar's range, azimuth, elevation; converted: on the converted "
          "point with its linearised covariance; unbiased: on the decorrelated unbiased "
          "converted point (a radar is needed but for converted)")
      .add(
          "range_rate", [](P &p) -> bool & { return p.range_rate; }, Range::any(), "",
          "polar: also update on the range rate where the radar reads it");
  if (motion == MotionModel::ct)
    t.add(
         "turn_rate_noise", [](P &p) -> double & { return p.turn_rate_noise; }, Range::at_least(0),
         "rad/s^2", "std of the turn rate's change per second (random walk)")
        .add(
            "initial_turn_rate_std", [](P &p) -> double & { return p.initial_turn_rate_std; },
            Range::above(0), "rad/s", "std of the turn rate when the filter starts (at 0)");
  if (update == RadarUpdate::ukf)
    t.add(
         "alpha", [](P &p) -> double & { return p.alpha; }, Range::open(0, 1.0000001), "",
         "spread of the sigma points (1 with beta 0, kappa 0: the cubature rule)")
        .add(
            "beta", [](P &p) -> double & { return p.beta; }, Range::at_least(0), "",
            "prior-distribution weight on the central point (2 for a Gaussian in Julier's "
            "scaled transform)")
        .add(
            "kappa", [](P &p) -> double & { return p.kappa; }, Range::at_least(0), "",
            "secondary scaling (n + kappa points' spread)");
  return t;
}

} // namespace

const ParameterTable<RadarFilterParameters> &RadarFilterParameters::parameters(MotionModel motion,
                                                                               RadarUpdate update) {
  static const std::array<ParameterTable<RadarFilterParameters>, 6> tables{
      make_table(MotionModel::cv, RadarUpdate::ekf), make_table(MotionModel::ca, RadarUpdate::ekf),
      make_table(MotionModel::ct, RadarUpdate::ekf), make_table(MotionModel::cv, RadarUpdate::ukf),
      make_table(MotionModel::ca, RadarUpdate::ukf), make_table(MotionModel::ct, RadarUpdate::ukf)};
  return tables[static_cast<int>(motion) + 3 * static_cast<int>(update)];
}

RadarFilter::RadarFilter(RadarFilterParameters parameters)
    : p_(parameters), n_(state_size(parameters.motion)), x_(RadarState::Zero(n_)),
      P_(RadarStateCov::Zero(n_, n_)) {}

Counters RadarFilter::counters() const {
  return {{"polar_updates", {static_cast<double>(polar_updates_)}},
          {"converted_updates", {static_cast<double>(converted_updates_)}},
          {"coasts", {static_cast<double>(coasts_)}}};
}

bool RadarFilter::takes_raw_readings() const {
  return p_.measurement != RadarMeasurement::converted;
}

bool RadarFilter::set_measurement_covariance(const Eigen::Ref<const Eigen::MatrixXd> &R) {
  if (!accepts_measurement_covariance(R))
    return false;
  next_.R = R;
  return true;
}

bool RadarFilter::set_raw_reading(const RawReading &reading) {
  if (!accepts_raw_reading(reading))
    return false; // a noise-free reading has no likelihood to weigh: take the point
  next_.raw = reading;
  return true;
}

std::pair<Eigen::Vector3d, Eigen::Matrix3d> RadarFilter::point(const Eigen::Vector3d &z) const {
  if (!next_.raw || p_.measurement != RadarMeasurement::unbiased)
    return next_.point(z, p_.measurement_noise);
  const Eigen::Vector3d u = unbiased_point(*next_.raw);
  // Before the filter has a prediction, the covariance about the point itself.
  return {u, unbiased_covariance(*next_.raw, initialised_ ? Eigen::Vector3d(x_.head<3>()) : u)};
}

void RadarFilter::predict(RadarState &x, RadarStateCov &P, double dt) const {
  if (dt == 0)
    return;
  const RadarStateCov Q = process_covariance(p_, dt);
  if (p_.motion != MotionModel::ct || p_.update == RadarUpdate::ekf) {
    RadarStateCov F;
    x = motion_step(p_.motion, x, dt, &F); // exact for cv and ca, linearised for ct
    P = F * P * F.transpose() + Q;
    return;
  }
  // The coordinated turn through sigma points.
  SigmaPoints sp = sigma_points(x, P, p_, "ct-ukf");
  const int n = n_;
  for (int i = 0; i <= 2 * n; ++i)
    sp.X.col(i) = motion_step(p_.motion, sp.X.col(i), dt);
  const Sigmas &X = sp.X;
  const double wm0 = sp.wm0, wc0 = sp.wc0, wi = sp.wi;
  RadarState mean = wm0 * X.col(0);
  for (int i = 1; i <= 2 * n; ++i)
    mean += wi * X.col(i);
  RadarStateCov cov = Q;
  for (int i = 0; i <= 2 * n; ++i) {
    const RadarState d = X.col(i) - mean;
    cov += (i == 0 ? wc0 : wi) * d * d.transpose();
  }
  x = mean;
  P = cov;
}

void RadarFilter::update_polar(const RawReading &r) {
  const bool rr = uses_range_rate(r, p_.range_rate);
  const int m = rr ? 4 : 3;
  RadarReading z(m), s2(m);
  z.head<3>() << r.range, r.azimuth, r.elevation;
  s2.head<3>() << r.range_sigma * r.range_sigma, r.azimuth_sigma * r.azimuth_sigma,
      r.elevation_sigma * r.elevation_sigma;
  if (rr) {
    z[3] = *r.range_rate;
    s2[3] = *r.range_rate_sigma * *r.range_rate_sigma;
  }
  const ReadingCov R = s2.asDiagonal();
  RadarReading nu;
  ReadingCov S;
  Gain cross; // P H^T, or the sigma points' cross covariance
  RadarJacobian H;
  if (p_.update == RadarUpdate::ekf) {
    H = radar_jacobian(x_, r.site, rr);
    nu = z - radar_reading(x_, r.site, rr);
    cross = P_ * H.transpose();
    S = H * cross + R;
  } else {
    const int n = n_;
    const SigmaPoints sp = sigma_points(x_, P_, p_, "ukf");
    const Sigmas &X = sp.X;
    const double wm0 = sp.wm0, wc0 = sp.wc0, wi = sp.wi;
    SigmaReadings Z(m, 2 * n + 1);
    for (int i = 0; i <= 2 * n; ++i)
      Z.col(i) = radar_reading(X.col(i), r.site, rr);
    // Azimuths about the central point's, so the mean does not straddle +-pi.
    for (int i = 1; i <= 2 * n; ++i)
      Z(1, i) = Z(1, 0) + wrapped(Z(1, i) - Z(1, 0));
    RadarReading zhat = wm0 * Z.col(0);
    for (int i = 1; i <= 2 * n; ++i)
      zhat += wi * Z.col(i);
    S = R;
    cross = Gain::Zero(n, m);
    for (int i = 0; i <= 2 * n; ++i) {
      const double w = i == 0 ? wc0 : wi;
      const RadarReading dz = Z.col(i) - zhat;
      S += w * dz * dz.transpose();
      cross += w * (X.col(i) - x_) * dz.transpose();
    }
    nu = z - zhat;
  }
  nu[1] = wrapped(nu[1]);
  const Eigen::LLT<ReadingCov> llt(S);
  if (llt.info() != Eigen::Success)
    throw std::runtime_error(
        fmt::format("{}-{}: the innovation covariance is not positive definite",
                    to_string(p_.motion), p_.update == RadarUpdate::ekf ? "ekf" : "ukf"));
  const Gain K = llt.solve(cross.transpose()).transpose(); // cross S^-1
  x_ += K * nu;
  if (p_.update == RadarUpdate::ekf) { // Joseph form
    const RadarStateCov I_KH = RadarStateCov::Identity(n_, n_) - K * H;
    P_ = I_KH * P_ * I_KH.transpose() + K * R * K.transpose();
  } else {
    P_ -= K * S * K.transpose();
    P_ = (P_ + P_.transpose()) / 2;
  }
  ++polar_updates_;
}

void RadarFilter::update_point(const Eigen::Vector3d &z, const Eigen::Matrix3d &R) {
  const Eigen::Matrix3d S = P_.topLeftCorner<3, 3>() + R;
  const Eigen::LLT<Eigen::Matrix3d> llt(S);
  if (llt.info() != Eigen::Success)
    throw std::runtime_error(fmt::format("{}: the innovation covariance is not positive definite",
                                         name_of(p_.measurement)));
  const Gain K = llt.solve(P_.topRows<3>()).transpose();
  x_ += K * (z - x_.head<3>());
  RadarStateCov I_KH = RadarStateCov::Identity(n_, n_);
  I_KH.leftCols<3>() -= K;
  P_ = I_KH * P_ * I_KH.transpose() + K * R * K.transpose();
  ++converted_updates_;
}

const Eigen::VectorXd *RadarFilter::step(double t, const Eigen::Ref<const Eigen::VectorXd> &obs,
                                         bool valid, double t_next) {
  if (valid && (obs.size() != 3 || !obs.allFinite()))
    valid = false;
  if (!initialised_) {
    if (valid)
      first_.emplace_back(t, point(obs));
    next_.clear();
    if (first_.size() < 2)
      return nullptr;
    const auto [x0, P0] = two_point_start(first_[0], first_[1], "radar filter");
    x_.setZero(n_);
    P_.setZero(n_, n_);
    x_.head<6>() = x0;
    P_.topLeftCorner<6, 6>() = P0;
    const double dt = first_[1].first - first_[0].first;
    if (p_.motion == MotionModel::ca) // acceleration 0, as uncertain as the velocity over dt
      P_.block<3, 3>(6, 6) = P_.block<3, 3>(3, 3) / (dt * dt);
    if (p_.motion == MotionModel::ct)
      P_(6, 6) = p_.initial_turn_rate_std * p_.initial_turn_rate_std;
    t_ = t; // the second point's time
    initialised_ = true;
    first_.clear();
  } else {
    predict(x_, P_, t - t_);
    t_ = t;
    if (valid && next_.raw && p_.measurement == RadarMeasurement::polar)
      update_polar(*next_.raw);
    else if (valid) {
      const auto [z, R] = point(obs);
      update_point(z, R);
    } else
      ++coasts_;
    next_.clear();
  }
  if (!x_.allFinite() || !P_.allFinite())
    throw std::runtime_error("radar filter: the state turned non-finite");
  dt_next_ = t_next - t_;
  RadarState x = x_;
  RadarStateCov P = P_;
  predict(x, P, dt_next_);
  prediction_ = x.head<3>();
  covariance_ = P.topLeftCorner<3, 3>();
  return &prediction_;
}

bool RadarFilter::forecast(const std::vector<double> &times, Forecast &out) {
  if (!initialised_)
    return false;
  forecast_positions(x_, P_, t_, dt_next_, times, out,
                     [this](RadarState &x, RadarStateCov &P, double dt) { predict(x, P, dt); });
  return true;
}

const Eigen::VectorXd *RadarFilter::estimate() const {
  if (!initialised_)
    return nullptr;
  estimate_ = x_.head<3>();
  return &estimate_;
}

} // namespace chaostrack::predictor
