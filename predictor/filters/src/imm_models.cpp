// The IMM's motion models (Bar-Shalom, Li and Kirubarajan 2001, ch. 6 and
// 11.7): constant velocity, the coordinated turn with its turn rate in the
// state, and constant acceleration; each a transition and its process noise.
#include "chaostrack/predictor/filters/imm.hpp"

#include <array>
#include <cmath>

namespace chaostrack::predictor {
namespace {

// Discrete white-noise acceleration on one axis [p v] (Bar-Shalom 6.3.2).
Eigen::Matrix2d dwna(double dt, double sigma) {
  Eigen::Matrix2d q;
  q << dt * dt * dt * dt / 4, dt * dt * dt / 2, dt * dt * dt / 2, dt * dt;
  return sigma * sigma * q;
}

} // namespace

Eigen::MatrixXd ImmPredictor::ca_transition(double dt) {
  Eigen::MatrixXd F = Eigen::MatrixXd::Identity(9, 9);
  for (int k = 0; k < 3; ++k) { // [p v] of axis k at (2k, 2k + 1), its acceleration at 6 + k
    F(2 * k, 2 * k + 1) = dt;
    F(2 * k, 6 + k) = dt * dt / 2;
    F(2 * k + 1, 6 + k) = dt;
  }
  return F;
}

Eigen::MatrixXd ImmPredictor::ca_process_covariance(double dt, double sigma) {
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(9, 9);
  for (int k = 0; k < 3; ++k) { // sigma^2 G G^T, G = [dt^2/2, dt, 1] (Bar-Shalom 6.3.3)
    const std::array<int, 3> at{2 * k, 2 * k + 1, 6 + k};
    const std::array<double, 3> g{dt * dt / 2, dt, 1.0};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        Q(at[r], at[c]) = sigma * sigma * g[r] * g[c];
  }
  return Q;
}

ImmPredictor::Ct ImmPredictor::ct_transition(const Ct &x, double dt, CtCov *F) {
  const double w = x[4], s = std::sin(w * dt), c = std::cos(w * dt);
  // a = sin(w dt)/w, b = (1 - cos(w dt))/w and their derivatives in w, with
  // the series near w = 0.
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
  const double vx = x[1], vy = x[3];
  Ct y = x;
  y[0] = x[0] + a * vx - b * vy;
  y[1] = c * vx - s * vy;
  y[2] = x[2] + b * vx + a * vy;
  y[3] = s * vx + c * vy;
  y[5] = x[5] + dt * x[6];
  if (F) {
    F->setIdentity();
    (*F)(0, 1) = a;
    (*F)(0, 3) = -b;
    (*F)(0, 4) = da * vx - db * vy;
    (*F)(1, 1) = c;
    (*F)(1, 3) = -s;
    (*F)(1, 4) = -dt * s * vx - dt * c * vy;
    (*F)(2, 1) = b;
    (*F)(2, 3) = a;
    (*F)(2, 4) = db * vx + da * vy;
    (*F)(3, 1) = s;
    (*F)(3, 3) = c;
    (*F)(3, 4) = dt * c * vx - dt * s * vy;
    (*F)(5, 6) = dt;
  }
  return y;
}

void ImmPredictor::predict(const Model &m, Eigen::VectorXd &x, Eigen::MatrixXd &P,
                           double dt) const {
  if (m.kind == Kind::cv) {
    CvCov F = CvCov::Identity(), Q = CvCov::Zero();
    for (int k = 0; k < 3; ++k) {
      F(2 * k, 2 * k + 1) = dt;
      Q.block<2, 2>(2 * k, 2 * k) = dwna(dt, p_.cv_process_noise);
    }
    const Cv xv = F * Cv(x);
    const CvCov Pv = F * CvCov(P) * F.transpose() + Q;
    x = xv;
    P = Pv;
  } else if (m.kind == Kind::ct) {
    CtCov F;
    const Ct xc = ct_transition(Ct(x), dt, &F);
    CtCov Q = CtCov::Zero();
    const Eigen::Matrix2d q = dwna(dt, p_.ct_process_noise);
    for (int k : {0, 2}) // x and y axes: [p v] at (0, 1) and (2, 3)
      Q.block<2, 2>(k, k) = q;
    Q.block<2, 2>(5, 5) = dwna(dt, p_.cv_process_noise);
    Q(4, 4) = std::pow(p_.turn_rate_noise * dt, 2);
    const CtCov Pc = F * CtCov(P) * F.transpose() + Q;
    x = xc;
    P = Pc;
  } else {
    const Eigen::MatrixXd F = ca_transition(dt);
    x = F * x;
    P = F * P * F.transpose() + ca_process_covariance(dt, p_.ca_process_noise);
  }
}

} // namespace chaostrack::predictor
