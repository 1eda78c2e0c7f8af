#include "chaostrack/predictor/filters/imm.hpp"

#include <Eigen/Cholesky>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <type_traits>

namespace chaostrack::predictor {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Discrete white-noise acceleration on one axis [p v] (Bar-Shalom 6.3.2).
Eigen::Matrix2d dwna(double dt, double sigma) {
  Eigen::Matrix2d q;
  q << dt * dt * dt * dt / 4, dt * dt * dt / 2, dt * dt * dt / 2, dt * dt;
  return sigma * sigma * q;
}

// CV <-> CT state spaces: CT index of each CV component.
constexpr std::array<int, 6> kCvInCt{0, 1, 2, 3, 5, 6};

ImmPredictor::Ct to_ct(const ImmPredictor::Cv &x) {
  ImmPredictor::Ct y;
  for (int i = 0; i < 6; ++i)
    y[kCvInCt[i]] = x[i];
  y[4] = 0.0;
  return y;
}

ImmPredictor::CtCov to_ct(const ImmPredictor::CvCov &P, double omega_variance) {
  ImmPredictor::CtCov Q = ImmPredictor::CtCov::Zero();
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      Q(kCvInCt[i], kCvInCt[j]) = P(i, j);
  Q(4, 4) = omega_variance;
  return Q;
}

// Gaussian likelihood of the innovation; floored so one bad sample cannot
// zero a mode for good.
double likelihood(const Eigen::Vector3d &nu, const Eigen::Matrix3d &S) {
  const Eigen::LLT<Eigen::Matrix3d> llt(S);
  const double q = nu.dot(llt.solve(nu));
  const double det = llt.matrixL().determinant();
  return std::max(std::exp(-0.5 * q) / (std::pow(2 * kPi, 1.5) * det), 1e-300);
}

} // namespace

const ParameterTable<ImmParameters> &ImmParameters::parameters() {
  using P = ImmParameters;
  static const auto table =
      ParameterTable<P>()
          .add(
              "cv_process_noise", [](P &p) -> double & { return p.cv_process_noise; },
              Range::at_least(0), "m/s^2", "acceleration std of the constant-velocity model")
          .add(
              "ct_process_noise", [](P &p) -> double & { return p.ct_process_noise; },
              Range::at_least(0), "m/s^2", "acceleration std of the coordinated-turn model")
          .add(
              "turn_rate_noise", [](P &p) -> double & { return p.turn_rate_noise; },
              Range::at_least(0), "rad/s per s", "std of the turn-rate change")
          .add(
              "measurement_noise", [](P &p) -> double & { return p.measurement_noise; },
              Range::above(0), "m", "std of the position measurement")
          .add(
              "stay_probability", [](P &p) -> double & { return p.stay_probability; },
              Range::open(0, 1), "", "p_ii of the mode's Markov chain")
          .add(
              "initial_turn_rate_sd", [](P &p) -> double & { return p.initial_turn_rate_sd; },
              Range::at_least(0), "rad/s", "turn-rate std a CV estimate enters the CT model with");
  return table;
}

void ImmParameters::validate() const { parameters().check(*this); }

ImmPredictor::ImmPredictor(ImmParameters parameters) : p_(parameters) { p_.validate(); }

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

void ImmPredictor::predict_cv(Cv &x, CvCov &P, double dt) const {
  CvCov F = CvCov::Identity(), Q = CvCov::Zero();
  for (int k = 0; k < 3; ++k) {
    F(2 * k, 2 * k + 1) = dt;
    Q.block<2, 2>(2 * k, 2 * k) = dwna(dt, p_.cv_process_noise);
  }
  x = F * x;
  P = F * P * F.transpose() + Q;
}

void ImmPredictor::predict_ct(Ct &x, CtCov &P, double dt) const {
  CtCov F;
  x = ct_transition(x, dt, &F);
  CtCov Q = CtCov::Zero();
  const Eigen::Matrix2d q = dwna(dt, p_.ct_process_noise);
  for (int k : {0, 2}) // x and y axes: [p v] at (0, 1) and (2, 3)
    Q.block<2, 2>(k, k) = q;
  Q.block<2, 2>(5, 5) = dwna(dt, p_.cv_process_noise);
  Q(4, 4) = std::pow(p_.turn_rate_noise * dt, 2);
  P = F * P * F.transpose() + Q;
}

