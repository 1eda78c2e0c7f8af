#include "chaostrack/predictor/ensemble/mixture.hpp"
#include "chaostrack/predictor/parameters.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace chaostrack::predictor {

void MixtureOptions::validate() const {
  if (!(share >= 0 && share < 1))
    throw ParameterError("share", fmt::format("share {} must be in [0, 1)", share));
  if (!(calibration_memory == 0 || calibration_memory >= 1) || !std::isfinite(calibration_memory))
    throw ParameterError(
        "calibration_memory",
        fmt::format("calibration_memory {} must be 0 or at least 1 sample", calibration_memory));
}

MixturePredictor::MixturePredictor(std::vector<std::unique_ptr<Predictor>> members,
                                   std::vector<std::string> labels, MixtureOptions options)
    : members_(std::move(members)), labels_(std::move(labels)), o_(options) {
  o_.validate();
  if (members_.empty())
    throw std::invalid_argument("mixture: no members");
  dimension_ = members_[0]->dimension();
  for (const auto &m : members_)
    if (m->dimension() != dimension_)
      throw std::invalid_argument(
          fmt::format("mixture: members predict {} and {} axes", dimension_, m->dimension()));
  labels_.resize(members_.size());
  // Share rates: alpha first (ties go to the first candidate: eta's bound, alpha).
  std::vector<double> shares = {o_.share};
  if (o_.calibrated && o_.calibrate_share && o_.share > 0)
    shares.insert(shares.end(), {o_.share / 10, o_.share / 100, 0.0});
  for (int j = 0; j <= (o_.calibrated ? o_.eta_steps : 0); ++j)
    for (double share : shares)
      candidates_.push_back({std::pow(4.0, j), share});
  prediction_.resize(dimension_);
  forget_ = o_.calibration_memory > 0 ? 1.0 - 1.0 / o_.calibration_memory : 1.0;
}

void MixturePredictor::prepare(const RunInfo &info) {
  late_samples_ = std::max(0, info.late_samples);
  RunInfo own = info;
  for (std::size_t i = 0; i < members_.size(); ++i) {
    own.label = info.label.empty() ? labels_[i] : info.label + "/" + labels_[i];
    members_[i]->prepare(own);
  }
}

std::vector<std::string> MixturePredictor::warnings() const {
  std::vector<std::string> all;
  for (const auto &m : members_)
    for (auto &w : m->warnings())
      all.push_back(std::move(w));
  return all;
}

bool MixturePredictor::insert(double t, const Eigen::Ref<const Eigen::VectorXd> &observation) {
  bool any = false;
  for (auto &m : members_)
    any = m->insert(t, observation) || any;
  if (observation.allFinite()) // the weights learn from it too
    score(t, observation);
  return any;
}

bool MixturePredictor::set_measurement_covariance(const Eigen::Ref<const Eigen::MatrixXd> &R) {
  bool any = false;
  for (auto &m : members_)
    any = m->set_measurement_covariance(R) || any;
  return any;
}

MixturePredictor::Horizon &MixturePredictor::horizon(int h) {
  auto it = horizons_.find(h);
  if (it == horizons_.end()) {
    const auto N = static_cast<Eigen::Index>(members_.size());
    const auto K = static_cast<Eigen::Index>(candidates_.size());
    Horizon fresh{Eigen::MatrixXd::Constant(N, K, 1.0 / static_cast<double>(N)),
                  Eigen::VectorXd::Zero(K), 0.0, nullptr};
    if (o_.rule == MixtureOptions::Rule::boa)
      fresh.aggregation = std::make_unique<BernsteinAggregation>(members_.size());
    else if (o_.rule == MixtureOptions::Rule::ml_poly)
      fresh.aggregation = std::make_unique<PolynomialAggregation>(members_.size());
    it = horizons_.emplace(h, std::move(fresh)).first;
  }
  return it->second;
}

int MixturePredictor::best_candidate(const Horizon &h) const {
  Eigen::Index best = 0;
  h.loss.minCoeff(&best); // ties: the smallest eta, the one with the bound
  return static_cast<int>(best);
}

Eigen::VectorXd MixturePredictor::weights_at(int h) const {
  const auto it = horizons_.find(h);
  if (it == horizons_.end())
    return Eigen::VectorXd::Constant(static_cast<Eigen::Index>(members_.size()),
                                     1.0 / static_cast<double>(members_.size()));
  if (it->second.aggregation) {
    const std::vector<double> &w = it->second.aggregation->weights();
    return Eigen::Map<const Eigen::VectorXd>(w.data(), static_cast<Eigen::Index>(w.size()));
  }
  return it->second.w.col(best_candidate(it->second));
}

