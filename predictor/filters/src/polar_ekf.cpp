#include "chaostrack/predictor/filters/polar_ekf.hpp"

#include <Eigen/Cholesky>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace chaostrack::predictor {
namespace {

using State = PolarEkf::State;
using StateCov = PolarEkf::StateCov;

// F and Q of the white-noise-acceleration model over dt, per axis blocks.
void transition(double dt, double q, StateCov &F, StateCov &Q) {
  F.setIdentity();
  F.topRightCorner<3, 3>().diagonal().setConstant(dt);
  const double a = dt * dt / 2;
  Q.setZero();
  Q.topLeftCorner<3, 3>().diagonal().setConstant(q * q * a * a);
  Q.topRightCorner<3, 3>().diagonal().setConstant(q * q * a * dt);
  Q.bottomLeftCorner<3, 3>().diagonal().setConstant(q * q * a * dt);
  Q.bottomRightCorner<3, 3>().diagonal().setConstant(q * q * dt * dt);
}

void propagate(State &x, StateCov &P, double dt, double q) {
  if (dt == 0)
    return;
  StateCov F, Q;
  transition(dt, q, F, Q);
  x = F * x;
  P = F * P * F.transpose() + Q;
}

// The position a reading converts to, and its linearised covariance J diag(s^2) J^T
// (sim::converted_covariance's arithmetic: the predictor rooms sit below the simulator
// and do not link it).
std::pair<Eigen::Vector3d, Eigen::Matrix3d> converted(const RawReading &r) {
  const double ce = std::cos(r.elevation), se = std::sin(r.elevation);
  const double ca = std::cos(r.azimuth), sa = std::sin(r.azimuth);
  const Eigen::Vector3d p = r.site + r.range * Eigen::Vector3d(ce * ca, ce * sa, se);
  Eigen::Matrix3d J;
  J << ce * ca, -r.range * ce * sa, -r.range * se * ca, //
      ce * sa, r.range * ce * ca, -r.range * se * sa,   //
      se, 0, r.range * ce;
  const Eigen::Vector3d s2(r.range_sigma * r.range_sigma, r.azimuth_sigma * r.azimuth_sigma,
                           r.elevation_sigma * r.elevation_sigma);
  return {p, J * s2.asDiagonal() * J.transpose()};
}

double wrapped(double angle) { return std::remainder(angle, 2 * M_PI); }

} // namespace

const ParameterTable<PolarEkfParameters> &PolarEkfParameters::parameters() {
  using P = PolarEkfParameters;
  static const auto table =
      ParameterTable<P>()
          .add(
              "process_noise", [](P &p) -> double & { return p.process_noise; }, Range::at_least(0),
              "m/s^2", "acceleration std per step (white-noise acceleration)")
          .add(
              "measurement_noise", [](P &p) -> double & { return p.measurement_noise; },
              Range::above(0), "m",
              "std of a converted point where neither a raw reading nor the sensor states one")
          .choice(
              "measurement", {"polar", "converted"},
              [](const P &p) { return p.polar ? "polar" : "converted"; },
              [](P &p, const std::string &v) { p.polar = v == "polar"; },
              "polar: update on the radar's range, azimuth, elevation (a radar is needed); "
              "converted: on the converted point with its full covariance")
          .add(
              "range_rate", [](P &p) -> bool & { return p.range_rate; }, Range::any(), "",
              "polar: also update on the range rate where the radar reads it");
  return table;
}

PolarEkf::PolarEkf(PolarEkfParameters parameters) : p_(parameters) {}

Counters PolarEkf::counters() const {
  return {{"polar_updates", {static_cast<double>(polar_updates_)}},
          {"converted_updates", {static_cast<double>(converted_updates_)}},
          {"coasts", {static_cast<double>(coasts_)}}};
}

