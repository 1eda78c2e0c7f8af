// The radar filters' motion and measurement models and conversions
// (radar_filter.hpp).
#include "chaostrack/predictor/filters/radar_filter.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace chaostrack::predictor {

const char *to_string(MotionModel motion) {
  switch (motion) {
  case MotionModel::cv:
    return "cv";
  case MotionModel::ca:
    return "ca";
  case MotionModel::ct:
    return "ct";
  }
  return "?";
}

int state_size(MotionModel motion) {
  return motion == MotionModel::cv ? 6 : motion == MotionModel::ct ? 7 : 9;
}

RadarState motion_step(MotionModel motion, const RadarState &x, double dt, RadarStateCov *F) {
  const int n = static_cast<int>(x.size());
  RadarState y = x;
  if (F)
    F->setIdentity(n, n);
  if (motion != MotionModel::ct) {
    for (int k = 0; k < 3; ++k) {
      y[k] += dt * x[3 + k];
      if (F)
        (*F)(k, 3 + k) = dt;
      if (motion == MotionModel::ca) {
        y[k] += dt * dt / 2 * x[6 + k];
        y[3 + k] += dt * x[6 + k];
        if (F) {
          (*F)(k, 6 + k) = dt * dt / 2;
          (*F)(3 + k, 6 + k) = dt;
        }
      }
    }
    return y;
  }
  // The coordinated turn: a = sin(w dt)/w, b = (1 - cos(w dt))/w and their
  // derivatives in w, by their series near w = 0.
  const double w = x[6], s = std::sin(w * dt), c = std::cos(w * dt);
  double a, b, da, db;
  if (std::abs(w * dt) < 1e-4) {
    a = dt - w * w * dt * dt * dt / 6;
    b = w * dt * dt / 2;
    da = -w * dt * dt * dt / 3;
    db = dt * dt / 2;
  } else {
    a = s / w;
    b = (1 - c) / w;
    da = (dt * c - a) / w;
    db = (dt * s - b) / w;
  }
  const double vx = x[3], vy = x[4];
  y[0] = x[0] + a * vx - b * vy;
  y[1] = x[1] + b * vx + a * vy;
  y[2] = x[2] + dt * x[5];
  y[3] = c * vx - s * vy;
  y[4] = s * vx + c * vy;
  if (F) {
    (*F)(0, 3) = a;
    (*F)(0, 4) = -b;
    (*F)(0, 6) = da * vx - db * vy;
    (*F)(1, 3) = b;
    (*F)(1, 4) = a;
    (*F)(1, 6) = db * vx + da * vy;
    (*F)(2, 5) = dt;
    (*F)(3, 3) = c;
    (*F)(3, 4) = -s;
    (*F)(3, 6) = -dt * s * vx - dt * c * vy;
    (*F)(4, 3) = s;
    (*F)(4, 4) = c;
    (*F)(4, 6) = dt * c * vx - dt * s * vy;
  }
  return y;
}

RadarStateCov process_covariance(const RadarFilterParameters &p, double dt) {
  const int n = state_size(p.motion);
  RadarStateCov Q = RadarStateCov::Zero(n, n);
  const double q2 = p.process_noise * p.process_noise;
  for (int k = 0; k < 3; ++k) {
    if (p.motion == MotionModel::ca) { // q^2 g g^T, g = [dt^2/2, dt, 1] on [p v a]
      const int at[3] = {k, 3 + k, 6 + k};
      const double g[3] = {dt * dt / 2, dt, 1.0};
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
          Q(at[r], at[c]) = q2 * g[r] * g[c];
    } else { // q^2 g g^T, g = [dt^2/2, dt] on [p v]
      const double a = dt * dt / 2;
      Q(k, k) = q2 * a * a;
      Q(k, 3 + k) = Q(3 + k, k) = q2 * a * dt;
      Q(3 + k, 3 + k) = q2 * dt * dt;
    }
  }
  if (p.motion == MotionModel::ct)
    Q(6, 6) = std::pow(p.turn_rate_noise * dt, 2);
  return Q;
}

RadarReading radar_reading(const RadarState &x, const Eigen::Vector3d &site, bool range_rate) {
  const Eigen::Vector3d d = x.head<3>() - site;
  const double rho = std::hypot(d[0], d[1]), r = d.norm();
  RadarReading h(range_rate ? 4 : 3);
  h[0] = r;
  h[1] = std::atan2(d[1], d[0]);
  h[2] = std::atan2(d[2], rho);
  if (range_rate)
    h[3] = d.dot(x.segment<3>(3)) / r;
  return h;
}