Eigen::VectorXd MixturePredictor::mix(int h, const Eigen::MatrixXd &predictions,
                                      const std::vector<char> &has, Pending &pending) {
  Horizon &H = horizon(h);
  if (H.aggregation) { // the awake members, their weights renormalised
    const std::vector<double> &w = H.aggregation->weights();
    pending.mixed.setZero(dimension_, 1);
    double total = 0;
    for (std::size_t i = 0; i < members_.size(); ++i)
      if (has[i]) {
        pending.mixed.col(0) += w[i] * predictions.col(static_cast<Eigen::Index>(i));
        total += w[i];
      }
    pending.mixed.col(0) /= total; // > 0: the weights stay positive
    return pending.mixed.col(0);
  }
  const auto K = H.w.cols();
  pending.mixed.setZero(dimension_, K);
  for (Eigen::Index k = 0; k < K; ++k) {
    double total = 0;
    for (std::size_t i = 0; i < members_.size(); ++i)
      if (has[i]) {
        const double w = H.w(static_cast<Eigen::Index>(i), k);
        pending.mixed.col(k) += w * predictions.col(static_cast<Eigen::Index>(i));
        total += w;
      }
    pending.mixed.col(k) /= total; // > 0: exp(-eta (l - least)) keeps the least-loss weight
  }
  return pending.mixed.col(best_candidate(H));
}

void MixturePredictor::score(double time, const Eigen::VectorXd &z) {
  const auto N = static_cast<Eigen::Index>(members_.size());
  std::vector<double> loss(members_.size());
  // A prediction whose sample is older than any late one can be: missing.
  const double expired = t_ - tolerance_ - late_samples_ * (t_next_ - t_);
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (it->time < expired) { // its sample was missing: nothing to learn
      it = pending_.erase(it);
      continue;
    }
    if (std::abs(it->time - time) > tolerance_) {
      ++it;
      continue;
    }
    Horizon &H = horizon(it->horizon);
    if (H.aggregation) { // the gradient trick: r_i = 2 (p - z) . (p - p_i), 0 asleep
      const auto p = it->mixed.col(0);
      gradient_ = 2 * (p - z);
      regret_.assign(members_.size(), 0.0);
      for (Eigen::Index i = 0; i < N; ++i)
        if (it->has[static_cast<std::size_t>(i)])
          regret_[static_cast<std::size_t>(i)] = gradient_.dot(p - it->predictions.col(i));
      H.aggregation->update(regret_);
      it = pending_.erase(it);
      continue;
    }
    for (Eigen::Index i = 0; i < N; ++i)
      if (it->has[static_cast<std::size_t>(i)])
        loss[static_cast<std::size_t>(i)] = (it->predictions.col(i) - z).squaredNorm();
    for (Eigen::Index i = 0; i < N; ++i)
      if (it->has[static_cast<std::size_t>(i)])
        H.largest_error = std::max(H.largest_error, loss[static_cast<std::size_t>(i)]);
    for (Eigen::Index k = 0; k < H.w.cols(); ++k) {
      const double own = (it->mixed.col(k) - z).squaredNorm();
      H.loss[k] = forget_ * H.loss[k] + own; // discounted: a past spike does not rule forever
      if (H.largest_error > 0) {
        const auto &candidate = candidates_[static_cast<std::size_t>(k)];
        const double eta = candidate.eta / (2 * H.largest_error);
        double least = own; // exp(-eta (l - least)): no underflow of every weight
        for (Eigen::Index i = 0; i < N; ++i)
          if (it->has[static_cast<std::size_t>(i)])
            least = std::min(least, loss[static_cast<std::size_t>(i)]);
        for (Eigen::Index i = 0; i < N; ++i) {
          const double l = it->has[static_cast<std::size_t>(i)] ? loss[static_cast<std::size_t>(i)]
                                                                : own; // a sleeping expert
          H.w(i, k) *= std::exp(-eta * (l - least));
        }
        // Without sharing a weight can underflow for good: keep it positive.
        H.w.col(k) = H.w.col(k).cwiseMax(1e-300);
        H.w.col(k) /= H.w.col(k).sum();
      }
      const double share = candidates_[static_cast<std::size_t>(k)].share;
      H.w.col(k) = (1 - share) * H.w.col(k).array() + share / static_cast<double>(N);
    }
    it = pending_.erase(it);
  }
}

