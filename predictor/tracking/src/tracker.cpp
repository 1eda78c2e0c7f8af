#include "chaostrack/predictor/tracking/tracker.hpp"

#include "chaostrack/predictor/calibration/calibrated_predictor.hpp"
#include "chaostrack/predictor/parameter_table.hpp"
#include "chaostrack/predictor/seeds.hpp"
#include "chaostrack/predictor/tracking/association.hpp"
#include "chaostrack/predictor/tracking/jpda.hpp"

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace chaostrack::predictor::tracking {

void TrackerOptions::validate() const {
  if (association != "gnn" && association != "nearest" && association != "pda" &&
      association != "jpda")
    throw std::invalid_argument(fmt::format(
        "tracker association must be nearest, gnn, pda or jpda, got '{}'", association));
  gate_threshold(gate_probability, 1); // throws naming a probability outside (0, 1)
  if (!(max_speed > 0) || !std::isfinite(max_speed))
    throw std::invalid_argument(fmt::format("tracker max_speed must be > 0, got {}", max_speed));
  if (confirm_scans < 1 || confirm_hits < 1 || confirm_hits > confirm_scans)
    throw std::invalid_argument(
        fmt::format("tracker confirmation needs 1 <= confirm_hits <= confirm_scans, got {} of {}",
                    confirm_hits, confirm_scans));
  if (delete_misses < 1)
    throw std::invalid_argument(
        fmt::format("tracker delete_misses must be >= 1, got {}", delete_misses));
  if (!(max_position_std > 0))
    throw std::invalid_argument(
        fmt::format("tracker max_position_std must be > 0, got {}", max_position_std));
  PdaParameters{detection_probability, 1.0, clutter_density}.validate();
  if (max_events < 1)
    throw std::invalid_argument("tracker max_events must be >= 1");
}

Tracker::Tracker(Factory make, RunInfo info, TrackerOptions options, std::uint64_t seed)
    : make_(std::move(make)), info_(std::move(info)), o_(std::move(options)), seed_(seed) {
  o_.validate();
  const auto d = info_.measurement_covariance.rows();
  if (d < 1 || info_.measurement_covariance.cols() != d)
    throw std::invalid_argument("a tracker needs the detections' covariance R (d x d)");
  threshold_ = gate_threshold(o_.gate_probability, static_cast<int>(d));
}

void Tracker::scan(double t, const std::vector<Eigen::VectorXd> &detections, double t_next,
                   const std::vector<Eigen::MatrixXd> *noise) {
  const auto d = info_.measurement_covariance.rows();
  for (const auto &z : detections)
    if (z.size() != d || !z.allFinite())
      throw std::invalid_argument(fmt::format(
          "tracker: a detection of {} values at t = {} (R is {} x {})", z.size(), t, d, d));
  if (noise && noise->size() != detections.size())
    throw std::invalid_argument(fmt::format("tracker: {} covariances for {} detections at t = {}",
                                            noise->size(), detections.size(), t));
  Eigen::MatrixXd R = info_.measurement_covariance;
  if (noise && !noise->empty()) {
    R.setZero();
    for (const auto &c : *noise)
      R += c;
    R /= static_cast<double>(noise->size());
  }
  // Each track's predicted measurement for this scan.
  std::vector<PredictedMeasurement> predicted;
  for (const auto &k : tracks_) {
    if (k.predicts && k.states_covariance) {
      predicted.push_back({k.prediction, k.region_is_measurement
                                             ? k.covariance
                                             : Eigen::MatrixXd(k.covariance + R)});
    } else {
      const double r = o_.max_speed * std::max(t - k.last_detection_t, 1e-9);
      predicted.push_back({k.predicts ? k.prediction : k.last_detection,
                           Eigen::MatrixXd::Identity(d, d) * (r * r / threshold_)});
    }
  }
  // Confirmed tracks first, on every detection; then tentative ones (GNN,
  // or nearest neighbour) on those left; then what is still left starts
  // tracks (track maintenance before initiation, as Stone Soup's
  // MultiMeasurementInitiator holds its tracks).
  std::vector<bool> taken(detections.size(), false);
  std::vector<std::size_t> confirmed, tentative;
  for (std::size_t i = 0; i < tracks_.size(); ++i)
    (tracks_[i].status == TrackStatus::confirmed ? confirmed : tentative).push_back(i);
  auto pick = [&](const std::vector<std::size_t> &which) {
    std::vector<PredictedMeasurement> out;
    for (std::size_t i : which)
      out.push_back(predicted[i]);
    return out;
  };
  const Eigen::VectorXd none = Eigen::VectorXd::Zero(d);
  // One detection, or none, per track of `which` among the detections not taken.
  auto assign = [&](const std::vector<std::size_t> &which, bool optimal) {
    std::vector<std::size_t> free;
    std::vector<Eigen::VectorXd> left;
    for (std::size_t j = 0; j < detections.size(); ++j)
      if (!taken[j]) {
        free.push_back(j);
        left.push_back(detections[j]);
      }
    const auto tracks = pick(which);
    const Assignment a = optimal ? global_nearest_neighbour(tracks, left, threshold_)
                                 : nearest_neighbour(tracks, left, threshold_);
    for (std::size_t q = 0; q < which.size(); ++q) {
      const long local = a.detection[q];
      const std::size_t j = local >= 0 ? free[static_cast<std::size_t>(local)] : 0;
      if (local >= 0)
        taken[j] = true;
      step(tracks_[which[q]], t, local >= 0 ? detections[j] : none, local >= 0, t_next,
           local >= 0 && noise ? &(*noise)[j] : nullptr);
    }
  };
  if (o_.association == "gnn" || o_.association == "nearest") {
    assign(confirmed, o_.association == "gnn");
  } else {
    const PdaParameters g{o_.detection_probability, o_.gate_probability, o_.clutter_density};
    const auto tracks = pick(confirmed);
    JpdaWeights w;
    if (o_.association == "jpda") {
      w = jpda_weights(tracks, detections, g, threshold_, o_.max_events);
    } else { // PDA: each track on its own
      for (const auto &p : tracks) {
        const auto one = jpda_weights({p}, detections, g, threshold_, o_.max_events);
        w.detections.push_back(one.detections[0]);
        w.beta.push_back(one.beta[0]);
        w.beta_none.push_back(one.beta_none[0]);
        w.clusters += one.clusters;
      }
    }
    clusters_ += w.clusters;
    approximated_ += w.approximated;
    for (std::size_t q = 0; q < confirmed.size(); ++q) {
      for (std::size_t e = 0; e < w.detections[q].size(); ++e) // likelier the track's than none
        if (w.beta[q][e] > w.beta_none[q])
          taken[static_cast<std::size_t>(w.detections[q][e])] = true;
      step_weighted(tracks_[confirmed[q]], t, detections, w.detections[q], w.beta[q],
                    w.beta_none[q], t_next, R);
    }
  }
  assign(tentative, o_.association != "nearest");
  // Deletion: a tentative track past its confirmation window, a confirmed
  // one after too many misses in a row or past the covariance bound.
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                               [&](const Track &k) {
                                 if (k.status == TrackStatus::tentative)
                                   return k.scans >= o_.confirm_scans;
                                 if (k.misses_in_a_row >= o_.delete_misses)
                                   return true;
                                 return k.states_covariance &&
                                        std::sqrt(std::max(
                                            0.0, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(
                                                     k.covariance, Eigen::EigenvaluesOnly)
                                                     .eigenvalues()
                                                     .maxCoeff())) > o_.max_position_std;
                               }),
                tracks_.end());
  // Initiation: each detection no track took starts a tentative track.
  for (std::size_t j = 0; j < detections.size(); ++j) {
    if (taken[j])
      continue;
    Track k = start_track(t);
    step(k, t, detections[j], true, t_next, noise ? &(*noise)[j] : nullptr);
    tracks_.push_back(std::move(k));
  }
}

