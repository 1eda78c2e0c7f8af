#include "chaostrack/predictor/calibration/calibrated_predictor.hpp"

#include "chaostrack/predictor/parameters.hpp"

#include <boost/math/distributions/binomial.hpp>
#include <boost/math/distributions/chi_squared.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>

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

namespace {
// The table for (window, alpha), computed once per process: a tracker
// prepares a calibration for every track it starts, and the quantiles cost
// about a millisecond a table.
std::vector<long> most_misses_table(int window, double alpha) {
  static std::mutex mutex;
  static std::map<std::pair<int, double>, std::vector<long>> tables;
  const std::lock_guard<std::mutex> lock(mutex);
  auto &table = tables[{window, alpha}];
  if (table.empty()) {
    table.assign(static_cast<std::size_t>(window) + 1, 0);
    for (int n = 1; n <= window; ++n)
      table[static_cast<std::size_t>(n)] =
          static_cast<long>(boost::math::quantile(boost::math::binomial(n, alpha), 1 - 1e-5));
  }
  return table;
}
} // namespace

void CalibratedPredictor::prepare(const RunInfo &info) {
  inner_->prepare(info);
  const int d = inner_->dimension();
  chi2_ = boost::math::quantile(boost::math::chi_squared(d), spec_.coverage);
  // Enough errors for a shape, and for split conformal's quantile to be
  // finite: (1 - alpha) / alpha scores.
  const double alpha = 1 - spec_.coverage;
  min_errors_ = std::max<long>({2L * d, 10L, static_cast<long>(std::ceil((1 - alpha) / alpha))});
  // most_misses_[n]: the 1 - 1e-5 quantile of binomial(n, alpha). Strict,
  // as the test is made after every outcome; an overconfident region's
  // misses (a third or more, as analog's own spread) pass it soon.
  most_misses_ = most_misses_table(spec_.window, alpha);
  measurement_covariance_ = info.measurement_covariance;
  const int most_ahead = info.horizons.empty() ? 1 : info.horizons.back();
  // A prediction waits its horizon and the latest a measurement arrives.
  const std::size_t slots = static_cast<std::size_t>(most_ahead + info.late_samples + 4);
  const bool tracking = spec_.method == "quantile-tracking";
  const std::vector<double> gammas =
      spec_.method == "agaci" ? aggregated_gammas() : std::vector<double>{spec_.gamma};
  horizons_.clear();
  for (std::size_t i = 0; i < std::max<std::size_t>(info.horizons.size(), 1); ++i) {
    // Outcomes h samples ahead overlap: about one in h is independent.
    const int ahead = i < info.horizons.size() ? std::max(info.horizons[i], 1) : 1;
    Horizon h{ConformalLevels(spec_.coverage, gammas,
                              tracking ? ConformalLevels::Rule::quantile_tracking
                                       : ConformalLevels::Rule::aci),
              Eigen::MatrixXd::Zero(d, spec_.window),
              0,
              Eigen::MatrixXd::Zero(d, d),
              std::vector<Issued>(slots),
              0,
              Eigen::MatrixXd::Zero(d, d),
              {},
              0,
              true,
              RegionSource::none,
              ahead};
    for (auto &p : h.pending) {
      p.mean.setZero(d);
      p.shape_inverse.setZero(d, d);
      p.own_inverse.setZero(d, d);
      p.radii.resize(gammas.size());
    }
    horizons_.push_back(std::move(h));
  }
  shape_.setZero(d, d);
  own_total_.setZero(d, d);
  llt_ = Eigen::LLT<Eigen::MatrixXd>(d);
  error_.setZero(d);
  scores_.reserve(static_cast<std::size_t>(spec_.window));
}

bool CalibratedPredictor::set_measurement_covariance(const Eigen::Ref<const Eigen::MatrixXd> &R) {
  measurement_covariance_ = R;
  return inner_->set_measurement_covariance(R);
}