const Eigen::VectorXd *MixturePredictor::step(double t,
                                              const Eigen::Ref<const Eigen::VectorXd> &observation,
                                              bool valid, double t_next) {
  t_ = t;
  t_next_ = t_next;
  if (t_next > t)
    tolerance_ = 0.5 * (t_next - t);
  if (valid && observation.allFinite())
    score(t, observation);
  const auto N = static_cast<Eigen::Index>(members_.size());
  Pending p{
      t_next, 1, Eigen::MatrixXd::Zero(dimension_, N), std::vector<char>(members_.size()), {}};
  bool any = false;
  for (Eigen::Index i = 0; i < N; ++i)
    if (const Eigen::VectorXd *next =
            members_[static_cast<std::size_t>(i)]->step(t, observation, valid, t_next)) {
      p.predictions.col(i) = *next;
      p.has[static_cast<std::size_t>(i)] = next->allFinite() ? 1 : 0;
      any = any || p.has[static_cast<std::size_t>(i)];
    }
  has_covariance_ = false;
  if (!any)
    return nullptr;
  prediction_ = mix(1, p.predictions, p.has, p);
  // The mixture's covariance where every predicting member states one.
  const Eigen::VectorXd w = weights_at(1);
  double total = 0;
  covariance_.setZero(dimension_, dimension_);
  has_covariance_ = true;
  for (Eigen::Index i = 0; i < N && has_covariance_; ++i) {
    if (!p.has[static_cast<std::size_t>(i)])
      continue;
    const Eigen::MatrixXd *c = members_[static_cast<std::size_t>(i)]->covariance();
    has_covariance_ = c != nullptr;
    if (c) {
      const Eigen::VectorXd d = p.predictions.col(i) - prediction_;
      covariance_ += w[i] * (*c + d * d.transpose());
      total += w[i];
    }
  }
  if (has_covariance_)
    covariance_ /= total;
  pending_.push_back(std::move(p));
  return &prediction_;
}

const Eigen::MatrixXd *MixturePredictor::covariance() const {
  return has_covariance_ ? &covariance_ : nullptr;
}

bool MixturePredictor::forecast(const std::vector<double> &times, Forecast &out) {
  const auto N = static_cast<Eigen::Index>(members_.size());
  std::vector<Forecast> each(members_.size());
  std::vector<char> ok(members_.size());
  bool any = false, covariances = true;
  for (std::size_t i = 0; i < members_.size(); ++i) {
    ok[i] = members_[i]->forecast(times, each[i]) ? 1 : 0;
    any = any || ok[i];
    covariances = covariances && (!ok[i] || each[i].covariance.size() == times.size());
  }
  if (!any || times.empty())
    return false;
  const auto T = static_cast<Eigen::Index>(times.size());
  out.mean.resize(dimension_, T);
  out.covariance.assign(covariances ? times.size() : 0, Eigen::MatrixXd());
  const double dt = t_next_ - t_;
  for (Eigen::Index j = 0; j < T; ++j) {
    const double span = times[static_cast<std::size_t>(j)] - t_;
    const int h = dt > 0 ? std::max(1, static_cast<int>(std::lround(span / dt))) : 1;
    Pending p{times[static_cast<std::size_t>(j)], h, Eigen::MatrixXd::Zero(dimension_, N), ok, {}};
    for (Eigen::Index i = 0; i < N; ++i)
      if (ok[static_cast<std::size_t>(i)])
        p.predictions.col(i) = each[static_cast<std::size_t>(i)].mean.col(j);
    out.mean.col(j) = mix(h, p.predictions, p.has, p);
    if (covariances) {
      const Eigen::VectorXd w = weights_at(h);
      Eigen::MatrixXd c = Eigen::MatrixXd::Zero(dimension_, dimension_);
      double total = 0;
      for (Eigen::Index i = 0; i < N; ++i)
        if (ok[static_cast<std::size_t>(i)]) {
          const Eigen::VectorXd d = p.predictions.col(i) - out.mean.col(j);
          c += w[i] * (each[static_cast<std::size_t>(i)].covariance[static_cast<std::size_t>(j)] +
                       d * d.transpose());
          total += w[i];
        }
      out.covariance[static_cast<std::size_t>(j)] = c / total;
    }
    if (h > 1) // the one-step prediction is the step's, already waiting
      pending_.push_back(std::move(p));
  }
  return true;
}

const Eigen::VectorXd *MixturePredictor::component_weights() const {
  weights_ = weights_at(1);
  return &weights_;
}

Counters MixturePredictor::counters() const {
  Counters c;
  const Eigen::VectorXd w = weights_at(1);
  for (std::size_t i = 0; i < members_.size(); ++i) {
    c["weight_" + labels_[i]] = {w[static_cast<Eigen::Index>(i)]};
    for (const auto &[key, values] : members_[i]->counters())
      c[labels_[i] + "." + key] = values;
  }
  const auto it = horizons_.find(1);
  if (it != horizons_.end() && !it->second.aggregation)
    c["eta_index"] = {static_cast<double>(best_candidate(it->second))};
  return c;
}

} // namespace chaostrack::predictor