RadarJacobian radar_jacobian(const RadarState &x, const Eigen::Vector3d &site, bool range_rate) {
  const Eigen::Vector3d d = x.head<3>() - site, v = x.segment<3>(3);
  const double rho2 = d[0] * d[0] + d[1] * d[1], rho = std::sqrt(rho2), r2 = d.squaredNorm(),
               r = std::sqrt(r2);
  RadarJacobian H = RadarJacobian::Zero(range_rate ? 4 : 3, x.size());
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

std::pair<Eigen::Vector3d, Eigen::Matrix3d> converted_point(const RawReading &r) {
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

Eigen::Vector3d unbiased_point(const RawReading &r) {
  // E[cos(a + n)] = e^{-s^2/2} cos a for n ~ N(0, s^2): divide the bias out.
  const double la = std::exp(-r.azimuth_sigma * r.azimuth_sigma / 2),
               le = std::exp(-r.elevation_sigma * r.elevation_sigma / 2);
  const double ce = std::cos(r.elevation), se = std::sin(r.elevation);
  return r.site + r.range * Eigen::Vector3d(ce * std::cos(r.azimuth) / (la * le),
                                            ce * std::sin(r.azimuth) / (la * le), se / le);
}

Eigen::Matrix3d unbiased_covariance(const RawReading &r, const Eigen::Vector3d &about) {
  const Eigen::Vector3d d = about - r.site;
  const double r0 = d.norm(), a0 = std::atan2(d[1], d[0]),
               e0 = std::atan2(d[2], std::hypot(d[0], d[1]));
  const double sa2 = r.azimuth_sigma * r.azimuth_sigma, se2 = r.elevation_sigma * r.elevation_sigma;
  const double la = std::exp(-sa2 / 2), le = std::exp(-se2 / 2);
  const double la4 = std::exp(-2 * sa2), le4 = std::exp(-2 * se2);
  // The moments of the noisy trigonometric factors: E[cos^2 a] = (1 + e^{-2s^2} cos 2a0) / 2, ...
  const double r2 = r0 * r0 + r.range_sigma * r.range_sigma;
  const double cca = (1 + la4 * std::cos(2 * a0)) / 2, ssa = (1 - la4 * std::cos(2 * a0)) / 2,
               csa = la4 * std::sin(2 * a0) / 2;
  const double cce = (1 + le4 * std::cos(2 * e0)) / 2, sse = (1 - le4 * std::cos(2 * e0)) / 2,
               cse = le4 * std::sin(2 * e0) / 2;
  const double ka = 1 / (la * la * le * le), kz = 1 / (le * le);
  Eigen::Matrix3d M; // E[u u^T] of the unbiased conversion about the site
  M(0, 0) = r2 * cce * cca * ka;
  M(1, 1) = r2 * cce * ssa * ka;
  M(2, 2) = r2 * sse * kz;
  M(0, 1) = M(1, 0) = r2 * cce * csa * ka;
  M(0, 2) = M(2, 0) = r2 * cse * la * std::cos(a0) / (la * le * le);
  M(1, 2) = M(2, 1) = r2 * cse * la * std::sin(a0) / (la * le * le);
  return M - d * d.transpose();
}

bool PendingMeasurement::accepts(const Eigen::Ref<const Eigen::MatrixXd> &R) {
  return R.rows() == 3 && R.cols() == 3 && R.allFinite();
}

std::pair<Eigen::Vector3d, Eigen::Matrix3d> PendingMeasurement::point(const Eigen::Vector3d &z,
                                                                      double noise) const {
  if (raw)
    return converted_point(*raw);
  return {z, R ? *R : Eigen::Matrix3d(Eigen::Matrix3d::Identity() * noise * noise)};
}

bool weighable(const RawReading &r) {
  const bool finite = std::isfinite(r.range) && std::isfinite(r.azimuth) &&
                      std::isfinite(r.elevation) && r.site.allFinite();
  return finite && r.range > 0 && r.range_sigma > 0 && r.azimuth_sigma > 0 && r.elevation_sigma > 0;
}

bool uses_range_rate(const RawReading &r, bool wanted) {
  return wanted && r.range_rate && r.range_rate_sigma && *r.range_rate_sigma > 0 &&
         std::isfinite(*r.range_rate);
}

std::pair<Eigen::Matrix<double, 6, 1>, Eigen::Matrix<double, 6, 6>>
two_point_start(const TimedPoint &a, const TimedPoint &b, const char *who) {
  const double dt = b.first - a.first;
  if (!(dt > 0))
    throw std::runtime_error(fmt::format("{}: two measurements at one time", who));
  const auto &[pa, Ra] = a.second;
  const auto &[pb, Rb] = b.second;
  Eigen::Matrix<double, 6, 1> x;
  x << pb, (pb - pa) / dt;
  Eigen::Matrix<double, 6, 6> P;
  P << Rb, Rb / dt, Rb / dt, (Ra + Rb) / (dt * dt);
  return {x, P};
}

} // namespace chaostrack::predictor