void ImmPredictor::initialise() {
  const auto &[t0, z0] = first_[0];
  const auto &[t1, z1] = first_[1];
  const double dt = t1 - t0, r2 = p_.measurement_noise * p_.measurement_noise;
  const Eigen::Vector3d v = (z1 - z0) / dt;
  cv_ << z1[0], v[0], z1[1], v[1], z1[2], v[2];
  cv_P_.setZero();
  for (int k = 0; k < 3; ++k) { // two-point differencing
    cv_P_(2 * k, 2 * k) = r2;
    cv_P_(2 * k, 2 * k + 1) = cv_P_(2 * k + 1, 2 * k) = r2 / dt;
    cv_P_(2 * k + 1, 2 * k + 1) = 2 * r2 / (dt * dt);
  }
  ct_ = to_ct(cv_);
  ct_P_ = to_ct(cv_P_, p_.initial_turn_rate_sd * p_.initial_turn_rate_sd);
  t_ = t1;
  initialised_ = true;
}

void ImmPredictor::mix_and_predict(double dt) {
  const double stay = p_.stay_probability, move = 1 - stay;
  // c_j = sum_i p_ij mu_i; mu_{i|j} = p_ij mu_i / c_j.
  const double c_cv = stay * mu_[0] + move * mu_[1], c_ct = move * mu_[0] + stay * mu_[1];
  const double omega_var = p_.initial_turn_rate_sd * p_.initial_turn_rate_sd;
  const Ct a = to_ct(cv_), b = ct_;
  const CtCov Pa = to_ct(cv_P_, omega_var), Pb = ct_P_;
  const auto mix = [&](double wa, double wb, Ct &x, CtCov &P) {
    x = wa * a + wb * b;
    P = wa * (Pa + (a - x) * (a - x).transpose()) + wb * (Pb + (b - x) * (b - x).transpose());
  };
  Ct x_cv, x_ct;
  CtCov P_cv, P_ct;
  mix(stay * mu_[0] / c_cv, move * mu_[1] / c_cv, x_cv, P_cv);
  mix(move * mu_[0] / c_ct, stay * mu_[1] / c_ct, x_ct, P_ct);
  for (int i = 0; i < 6; ++i) {
    cv_[i] = x_cv[kCvInCt[i]];
    for (int j = 0; j < 6; ++j)
      cv_P_(i, j) = P_cv(kCvInCt[i], kCvInCt[j]);
  }
  ct_ = x_ct;
  ct_P_ = P_ct;
  mu_ = {c_cv, c_ct}; // predicted mode probabilities
  predict_cv(cv_, cv_P_, dt);
  predict_ct(ct_, ct_P_, dt);
}

void ImmPredictor::update(const Eigen::Vector3d &z) {
  const Eigen::Matrix3d R =
      Eigen::Matrix3d::Identity() * p_.measurement_noise * p_.measurement_noise;
  const auto kalman = [&](auto &x, auto &P, const std::array<int, 3> &at) {
    Eigen::Vector3d nu;
    Eigen::Matrix3d S;
    for (int r = 0; r < 3; ++r) {
      nu[r] = z[r] - x[at[r]];
      for (int c = 0; c < 3; ++c)
        S(r, c) = P(at[r], at[c]) + R(r, c);
    }
    const double lik = likelihood(nu, S);
    using State = std::decay_t<decltype(x)>;
    using Cov = std::decay_t<decltype(P)>;
    Eigen::Matrix<double, State::RowsAtCompileTime, 3> PH;
    for (int c = 0; c < 3; ++c)
      PH.col(c) = P.col(at[c]);
    const Eigen::LLT<Eigen::Matrix3d> llt(S);
    const Eigen::Matrix<double, State::RowsAtCompileTime, 3> K =
        llt.solve(PH.transpose()).transpose();
    x += K * nu;
    // Joseph form, I - K H with H picking the positions.
    Cov IKH = Cov::Identity();
    for (int c = 0; c < 3; ++c)
      IKH.col(at[c]) -= K.col(c);
    P = IKH * P * IKH.transpose() + K * R * K.transpose();
    return lik;
  };
  const double l_cv = kalman(cv_, cv_P_, {0, 2, 4});
  const double l_ct = kalman(ct_, ct_P_, {0, 2, 5});
  const double total = mu_[0] * l_cv + mu_[1] * l_ct;
  mu_ = {mu_[0] * l_cv / total, mu_[1] * l_ct / total};
  // Keep each mode reachable: probabilities below 1e-12 are lifted.
  mu_[0] = std::clamp(mu_[0], 1e-12, 1 - 1e-12);
  mu_[1] = 1 - mu_[0];
}

