#include "chaostrack/predictor/filters/particle_filter.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace chaostrack::predictor {
namespace {

using State = Eigen::Matrix<double, 6, 1>;
using StateCov = Eigen::Matrix<double, 6, 6>;

// Mean and covariance over dt under the white-noise-acceleration model.
void carry(State &x, StateCov &P, double dt, double q) {
  if (dt == 0)
    return;
  RadarFilterParameters m;
  m.process_noise = q;
  RadarStateCov F;
  x = motion_step(MotionModel::cv, RadarState(x), dt, &F);
  P = F * P * F.transpose() + process_covariance(m, dt);
}

} // namespace

const ParameterTable<ParticleFilterParameters> &ParticleFilterParameters::parameters() {
  using P = ParticleFilterParameters;
  static const auto table =
      ParameterTable<P>()
          .add(
              "particles", [](P &p) -> int & { return p.particles; }, Range::between(10, 1000000),
              "", "the number of particles")
          .add(
              "resample_threshold", [](P &p) -> double & { return p.resample_threshold; },
              Range::between(0, 1), "",
              "resample when the effective sample size falls below this share of the particles")
          .add(
              "roughening", [](P &p) -> double & { return p.roughening; }, Range::at_least(0), "",
              "K of the jitter K E n^(-1/6) added after resampling (0: none)")
          .add(
              "process_noise", [](P &p) -> double & { return p.process_noise; }, Range::at_least(0),
              "m/s^2", "acceleration std per step (white-noise acceleration)")
          .add(
              "measurement_noise", [](P &p) -> double & { return p.measurement_noise; },
              Range::above(0), "m",
              "std of a converted point where neither a raw reading nor the sensor states one")
          .add(
              "range_rate", [](P &p) -> bool & { return p.range_rate; }, Range::any(), "",
              "also weigh by the range rate where the radar reads it")
          .add(
              "seed", [](P &p) -> std::uint64_t & { return p.seed; },
              Range::between(0, static_cast<double>(kMaxSeed)), "",
              "the particles' random stream; default: from the run's seed and the predictor's "
              "name");
  return table;
}

ParticleFilter::ParticleFilter(ParticleFilterParameters parameters)
    : p_(parameters), rng_(parameters.seed) {}

Counters ParticleFilter::counters() const {
  return {{"updates", {static_cast<double>(updates_)}},
          {"resamples", {static_cast<double>(resamples_)}},
          {"coasts", {static_cast<double>(coasts_)}}};
}

bool ParticleFilter::set_measurement_covariance(const Eigen::Ref<const Eigen::MatrixXd> &R) {
  if (!accepts_measurement_covariance(R))
    return false;
  next_.R = R;
  return true;
}

bool ParticleFilter::set_raw_reading(const RawReading &reading) {
  if (!accepts_raw_reading(reading))
    return false;
  next_.raw = reading;
  return true;
}

std::pair<State, StateCov> ParticleFilter::moments() const {
  const State mean = x_ * w_;
  const Particles d = x_.colwise() - mean;
  return {mean, d * w_.asDiagonal() * d.transpose()};
}

void ParticleFilter::propagate(double dt) {
  if (dt == 0)
    return;
  const double q = p_.process_noise;
  for (Eigen::Index i = 0; i < x_.cols(); ++i)
    for (int k = 0; k < 3; ++k) { // an acceleration held over the step (Bar-Shalom 6.3.2)
      const double a = q * normal_(rng_);
      x_(k, i) += dt * x_(3 + k, i) + dt * dt / 2 * a;
      x_(3 + k, i) += dt * a;
    }
}

