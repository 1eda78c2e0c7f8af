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
              Range::above(0), "m", kMeasurementNoiseDoc)
          .add(
              "stay_probability", [](P &p) -> double & { return p.stay_probability; },
              Range::open(0, 1), "", "p_ii of the mode's Markov chain")
          .add(
              "initial_turn_rate_sd", [](P &p) -> double & { return p.initial_turn_rate_sd; },
              Range::at_least(0), "rad/s", "turn-rate std a CV estimate enters the CT model with")
          .choice(
              "models", {"cv-ct", "cv-ct-ca"},
              [](const P &p) { return p.with_ca ? "cv-ct-ca" : "cv-ct"; },
              [](P &p, const std::string &v) { p.with_ca = v == "cv-ct-ca"; },
              "the models: constant velocity and coordinated turn, and constant acceleration")
          .add(
              "ca_process_noise", [](P &p) -> double & { return p.ca_process_noise; },
              Range::at_least(0), "m/s^2",
              "CA model: std of the acceleration increment per step (as ca-kalman)")
          .add(
              "initial_acceleration_sd", [](P &p) -> double & { return p.initial_acceleration_sd; },
              Range::at_least(0), "m/s^2",
              "acceleration std an estimate without one enters the CA model with");
  return table;
}

void ImmParameters::validate() const { parameters().check(*this); }

ImmPredictor::ImmPredictor(ImmParameters parameters) : p_(parameters) {
  p_.validate();
  // Union [x vx y vy omega z vz (ax ay az)]: where each model's components sit.
  models_.push_back({Kind::cv,
                     Eigen::VectorXd::Zero(6),
                     Eigen::MatrixXd::Zero(6, 6),
                     {0, 1, 2, 3, 5, 6},
                     {0, 2, 4}});
  models_.push_back({Kind::ct,
                     Eigen::VectorXd::Zero(7),
                     Eigen::MatrixXd::Zero(7, 7),
                     {0, 1, 2, 3, 4, 5, 6},
                     {0, 2, 5}});
  if (p_.with_ca)
    models_.push_back({Kind::ca,
                       Eigen::VectorXd::Zero(9),
                       Eigen::MatrixXd::Zero(9, 9),
                       {0, 1, 2, 3, 5, 6, 7, 8, 9},
                       {0, 2, 4}});
  union_size_ = p_.with_ca ? 10 : 7;
  mu_.assign(models_.size(), 1.0 / static_cast<double>(models_.size()));
}

std::vector<double> ImmPredictor::propagate(const std::vector<double> &mu) const {
  const std::size_t M = mu.size();
  const double stay = p_.stay_probability, move = (1 - stay) / static_cast<double>(M - 1);
  std::vector<double> out(M, 0.0);
  for (std::size_t j = 0; j < M; ++j)
    for (std::size_t i = 0; i < M; ++i)
      out[j] += (i == j ? stay : move) * mu[i];
  return out;
}

void ImmPredictor::initialise() {
  const auto &[t0, z0] = first_[0];
  const auto &[t1, z1] = first_[1];
  const double dt = t1 - t0;
  const Eigen::Matrix3d &R0 = first_R_[0], &R1 = first_R_[1];
  const Eigen::Vector3d v = (z1 - z0) / dt;
  Model &cv = models_[0];
  cv.x << z1[0], v[0], z1[1], v[1], z1[2], v[2];
  cv.P.setZero();
  for (int a = 0; a < 3; ++a) // two-point differencing: p = z1, v = (z1 - z0) / dt
    for (int b = 0; b < 3; ++b) {
      cv.P(2 * a, 2 * b) = R1(a, b);
      cv.P(2 * a, 2 * b + 1) = cv.P(2 * b + 1, 2 * a) = R1(a, b) / dt;
      cv.P(2 * a + 1, 2 * b + 1) = (R0(a, b) + R1(a, b)) / (dt * dt);
    }
  // The other models: the CV estimate with what it lacks at 0 and its prior variance.
  for (std::size_t m = 1; m < models_.size(); ++m) {
    Model &model = models_[m];
    const auto n = static_cast<Eigen::Index>(model.in_union.size());
    model.x.setZero(n);
    model.P.setZero(n, n);
    for (Eigen::Index k = 0; k < n; ++k) {
      const int u = model.in_union[static_cast<std::size_t>(k)];
      model.P(k, k) = u == 4 ? p_.initial_turn_rate_sd * p_.initial_turn_rate_sd
                             : p_.initial_acceleration_sd * p_.initial_acceleration_sd;
      for (Eigen::Index c = 0; c < 6; ++c)
        if (models_[0].in_union[static_cast<std::size_t>(c)] == u) {
          model.x[k] = models_[0].x[c];
          for (Eigen::Index k2 = 0; k2 < n; ++k2)
            for (Eigen::Index c2 = 0; c2 < 6; ++c2)
              if (models_[0].in_union[static_cast<std::size_t>(c2)] ==
                  model.in_union[static_cast<std::size_t>(k2)])
                model.P(k, k2) = models_[0].P(c, c2);
        }
    }
  }
  t_ = t1;
  initialised_ = true;
}

