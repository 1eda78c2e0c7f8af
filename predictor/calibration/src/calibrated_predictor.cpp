#include "chaostrack/predictor/calibration/calibrated_predictor.hpp"

#include "chaostrack/predictor/parameters.hpp"

#include <boost/math/distributions/chi_squared.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace chaostrack::predictor {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

// `target` (-inf once resolved) is the time `t` of a measurement.
bool same_time(double target, double t) {
  return std::abs(target - t) <= 1e-9 * std::max(1.0, std::abs(t));
}
} // namespace

CalibratedPredictor::CalibratedPredictor(std::unique_ptr<Predictor> inner, CalibrationSpec spec)
    : inner_(std::move(inner)), spec_(std::move(spec)) {
  spec_.validate();
}

void CalibratedPredictor::prepare(const RunInfo &info) {
  inner_->prepare(info);
  const int d = inner_->dimension();
  chi2_ = boost::math::quantile(boost::math::chi_squared(d), spec_.coverage);
  // Enough errors for a shape, and for split conformal's quantile to be
  // finite: (1 - alpha) / alpha scores.
  const double alpha = 1 - spec_.coverage;
  min_errors_ = std::max<long>({2L * d, 10L, static_cast<long>(std::ceil((1 - alpha) / alpha))});
  const int most_ahead = info.horizons.empty() ? 1 : info.horizons.back();
  // A prediction waits its horizon and the latest a measurement arrives.
  const std::size_t slots = static_cast<std::size_t>(most_ahead + info.late_samples + 4);
  const std::vector<double> gammas =
      spec_.method == "agaci" ? aggregated_gammas() : std::vector<double>{spec_.gamma};
  horizons_.clear();
  for (std::size_t i = 0; i < std::max<std::size_t>(info.horizons.size(), 1); ++i) {
    Horizon h{Horizon::Decision::undecided,
              ConformalLevels(spec_.coverage, gammas),
              Eigen::MatrixXd::Zero(d, spec_.window),
              0,
              Eigen::MatrixXd::Zero(d, d),
              std::vector<Issued>(slots),
              0,
              Eigen::MatrixXd::Zero(d, d)};
    for (auto &p : h.pending) {
      p.mean.setZero(d);
      p.shape_inverse.setZero(d, d);
      p.radii.resize(gammas.size());
    }
    horizons_.push_back(std::move(h));
  }
  shape_.setZero(d, d);
  llt_ = Eigen::LLT<Eigen::MatrixXd>(d);
  error_.setZero(d);
  scores_.reserve(static_cast<std::size_t>(spec_.window));
}

bool CalibratedPredictor::calibrated(std::size_t i) const {
  return i < horizons_.size() && horizons_[i].decision == Horizon::Decision::calibrated;
}

void CalibratedPredictor::add_error(Horizon &h, const Eigen::VectorXd &e) {
  const auto W = h.errors.cols();
  const auto slot = static_cast<Eigen::Index>(h.errors_seen % W);
  if (h.errors_seen >= W)
    h.second_moment.noalias() -= h.errors.col(slot) * h.errors.col(slot).transpose();
  h.errors.col(slot) = e;
  h.second_moment.noalias() += e * e.transpose();
  ++h.errors_seen;
  if (h.errors_seen % W == 0) // afresh once per window: no drift from the differences
    h.second_moment.noalias() = h.errors * h.errors.transpose();
}