Eigen::VectorXd PolarEkf::measure(const State &x, const Eigen::Vector3d &site, bool range_rate) {
  const Eigen::Vector3d d = x.head<3>() - site;
  const double rho = std::hypot(d[0], d[1]), r = d.norm();
  Eigen::VectorXd h(range_rate ? 4 : 3);
  h[0] = r;
  h[1] = std::atan2(d[1], d[0]);
  h[2] = std::atan2(d[2], rho);
  if (range_rate)
    h[3] = d.dot(x.tail<3>()) / r;
  return h;
}

Eigen::MatrixXd PolarEkf::jacobian(const State &x, const Eigen::Vector3d &site, bool range_rate) {
  const Eigen::Vector3d d = x.head<3>() - site, v = x.tail<3>();
  const double rho2 = d[0] * d[0] + d[1] * d[1], rho = std::sqrt(rho2), r2 = d.squaredNorm(),
               r = std::sqrt(r2);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(range_rate ? 4 : 3, 6);
  H.block<1, 3>(0, 0) = d.transpose() / r;
  H(1, 0) = -d[1] / rho2;
  H(1, 1) = d[0] / rho2;
  H(2, 0) = -d[0] * d[2] / (r2 * rho);
  H(2, 1) = -d[1] * d[2] / (r2 * rho);
  H(2, 2) = rho / r2;
  if (range_rate) {
    const double rdot = d.dot(v) / r;
    H.block<1, 3>(3, 0) = (v - rdot * d / r).transpose() / r;
    H.block<1, 3>(3, 3) = d.transpose() / r;
  }
  return H;
}

bool PolarEkf::set_measurement_covariance(const Eigen::Ref<const Eigen::MatrixXd> &R) {
  if (R.rows() != 3 || R.cols() != 3 || !R.allFinite())
    return false;
  next_R_ = R;
  return true;
}

bool PolarEkf::set_raw_reading(const RawReading &reading) {
  if (!p_.polar)
    return false;
  const bool finite = std::isfinite(reading.range) && std::isfinite(reading.azimuth) &&
                      std::isfinite(reading.elevation) && reading.site.allFinite();
  if (!finite || !(reading.range > 0) || !(reading.range_sigma > 0) ||
      !(reading.azimuth_sigma > 0) || !(reading.elevation_sigma > 0))
    return false; // a noise-free reading has no likelihood to weigh: take the point
  next_raw_ = reading;
  return true;
}

std::pair<Eigen::Vector3d, Eigen::Matrix3d> PolarEkf::point(const Eigen::Vector3d &z) const {
  if (next_raw_)
    return converted(*next_raw_);
  const Eigen::Matrix3d R = next_R_ ? *next_R_
                                    : Eigen::Matrix3d(Eigen::Matrix3d::Identity() *
                                                      p_.measurement_noise * p_.measurement_noise);
  return {z, R};
}

void PolarEkf::predict_to(double t) {
  propagate(x_, P_, t - t_, p_.process_noise);
  t_ = t;
}

void PolarEkf::update_polar(const RawReading &r) {
  const bool rr = p_.range_rate && r.range_rate && r.range_rate_sigma && *r.range_rate_sigma > 0 &&
                  std::isfinite(*r.range_rate);
  const auto m = rr ? 4 : 3;
  Eigen::VectorXd z(m), s2(m);
  z << r.range, r.azimuth, r.elevation, Eigen::VectorXd::Zero(m - 3);
  s2 << r.range_sigma * r.range_sigma, r.azimuth_sigma * r.azimuth_sigma,
      r.elevation_sigma * r.elevation_sigma, Eigen::VectorXd::Zero(m - 3);
  if (rr) {
    z[3] = *r.range_rate;
    s2[3] = *r.range_rate_sigma * *r.range_rate_sigma;
  }
  const Eigen::MatrixXd H = jacobian(x_, r.site, rr);
  Eigen::VectorXd nu = z - measure(x_, r.site, rr);
  nu[1] = wrapped(nu[1]);
  const Eigen::MatrixXd R = s2.asDiagonal();
  const Eigen::MatrixXd S = H * P_ * H.transpose() + R;
  const Eigen::LLT<Eigen::MatrixXd> llt(S);
  if (llt.info() != Eigen::Success)
    throw std::runtime_error("cv-ekf: the innovation covariance is not positive definite");
  const Eigen::MatrixXd K = llt.solve(H * P_).transpose(); // P H^T S^-1
  x_ += K * nu;
  const Eigen::MatrixXd I_KH = StateCov::Identity() - K * H; // Joseph form
  P_ = I_KH * P_ * I_KH.transpose() + K * R * K.transpose();
  ++polar_updates_;
}