RegionSource CalibratedPredictor::issued(std::size_t i) const {
  return i < horizons_.size() ? horizons_[i].last : RegionSource::none;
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

bool CalibratedPredictor::calibrate(Horizon &h, Issued &slot) {
  const auto d = slot.mean.size();
  const long n = std::min<long>(h.errors_seen, h.errors.cols());
  if (n < min_errors_)
    return false; // too few errors yet: no region, and no outcome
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
  slot.region = true;
  double r = slot.radius;
  if (r == kInf) // ACI's whole space, stated as a region covering every kept error
    r = 1e6 * std::max(1.0, *std::max_element(scores_.begin(), scores_.end()));
  // ACI's empty region (r = -inf), or all scores 0: a region all but empty.
  r = std::max(r, 1e-12);
  h.region = shape_ * (r / chi2_);
  return true;
}

const Eigen::MatrixXd *CalibratedPredictor::issue(Horizon &h, double target,
                                                  const Eigen::Ref<const Eigen::VectorXd> &mean,
                                                  const Eigen::MatrixXd *own) {
  Issued &slot = h.pending[h.next_slot];
  h.next_slot = (h.next_slot + 1) % h.pending.size();
  slot.target = target;
  slot.mean = mean;
  slot.region = false;
  slot.own = false;
  // The calibration learns from every prediction, whichever region is stated.
  const bool calibrated = calibrate(h, slot);
  if (own && spec_.mode == CalibrationSpec::Mode::automatic) {
    // The own region's outcome, for the trust test: against P + R. Judged
    // only while trusted (distrust is for the rest of the run) and where the
    // run gave R (RunInfo, or per measurement): without it a consistent
    // filter would seem overconfident by the sensor's noise.
    if (h.own_trusted && measurement_covariance_.rows() == own->rows() &&
        measurement_covariance_.cols() == own->cols()) {
      own_total_ = *own + measurement_covariance_;
      llt_.compute(own_total_);
      if (llt_.info() == Eigen::Success) {
        slot.own_inverse.setIdentity();
        llt_.solveInPlace(slot.own_inverse);
        slot.own = slot.own_inverse.allFinite();
      }
    }
    if (h.own_trusted || !calibrated) {
      h.last = RegionSource::own;
      return own;
    }
    h.last = slot.radius == kInf ? RegionSource::whole_space : RegionSource::corrected;
    return &h.region;
  }
  if (!calibrated) {
    h.last = RegionSource::none;
    return nullptr;
  }
  h.last = slot.radius == kInf ? RegionSource::whole_space : RegionSource::calibrated;
  return &h.region;
}

void CalibratedPredictor::judge_own(Horizon &h, bool miss) {
  h.own_misses.push_back(miss);
  h.own_missed += miss ? 1 : 0;
  if (static_cast<long>(h.own_misses.size()) > spec_.window) {
    h.own_missed -= h.own_misses.front() ? 1 : 0;
    h.own_misses.pop_front();
  }
  const auto n = static_cast<long>(h.own_misses.size());
  if (n < min_errors_)
    return;
  // Judged on the independent share: n / h outcomes, misses / h of them.
  const long independent = std::max<long>(1, n / h.ahead);
  // Or, over a full window, a miss rate above alpha + 0.1: at long horizons
  // the independent share is too small for the first test to see it.
  const bool full = n >= spec_.window;
  const double rate = static_cast<double>(h.own_missed) / static_cast<double>(n);
  if (h.own_trusted &&
      (h.own_missed / h.ahead > most_misses_[static_cast<std::size_t>(independent)] ||
       (full && rate > (1 - spec_.coverage) + 0.1)))
    h.own_trusted = false; // for the rest of the run: a region that misled once may again
}

void CalibratedPredictor::resolve(double t, const Eigen::Ref<const Eigen::VectorXd> &z) {
  for (auto &h : horizons_) {
    for (auto &p : h.pending) {
      if (!same_time(p.target, t))
        continue;
      error_ = z - p.mean;
      if (p.region) // its score under the S it was issued with
        h.levels.update(error_.dot(p.shape_inverse * error_), p.radii, p.radius);
      if (p.own)
        judge_own(h, !(error_.dot(p.own_inverse * error_) <= chi2_));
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
  return issue_next(inner_->step(t, observation, valid, t_next), t_next);
}

const Eigen::VectorXd *
CalibratedPredictor::step_associated(double t, const Eigen::Ref<const Eigen::MatrixXd> &detections,
                                     const std::vector<double> &beta, double beta_none,
                                     double t_next) {
  Eigen::VectorXd mean;
  if (weighted_detection(detections, beta, mean))
    resolve(t, mean);
  next_covariance_ = nullptr;
  return issue_next(inner_->step_associated(t, detections, beta, beta_none, t_next), t_next);
}

const Eigen::VectorXd *CalibratedPredictor::issue_next(const Eigen::VectorXd *next, double t_next) {
  if (!horizons_.empty())
    horizons_.front().last = RegionSource::none;
  if (next && !horizons_.empty()) {
    const Eigen::MatrixXd *own = inner_->covariance();
    if (own && (own->rows() != next->size() || own->cols() != next->size() || !own->allFinite()))
      own = nullptr; // the run refuses or drops it where it is scored
    next_covariance_ = issue(horizons_.front(), t_next, *next, own);
  }
  return next;
}

bool CalibratedPredictor::forecast(const std::vector<double> &times, Forecast &out) {
  for (std::size_t i = 1; i < horizons_.size(); ++i)
    horizons_[i].last = RegionSource::none;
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
    const auto &c = out.covariance[j];
    const Eigen::MatrixXd *given =
        own && c.rows() == d && c.cols() == d && c.allFinite() ? &c : nullptr;
    const Eigen::MatrixXd *region = issue(horizons_[j + 1], times[j], out.mean.col(j), given);
    if (region != given) {
      if (region)
        out.covariance[j] = *region;
      else
        out.covariance[j].setConstant(d, d, std::nan(""));
    }
  }
  return true;
}

bool CalibratedPredictor::insert(double t, const Eigen::Ref<const Eigen::VectorXd> &observation) {
  resolve(t, observation);
  return inner_->insert(t, observation);
}

} // namespace chaostrack::predictor