void ImmPredictor::mix_and_predict(double dt) {
  const std::size_t M = models_.size();
  const double stay = p_.stay_probability, move = (1 - stay) / static_cast<double>(M - 1);
  const double omega_var = p_.initial_turn_rate_sd * p_.initial_turn_rate_sd;
  const double accel_var = p_.initial_acceleration_sd * p_.initial_acceleration_sd;
  // Each model in the union space: what it lacks at 0 with its prior variance.
  std::vector<Eigen::VectorXd> U(M);
  std::vector<Eigen::MatrixXd> PU(M);
  for (std::size_t i = 0; i < M; ++i) {
    const Model &m = models_[i];
    U[i] = Eigen::VectorXd::Zero(union_size_);
    PU[i] = Eigen::MatrixXd::Zero(union_size_, union_size_);
    PU[i](4, 4) = omega_var;
    for (int u = 7; u < union_size_; ++u)
      PU[i](u, u) = accel_var;
    for (std::size_t a = 0; a < m.in_union.size(); ++a) {
      U[i][m.in_union[a]] = m.x[static_cast<Eigen::Index>(a)];
      for (std::size_t b = 0; b < m.in_union.size(); ++b)
        PU[i](m.in_union[a], m.in_union[b]) =
            m.P(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b));
    }
  }
  const std::vector<double> c = propagate(mu_); // c_j = sum_i p_ij mu_i
  for (std::size_t j = 0; j < M; ++j) {
    // mu_{i|j} = p_ij mu_i / c_j; the mixed estimate and its spread.
    Eigen::VectorXd x = Eigen::VectorXd::Zero(union_size_);
    for (std::size_t i = 0; i < M; ++i)
      x += ((i == j ? stay : move) * mu_[i] / c[j]) * U[i];
    Eigen::MatrixXd P = Eigen::MatrixXd::Zero(union_size_, union_size_);
    for (std::size_t i = 0; i < M; ++i)
      P += ((i == j ? stay : move) * mu_[i] / c[j]) * (PU[i] + (U[i] - x) * (U[i] - x).transpose());
    Model &m = models_[j];
    for (std::size_t a = 0; a < m.in_union.size(); ++a) {
      m.x[static_cast<Eigen::Index>(a)] = x[m.in_union[a]];
      for (std::size_t b = 0; b < m.in_union.size(); ++b)
        m.P(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)) =
            P(m.in_union[a], m.in_union[b]);
    }
  }
  mu_ = c; // predicted mode probabilities
  for (Model &m : models_)
    predict(m, m.x, m.P, dt);
}

void ImmPredictor::update(const Eigen::Vector3d &z) {
  const Eigen::Matrix3d R = next_R_ ? *next_R_
                                    : Eigen::Matrix3d(Eigen::Matrix3d::Identity() *
                                                      p_.measurement_noise * p_.measurement_noise);
  const auto kalman = [&](Eigen::VectorXd &x, Eigen::MatrixXd &P, const std::array<int, 3> &at) {
    Eigen::Vector3d nu;
    Eigen::Matrix3d S;
    for (int r = 0; r < 3; ++r) {
      nu[r] = z[r] - x[at[r]];
      for (int c = 0; c < 3; ++c)
        S(r, c) = P(at[r], at[c]) + R(r, c);
    }
    const double lik = likelihood(nu, S);
    Eigen::MatrixXd PH(x.size(), 3);
    for (int c = 0; c < 3; ++c)
      PH.col(c) = P.col(at[c]);
    const Eigen::LLT<Eigen::Matrix3d> llt(S);
    const Eigen::MatrixXd K = llt.solve(PH.transpose()).transpose();
    x += K * nu;
    // Joseph form, I - K H with H picking the positions.
    Eigen::MatrixXd IKH = Eigen::MatrixXd::Identity(x.size(), x.size());
    for (int c = 0; c < 3; ++c)
      IKH.col(at[c]) -= K.col(c);
    P = IKH * P * IKH.transpose() + K * R * K.transpose();
    return lik;
  };
  const std::size_t M = models_.size();
  std::vector<double> l(M);
  double total = 0;
  for (std::size_t i = 0; i < M; ++i) {
    l[i] = kalman(models_[i].x, models_[i].P, models_[i].position);
    total += mu_[i] * l[i];
  }
  for (std::size_t i = 0; i < M; ++i)
    mu_[i] = mu_[i] * l[i] / total;
  // Keep each mode reachable: probabilities below 1e-12 are lifted.
  if (M == 2) {
    mu_[0] = std::clamp(mu_[0], 1e-12, 1 - 1e-12);
    mu_[1] = 1 - mu_[0];
  } else {
    double sum = 0;
    for (double &m : mu_)
      sum += (m = std::max(m, 1e-12));
    for (double &m : mu_)
      m /= sum;
  }
}

