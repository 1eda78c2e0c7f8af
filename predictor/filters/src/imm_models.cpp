// The IMM's motion models (Bar-Shalom, Li and Kirubarajan 2001, ch. 6 and
// 11.7): constant velocity, the coordinated turn with its turn rate in the
// state, and constant acceleration; each a transition and its process noise.
#include "chaostrack/predictor/filters/imm.hpp"
#include "chaostrack/predictor/filters/radar_filter.hpp"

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
  // The radar filters' turn (radar_models.cpp) in the IMM's order [x vx y vy w z vz].
  constexpr std::array<int, 7> at{0, 3, 1, 4, 6, 2, 5}; // IMM index -> radar filter index
  RadarState r(7);
  for (int i = 0; i < 7; ++i)
    r[at[i]] = x[i];
  RadarStateCov G;
  const RadarState y = motion_step(MotionModel::ct, r, dt, F ? &G : nullptr);
  Ct out;
  for (int i = 0; i < 7; ++i) {
    out[i] = y[at[i]];
    if (F)
      for (int j = 0; j < 7; ++j)
        (*F)(i, j) = G(at[i], at[j]);
  }
  return out;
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