Track Tracker::start_track(double t) {
  Track k;
  k.id = next_id_++;
  k.born = t;
  k.predictor = make_(derive_seed(seed_, {static_cast<std::uint64_t>(k.id)}) & kMaxSeed);
  const auto d = info_.measurement_covariance.rows();
  if (!k.predictor || k.predictor->dimension() != d)
    throw std::invalid_argument(
        fmt::format("tracker: the factory gave no predictor of dimension {}", d));
  k.predictor->prepare(info_);
  return k;
}

void Tracker::step(Track &k, double t, const Eigen::VectorXd &z, bool hit, double t_next,
                   const Eigen::MatrixXd *R) {
  const Eigen::VectorXd *next = nullptr;
  try {
    if (hit && R)
      k.predictor->set_measurement_covariance(*R);
    next = k.predictor->step(t, z, hit, t_next);
  } catch (const std::exception &e) {
    throw std::runtime_error(
        fmt::format("track {}: its predictor failed at t = {}: {}", k.id, t, e.what()));
  }
  if (hit) {
    k.last_detection = z;
    k.last_detection_t = t;
  }
  after_step(k, next, t, hit);
}

void Tracker::step_weighted(Track &k, double t, const std::vector<Eigen::VectorXd> &detections,
                            const std::vector<long> &gated, const std::vector<double> &beta,
                            double beta_none, double t_next, const Eigen::MatrixXd &R) {
  const auto d = info_.measurement_covariance.rows();
  const bool update = !gated.empty() && beta_none < 1;
  bool hit = false; // some detection likelier the target's than none
  for (double b : beta)
    hit = hit || b > beta_none;
  const Eigen::VectorXd *next = nullptr;
  Eigen::MatrixXd Z(d, static_cast<Eigen::Index>(gated.size()));
  for (std::size_t i = 0; i < gated.size(); ++i)
    Z.col(static_cast<Eigen::Index>(i)) = detections[static_cast<std::size_t>(gated[i])];
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(d);
  if (update)
    weighted_detection(Z, beta, mean);
  try {
    if (!update) {
      next = k.predictor->step(t, mean, false, t_next);
    } else if (k.predictor->takes_associated()) {
      k.predictor->set_measurement_covariance(R);
      next = k.predictor->step_associated(t, Z, beta, beta_none, t_next);
    } else {
      // The detection's mean and spread given that one of them is the target's.
      Eigen::MatrixXd spread = Eigen::MatrixXd::Zero(d, d);
      for (std::size_t i = 0; i < gated.size(); ++i) {
        const Eigen::VectorXd e = Z.col(static_cast<Eigen::Index>(i)) - mean;
        spread += beta[i] * e * e.transpose();
      }
      k.predictor->set_measurement_covariance(R + spread / (1 - beta_none));
      next = k.predictor->step(t, mean, true, t_next);
    }
  } catch (const std::exception &e) {
    throw std::runtime_error(
        fmt::format("track {}: its predictor failed at t = {}: {}", k.id, t, e.what()));
  }
  if (update) {
    k.last_detection = mean;
    k.last_detection_t = t;
  }
  after_step(k, next, t, hit);
}