void ParticleFilter::weigh(const Eigen::Vector3d &z) {
  const Eigen::Index n = x_.cols();
  Eigen::VectorXd log_w = w_.array().log();
  if (next_.raw) {
    const RawReading &r = *next_.raw;
    const bool rr = uses_range_rate(r, p_.range_rate);
    for (Eigen::Index i = 0; i < n; ++i) {
      const RadarReading h = radar_reading(RadarState(x_.col(i)), r.site, rr);
      const double er = (r.range - h[0]) / r.range_sigma,
                   ea = std::remainder(r.azimuth - h[1], 2 * M_PI) / r.azimuth_sigma,
                   ee = (r.elevation - h[2]) / r.elevation_sigma;
      double d2 = er * er + ea * ea + ee * ee;
      if (rr) {
        const double ed = (*r.range_rate - h[3]) / *r.range_rate_sigma;
        d2 += ed * ed;
      }
      log_w[i] -= d2 / 2;
    }
  } else {
    const auto [p, R] = next_.point(z, p_.measurement_noise);
    const Eigen::LLT<Eigen::Matrix3d> llt(R);
    if (llt.info() != Eigen::Success)
      throw std::runtime_error("pf: a measurement covariance that is not positive definite");
    for (Eigen::Index i = 0; i < n; ++i)
      log_w[i] -= llt.matrixL().solve(Eigen::Vector3d(p - x_.col(i).head<3>())).squaredNorm() / 2;
  }
  const double top = log_w.maxCoeff();
  if (!std::isfinite(top))
    throw std::runtime_error("pf: every particle's weight is zero or not finite");
  w_ = (log_w.array() - top).exp();
  w_ /= w_.sum();
  ++updates_;
}

void ParticleFilter::resample() {
  const Eigen::Index n = x_.cols();
  if (1.0 / w_.squaredNorm() >= p_.resample_threshold * static_cast<double>(n))
    return;
  // Systematic: one uniform offset, n evenly spaced points through the CDF.
  const double u0 = std::uniform_real_distribution<double>(0.0, 1.0)(rng_) / n;
  Particles y(6, n);
  double cdf = w_[0];
  Eigen::Index j = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double u = u0 + static_cast<double>(i) / n;
    while (u > cdf && j < n - 1)
      cdf += w_[++j];
    y.col(i) = x_.col(j);
  }
  x_ = std::move(y);
  // Roughening (Gordon, Salmond and Smith 1993, sec. 4.1): jitter of std
  // K E n^{-1/d} per state, E the particles' spread in it, so copies of one
  // particle part again.
  if (p_.roughening > 0) {
    const double scale = p_.roughening * std::pow(static_cast<double>(n), -1.0 / 6);
    for (int k = 0; k < 6; ++k) {
      const double spread = x_.row(k).maxCoeff() - x_.row(k).minCoeff();
      for (Eigen::Index i = 0; i < n; ++i)
        x_(k, i) += scale * spread * normal_(rng_);
    }
  }
  w_.setConstant(1.0 / n);
  ++resamples_;
}

const Eigen::VectorXd *ParticleFilter::step(double t, const Eigen::Ref<const Eigen::VectorXd> &obs,
                                            bool valid, double t_next) {
  if (valid && (obs.size() != 3 || !obs.allFinite()))
    valid = false;
  if (!initialised_) {
    if (valid)
      first_.emplace_back(t, next_.point(obs, p_.measurement_noise));
    next_.clear();
    if (first_.size() < 2)
      return nullptr;
    const auto [mean, P] = two_point_start(first_[0], first_[1], "pf");
    const Eigen::LLT<StateCov> llt(P);
    if (llt.info() != Eigen::Success)
      throw std::runtime_error("pf: the first measurements' covariance is not positive definite");
    const Eigen::Index n = p_.particles;
    x_.resize(6, n);
    for (Eigen::Index i = 0; i < n; ++i) {
      State u;
      for (int k = 0; k < 6; ++k)
        u[k] = normal_(rng_);
      x_.col(i) = mean + llt.matrixL() * u;
    }
    w_ = Eigen::VectorXd::Constant(n, 1.0 / static_cast<double>(n));
    initialised_ = true; // at the second point's time, t
    first_.clear();
  } else {
    propagate(t - t_);
    if (valid) {
      weigh(obs);
      resample();
    } else
      ++coasts_;
    next_.clear();
  }
  t_ = t;
  dt_next_ = t_next - t_;
  auto [x, P] = moments();
  carry(x, P, dt_next_, p_.process_noise);
  prediction_ = x.head<3>();
  covariance_ = P.topLeftCorner<3, 3>();
  return &prediction_;
}

bool ParticleFilter::forecast(const std::vector<double> &times, Forecast &out) {
  if (!initialised_)
    return false;
  const auto [x, P] = moments();
  forecast_positions(x, P, t_, dt_next_, times, out, [this](State &y, StateCov &Q, double dt) {
    carry(y, Q, dt, p_.process_noise);
  });
  return true;
}

const Eigen::VectorXd *ParticleFilter::estimate() const {
  if (!initialised_)
    return nullptr;
  estimate_ = x_.topRows<3>() * w_;
  return &estimate_;
}

} // namespace chaostrack::predictor