void PolarEkf::update_converted(const Eigen::Vector3d &z, const Eigen::Matrix3d &R) {
  const Eigen::Matrix3d S = P_.topLeftCorner<3, 3>() + R;
  const Eigen::LLT<Eigen::Matrix3d> llt(S);
  if (llt.info() != Eigen::Success)
    throw std::runtime_error("cv-ekf: the innovation covariance is not positive definite");
  const Eigen::Matrix<double, 6, 3> K = llt.solve(P_.topRows<3>()).transpose();
  x_ += K * (z - x_.head<3>());
  StateCov I_KH = StateCov::Identity();
  I_KH.leftCols<3>() -= K;
  P_ = I_KH * P_ * I_KH.transpose() + K * R * K.transpose();
  ++converted_updates_;
}

const Eigen::VectorXd *PolarEkf::step(double t, const Eigen::Ref<const Eigen::VectorXd> &obs,
                                      bool valid, double t_next) {
  if (valid && (obs.size() != 3 || !obs.allFinite()))
    valid = false;
  if (!initialised_) {
    if (valid)
      first_.emplace_back(t, point(obs));
    next_raw_.reset();
    next_R_.reset();
    if (first_.size() < 2)
      return nullptr;
    // The first two points: position, the velocity of their difference.
    const auto &[t1, a] = first_[0];
    const auto &[t2, b] = first_[1];
    const double dt = t2 - t1;
    if (!(dt > 0))
      throw std::runtime_error("cv-ekf: two measurements at one time");
    x_ << b.first, (b.first - a.first) / dt;
    P_.topLeftCorner<3, 3>() = b.second;
    P_.topRightCorner<3, 3>() = b.second / dt;
    P_.bottomLeftCorner<3, 3>() = b.second / dt;
    P_.bottomRightCorner<3, 3>() = (a.second + b.second) / (dt * dt);
    t_ = t2;
    initialised_ = true;
    first_.clear();
    predict_to(t);
  } else {
    predict_to(t);
    if (valid && next_raw_)
      update_polar(*next_raw_);
    else if (valid) {
      const auto [z, R] = point(obs);
      update_converted(z, R);
    } else
      ++coasts_;
    next_raw_.reset();
    next_R_.reset();
  }
  dt_next_ = t_next - t_;
  State x = x_;
  StateCov P = P_;
  propagate(x, P, dt_next_, p_.process_noise);
  prediction_ = x.head<3>();
  covariance_ = P.topLeftCorner<3, 3>();
  return &prediction_;
}

bool PolarEkf::forecast(const std::vector<double> &times, Forecast &out) {
  if (!initialised_)
    return false;
  out.mean.resize(3, static_cast<Eigen::Index>(times.size()));
  out.covariance.resize(times.size());
  State x = x_;
  StateCov P = P_;
  double now = t_;
  for (std::size_t i = 0; i < times.size(); ++i) {
    // In steps of the sample interval, so the discrete noise stays the filter's own.
    const double span = times[i] - now;
    const long steps = dt_next_ > 0 ? std::max(1L, std::lround(span / dt_next_)) : 1L;
    for (long k = 0; k < steps && span > 0; ++k)
      propagate(x, P, span / static_cast<double>(steps), p_.process_noise);
    now = std::max(now, times[i]);
    out.mean.col(static_cast<Eigen::Index>(i)) = x.head<3>();
    out.covariance[i] = P.topLeftCorner<3, 3>();
  }
  return true;
}

const Eigen::VectorXd *PolarEkf::estimate() const {
  if (!initialised_)
    return nullptr;
  estimate_ = x_.head<3>();
  return &estimate_;
}

} // namespace chaostrack::predictor