void Tracker::after_step(Track &k, const Eigen::VectorXd *next, double t, bool hit) {
  const auto d = info_.measurement_covariance.rows();
  const Eigen::VectorXd *filtered = k.predictor->estimate();
  k.gate_covariance = k.states_covariance ? k.covariance : Eigen::MatrixXd();
  if (filtered && filtered->size() == d && filtered->allFinite())
    k.estimate = *filtered;
  else
    k.estimate = hit ? k.last_detection : (k.predicts ? k.prediction : k.last_detection);
  k.hit = hit;
  if (hit) {
    ++k.hits;
    k.misses_in_a_row = 0;
  } else {
    ++k.misses_in_a_row;
  }
  ++k.scans;
  (void)t;
  k.predicts = next && next->size() == d && next->allFinite();
  if (k.predicts)
    k.prediction = *next;
  const Eigen::MatrixXd *P = k.predictor->covariance();
  k.states_covariance = k.predicts && P && P->rows() == d && P->cols() == d && P->allFinite();
  if (k.states_covariance)
    k.covariance = *P;
  const auto *calibrated = dynamic_cast<const CalibratedPredictor *>(k.predictor.get());
  k.region_is_measurement = calibrated && calibrated->issued(0) != RegionSource::own;
  if (k.status == TrackStatus::tentative && k.hits >= o_.confirm_hits) {
    k.status = TrackStatus::confirmed;
    ++confirmed_;
  }
  k.forecast_valid = false;
}

void Tracker::forecast(const std::vector<double> &times) {
  const auto d = info_.measurement_covariance.rows();
  for (auto &k : tracks_) {
    k.forecast_valid = false;
    if (!k.predicts || times.empty())
      continue;
    const auto *calibrated = dynamic_cast<const CalibratedPredictor *>(k.predictor.get());
    k.forecasts.resize(d, static_cast<Eigen::Index>(times.size()));
    k.forecasts.col(0) = k.prediction;
    k.forecast_covariances.assign(times.size(), Eigen::MatrixXd());
    k.forecast_own.assign(times.size(), false);
    if (k.states_covariance) {
      k.forecast_covariances[0] = k.covariance;
      k.forecast_own[0] = !k.region_is_measurement;
    }
    if (times.size() == 1) {
      k.forecast_valid = true;
      continue;
    }
    const std::vector<double> later(times.begin() + 1, times.end());
    try {
      if (!k.predictor->forecast(later, forecast_) || forecast_.mean.rows() != d ||
          forecast_.mean.cols() != static_cast<Eigen::Index>(later.size()) ||
          !forecast_.mean.allFinite())
        continue;
    } catch (const std::exception &e) {
      throw std::runtime_error(
          fmt::format("track {}: its predictor's forecast failed: {}", k.id, e.what()));
    }
    k.forecasts.rightCols(static_cast<Eigen::Index>(later.size())) = forecast_.mean;
    k.forecast_valid = true;
    if (forecast_.covariance.size() == later.size())
      for (std::size_t i = 0; i < later.size(); ++i)
        if (forecast_.covariance[i].rows() == d && forecast_.covariance[i].cols() == d &&
            forecast_.covariance[i].allFinite()) {
          k.forecast_covariances[i + 1] = forecast_.covariance[i];
          k.forecast_own[i + 1] = !calibrated || calibrated->issued(i + 1) == RegionSource::own;
        }
  }
}

Eigen::MatrixXd Tracker::confirmed_estimates() const {
  const auto d = info_.measurement_covariance.rows();
  long n = 0;
  for (const auto &k : tracks_)
    n += k.status == TrackStatus::confirmed ? 1 : 0;
  Eigen::MatrixXd out(n, d);
  long row = 0;
  for (const auto &k : tracks_)
    if (k.status == TrackStatus::confirmed)
      out.row(row++) = k.estimate.transpose();
  return out;
}

} // namespace chaostrack::predictor::tracking