const Eigen::VectorXd *ImmPredictor::step(double t, const Eigen::Ref<const Eigen::VectorXd> &obs,
                                          bool valid, double t_next) {
  if (valid && obs.size() != 3)
    throw std::invalid_argument(fmt::format("imm: needs 3 axes, got {}", obs.size()));
  if (valid && !obs.allFinite())
    valid = false;
  if (!initialised_) {
    if (!valid)
      return nullptr;
    first_.emplace_back(t, obs);
    if (first_.size() < 2)
      return nullptr;
    initialise();
  } else {
    if (t > t_)
      mix_and_predict(t - t_);
    t_ = t;
    if (valid) {
      update(obs);
      ++updates_;
    } else {
      ++coasts_;
    }
  }
  // The next sample: each model predicted to t_next, weighted by Pi^T mu.
  const double dt = t_next - t_;
  dt_next_ = dt;
  Cv xv = cv_;
  CvCov Pv = cv_P_;
  Ct xc = ct_;
  CtCov Pc = ct_P_;
  predict_cv(xv, Pv, dt);
  predict_ct(xc, Pc, dt);
  const double stay = p_.stay_probability, move = 1 - stay;
  mixture(xv, Pv, xc, Pc, stay * mu_[0] + move * mu_[1], prediction_, covariance_);
  return &prediction_;
}

void ImmPredictor::mixture(const Cv &xv, const CvCov &Pv, const Ct &xc, const CtCov &Pc,
                           double w_cv, Eigen::Ref<Eigen::VectorXd> mean,
                           Eigen::MatrixXd &covariance) {
  constexpr std::array<int, 3> cv{0, 2, 4}, ct{0, 2, 5}; // positions in each state
  const double w_ct = 1 - w_cv;
  Eigen::Vector3d a, b;
  for (int r = 0; r < 3; ++r) {
    a[r] = xv[cv[r]];
    b[r] = xc[ct[r]];
  }
  const Eigen::Vector3d m = w_cv * a + w_ct * b, da = a - m, db = b - m;
  mean = m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      covariance(r, c) =
          w_cv * (Pv(cv[r], cv[c]) + da[r] * da[c]) + w_ct * (Pc(ct[r], ct[c]) + db[r] * db[c]);
}

const Eigen::MatrixXd *ImmPredictor::covariance() const {
  return initialised_ ? &covariance_ : nullptr;
}

bool ImmPredictor::forecast(const std::vector<double> &times, Forecast &out) {
  if (!initialised_)
    return false;
  const auto H = static_cast<Eigen::Index>(times.size());
  out.mean.resize(3, H);
  out.covariance.resize(H);
  Cv xv = cv_;
  CvCov Pv = cv_P_;
  Ct xc = ct_;
  CtCov Pc = ct_P_;
  std::array<double, 2> mu = mu_;
  const double stay = p_.stay_probability, move = 1 - stay;
  double now = t_;
  for (Eigen::Index i = 0; i < H; ++i) {
    // Steps of the sample interval, so the discrete process noise is the filter's own.
    const double span = times[i] - now;
    const long steps = dt_next_ > 0 && span > 0 ? std::max(1L, std::lround(span / dt_next_)) : 1L;
    for (long s = 0; s < steps && span > 0; ++s) {
      predict_cv(xv, Pv, span / steps);
      predict_ct(xc, Pc, span / steps);
      mu = {stay * mu[0] + move * mu[1], move * mu[0] + stay * mu[1]};
    }
    now = std::max(now, times[i]);
    out.covariance[i].resize(3, 3);
    mixture(xv, Pv, xc, Pc, mu[0], out.mean.col(i), out.covariance[i]);
  }
  return true;
}

Counters ImmPredictor::counters() const {
  return {{"updates", {static_cast<double>(updates_)}},
          {"coasts", {static_cast<double>(coasts_)}},
          {"cv_probability", {mu_[0]}},
          {"ct_probability", {mu_[1]}},
          {"turn_rate", {ct_[4]}}};
}

} // namespace chaostrack::predictor