const Eigen::MatrixXd *CalibratedPredictor::issue(Horizon &h, double target,
                                                  const Eigen::Ref<const Eigen::VectorXd> &mean,
                                                  const Eigen::MatrixXd *own) {
  if (h.decision == Horizon::Decision::undecided)
    h.decision = spec_.mode == CalibrationSpec::Mode::always || !own ? Horizon::Decision::calibrated
                                                                     : Horizon::Decision::own;
  if (h.decision == Horizon::Decision::own)
    return own;
  Issued &slot = h.pending[h.next_slot];
  h.next_slot = (h.next_slot + 1) % h.pending.size();
  slot.target = target;
  slot.mean = mean;
  slot.region = false;
  const auto d = mean.size();
  const long n = std::min<long>(h.errors_seen, h.errors.cols());
  if (n < min_errors_)
    return nullptr; // too few errors yet: no region, and no outcome
  // S: the errors' second moment (their bias included), kept positive definite.
  shape_ = h.second_moment / static_cast<double>(n);
  shape_.diagonal().array() += 1e-9 * shape_.trace() / static_cast<double>(d) + 1e-300;
  llt_.compute(shape_);
  slot.shape_inverse.setIdentity();
  llt_.solveInPlace(slot.shape_inverse);
  // The kept errors' scores under this S, e^T S^-1 e, column by column.
  scores_.resize(static_cast<std::size_t>(n));
  // A loop over raw columns, not a product: d is small, and GEMM's packing
  // costs more. The form is symmetric: each pair a < b once, doubled.
  const Eigen::MatrixXd &W = slot.shape_inverse;
  const double *E = h.errors.data(); // column-major: error c at E + c d
  double *out = scores_.data();
  if (d == 3) { // the usual x, y, z, unrolled
    const double w00 = W(0, 0), w11 = W(1, 1), w22 = W(2, 2), w10 = W(1, 0), w20 = W(2, 0),
                 w21 = W(2, 1);
    for (long c = 0; c < n; ++c) {
      const double *e = E + 3 * c;
      out[c] = w00 * e[0] * e[0] + w11 * e[1] * e[1] + w22 * e[2] * e[2] +
               2 * (w10 * e[0] * e[1] + w20 * e[0] * e[2] + w21 * e[1] * e[2]);
    }
  } else {
    for (long c = 0; c < n; ++c) {
      const double *e = E + d * c;
      double score = 0;
      for (Eigen::Index a = 0; a < d; ++a) {
        double row = W(a, a) * e[a];
        for (Eigen::Index b = 0; b < a; ++b)
          row += 2 * W(a, b) * e[b];
        score += e[a] * row;
      }
      out[c] = score;
    }
  }
  slot.radius = h.levels.radius(scores_, slot.radii);
  double r = slot.radius;
  if (r == kInf) // ACI's whole space: a region covering every kept error
    r = 1e6 * std::max(1.0, *std::max_element(scores_.begin(), scores_.end()));
  // ACI's empty region (r = -inf), or all scores 0: a region all but empty.
  r = std::max(r, 1e-12);
  slot.region = true;
  h.region = shape_ * (r / chi2_);
  return &h.region;
}

void CalibratedPredictor::resolve(double t, const Eigen::Ref<const Eigen::VectorXd> &z) {
  for (auto &h : horizons_) {
    if (h.decision != Horizon::Decision::calibrated)
      continue;
    for (auto &p : h.pending) {
      if (!same_time(p.target, t))
        continue;
      error_ = z - p.mean;
      if (p.region) // its score under the S it was issued with
        h.levels.update(error_.dot(p.shape_inverse * error_), p.radii, p.radius);
      add_error(h, error_);
      p.target = -kInf;
      break;
    }
  }
}

const Eigen::VectorXd *
CalibratedPredictor::step(double t, const Eigen::Ref<const Eigen::VectorXd> &observation,
                          bool valid, double t_next) {
  if (valid)
    resolve(t, observation);
  next_covariance_ = nullptr;
  const Eigen::VectorXd *next = inner_->step(t, observation, valid, t_next);
  if (next && !horizons_.empty())
    next_covariance_ = issue(horizons_.front(), t_next, *next, inner_->covariance());
  return next;
}

bool CalibratedPredictor::forecast(const std::vector<double> &times, Forecast &out) {
  if (!inner_->forecast(times, out))
    return false;
  const auto T = times.size();
  if (static_cast<std::size_t>(out.mean.cols()) != T || out.mean.rows() != dimension())
    return true; // the run discards it
  const bool own = out.covariance.size() == T;
  const auto d = out.mean.rows();
  if (!own) { // none (yet), each NaN: in place when the sizes allow
    out.covariance.resize(T);
    for (auto &c : out.covariance)
      c.setConstant(d, d, std::nan(""));
  }
  for (std::size_t j = 0; j < T && j + 1 < horizons_.size(); ++j) {
    const Eigen::MatrixXd *given =
        own && out.covariance[j].allFinite() ? &out.covariance[j] : nullptr;
    const Eigen::MatrixXd *region = issue(horizons_[j + 1], times[j], out.mean.col(j), given);
    if (region != given) {
      if (region)
        out.covariance[j] = *region;
      else
        out.covariance[j].setConstant(std::nan(""));
    }
  }
  return true;
}

bool CalibratedPredictor::insert(double t, const Eigen::Ref<const Eigen::VectorXd> &observation) {
  resolve(t, observation);
  return inner_->insert(t, observation);
}

} // namespace chaostrack::predictor