const Eigen::VectorXd *ImmPredictor::step(double t, const Eigen::Ref<const Eigen::VectorXd> &obs,
                                          bool valid, double t_next) {
  if (valid && obs.size() != 3)
    throw std::invalid_argument(fmt::format("imm: needs 3 axes, got {}", obs.size()));
  if (valid && !obs.allFinite())
    valid = false;
  if (!initialised_) {
    if (!valid) {
      next_R_.reset();
      return nullptr;
    }
    first_.emplace_back(t, obs);
    first_R_.push_back(next_R_ ? *next_R_
                               : Eigen::Matrix3d(Eigen::Matrix3d::Identity() *
                                                 p_.measurement_noise * p_.measurement_noise));
    next_R_.reset();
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
    next_R_.reset();
  }
  // The next sample: each model predicted to t_next, weighted by Pi^T mu.
  const double dt = t_next - t_;
  dt_next_ = dt;
  std::vector<Eigen::VectorXd> x(models_.size());
  std::vector<Eigen::MatrixXd> P(models_.size());
  for (std::size_t i = 0; i < models_.size(); ++i) {
    x[i] = models_[i].x;
    P[i] = models_[i].P;
    predict(models_[i], x[i], P[i], dt);
  }
  mixture(x, P, propagate(mu_), prediction_, covariance_);
  return &prediction_;
}

const Eigen::VectorXd *ImmPredictor::estimate() const {
  if (!initialised_)
    return nullptr;
  estimate_.setZero();
  for (std::size_t i = 0; i < models_.size(); ++i)
    for (int a = 0; a < 3; ++a)
      estimate_[a] += mu_[i] * models_[i].x[models_[i].position[a]];
  return &estimate_;
}

bool ImmPredictor::accepts_measurement_covariance(const Eigen::Ref<const Eigen::MatrixXd> &R) {
  if (R.rows() != 3 || R.cols() != 3 || !R.allFinite())
    return false;
  const Eigen::Matrix3d symmetric = 0.5 * (R + R.transpose());
  return Eigen::LLT<Eigen::Matrix3d>(symmetric).info() == Eigen::Success; // positive definite
}

bool ImmPredictor::set_measurement_covariance(const Eigen::Ref<const Eigen::MatrixXd> &R) {
  if (!accepts_measurement_covariance(R))
    return false;
  next_R_ = 0.5 * (R + R.transpose());
  return true;
}

void ImmPredictor::mixture(const std::vector<Eigen::VectorXd> &x,
                           const std::vector<Eigen::MatrixXd> &P, const std::vector<double> &w,
                           Eigen::Ref<Eigen::VectorXd> mean, Eigen::MatrixXd &covariance) const {
  const std::size_t M = models_.size();
  std::vector<double> weight(w.begin(), w.end());
  double others = 0;
  for (std::size_t i = 0; i + 1 < M; ++i)
    others += weight[i];
  weight[M - 1] = 1 - others; // the weights sum to 1 exactly
  std::vector<Eigen::Vector3d> a(M);
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < M; ++i) {
    for (int r = 0; r < 3; ++r)
      a[i][r] = x[i][models_[i].position[r]];
    m += weight[i] * a[i];
  }
  mean = m;
  covariance.setZero(3, 3);
  for (std::size_t i = 0; i < M; ++i) {
    const Eigen::Vector3d d = a[i] - m;
    const auto &at = models_[i].position;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        covariance(r, c) += weight[i] * (P[i](at[r], at[c]) + d[r] * d[c]);
  }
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
  std::vector<Eigen::VectorXd> x(models_.size());
  std::vector<Eigen::MatrixXd> P(models_.size());
  for (std::size_t i = 0; i < models_.size(); ++i) {
    x[i] = models_[i].x;
    P[i] = models_[i].P;
  }
  std::vector<double> mu = mu_;
  double now = t_;
  for (Eigen::Index i = 0; i < H; ++i) {
    // Steps of the sample interval, so the discrete process noise is the filter's own.
    const double span = times[i] - now;
    const long steps = dt_next_ > 0 && span > 0 ? std::max(1L, std::lround(span / dt_next_)) : 1L;
    for (long s = 0; s < steps && span > 0; ++s) {
      for (std::size_t m = 0; m < models_.size(); ++m)
        predict(models_[m], x[m], P[m], span / steps);
      mu = propagate(mu);
    }
    now = std::max(now, times[i]);
    out.covariance[i].resize(3, 3);
    mixture(x, P, mu, out.mean.col(i), out.covariance[i]);
  }
  return true;
}

std::vector<std::string> ImmPredictor::component_labels() const {
  std::vector<std::string> labels = {"cv", "ct"};
  if (p_.with_ca)
    labels.push_back("ca");
  return labels;
}

const Eigen::VectorXd *ImmPredictor::component_weights() const {
  if (!initialised_)
    return nullptr;
  weights_ = Eigen::Map<const Eigen::VectorXd>(mu_.data(), static_cast<Eigen::Index>(mu_.size()));
  return &weights_;
}

Counters ImmPredictor::counters() const {
  Counters c = {{"updates", {static_cast<double>(updates_)}},
                {"coasts", {static_cast<double>(coasts_)}},
                {"cv_probability", {mu_[0]}},
                {"ct_probability", {mu_[1]}},
                {"turn_rate", {models_[1].x[4]}}};
  if (models_.size() > 2)
    c["ca_probability"] = {mu_[2]};
  return c;
}

} // namespace chaostrack::predictor
