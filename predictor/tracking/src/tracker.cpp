#include "chaostrack/predictor/tracking/tracker.hpp"

#include "chaostrack/predictor/parameter_table.hpp"
#include "chaostrack/predictor/seeds.hpp"
#include "chaostrack/predictor/tracking/association.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace chaostrack::predictor::tracking {

void TrackerOptions::validate() const {
  if (association != "gnn" && association != "nearest")
    throw std::invalid_argument(
        fmt::format("tracker association must be gnn or nearest, got '{}'", association));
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
}

Tracker::Tracker(Factory make, RunInfo info, TrackerOptions options, std::uint64_t seed)
    : make_(std::move(make)), info_(std::move(info)), o_(std::move(options)), seed_(seed) {
  o_.validate();
  const auto d = info_.measurement_covariance.rows();
  if (d < 1 || info_.measurement_covariance.cols() != d)
    throw std::invalid_argument("a tracker needs the detections' covariance R (d x d)");
  threshold_ = gate_threshold(o_.gate_probability, static_cast<int>(d));
}

void Tracker::scan(double t, const std::vector<Eigen::VectorXd> &detections, double t_next) {
  const auto d = info_.measurement_covariance.rows();
  for (const auto &z : detections)
    if (z.size() != d || !z.allFinite())
      throw std::invalid_argument(fmt::format(
          "tracker: a detection of {} values at t = {} (R is {} x {})", z.size(), t, d, d));
  // Each track's predicted measurement for this scan.
  std::vector<PredictedMeasurement> predicted;
  for (const auto &k : tracks_) {
    if (k.predicts && k.states_covariance) {
      predicted.push_back({k.prediction, k.covariance + info_.measurement_covariance});
    } else {
      const double r = o_.max_speed * std::max(t - k.last_detection_t, 1e-9);
      predicted.push_back({k.predicts ? k.prediction : k.last_detection,
                           Eigen::MatrixXd::Identity(d, d) * (r * r / threshold_)});
    }
  }
  const Assignment a = o_.association == "gnn"
                           ? global_nearest_neighbour(predicted, detections, threshold_)
                           : nearest_neighbour(predicted, detections, threshold_);
  std::vector<bool> taken(detections.size(), false);
  const Eigen::VectorXd none = Eigen::VectorXd::Zero(d);
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    const long j = a.detection[i];
    if (j >= 0)
      taken[static_cast<std::size_t>(j)] = true;
    step(tracks_[i], t, j >= 0 ? detections[static_cast<std::size_t>(j)] : none, j >= 0, t_next);
  }
  // Deletion: a tentative track past its confirmation window, a confirmed
  // one after too many misses in a row.
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                               [&](const Track &k) {
                                 return k.status == TrackStatus::tentative
                                            ? k.scans >= o_.confirm_scans
                                            : k.misses_in_a_row >= o_.delete_misses;
                               }),
                tracks_.end());
  // Initiation: each detection no track took starts a tentative track.
  for (std::size_t j = 0; j < detections.size(); ++j) {
    if (taken[j])
      continue;
    Track k;
    k.id = next_id_++;
    k.born = t;
    k.predictor = make_(derive_seed(seed_, {static_cast<std::uint64_t>(k.id)}) & kMaxSeed);
    if (!k.predictor || k.predictor->dimension() != d)
      throw std::invalid_argument(
          fmt::format("tracker: the factory gave no predictor of dimension {}", d));
    k.predictor->prepare(info_);
    step(k, t, detections[j], true, t_next);
    tracks_.push_back(std::move(k));
  }
}

void Tracker::step(Track &k, double t, const Eigen::VectorXd &z, bool hit, double t_next) {
  const auto d = info_.measurement_covariance.rows();
  const Eigen::VectorXd *next = nullptr;
  try {
    next = k.predictor->step(t, z, hit, t_next);
  } catch (const std::exception &e) {
    throw std::runtime_error(
        fmt::format("track {}: its predictor failed at t = {}: {}", k.id, t, e.what()));
  }
  k.estimate = hit ? z : (k.predicts ? k.prediction : k.last_detection);
  if (hit) {
    k.last_detection = z;
    k.last_detection_t = t;
    ++k.hits;
    k.misses_in_a_row = 0;
  } else {
    ++k.misses_in_a_row;
  }
  ++k.scans;
  k.predicts = next && next->size() == d && next->allFinite();
  if (k.predicts)
    k.prediction = *next;
  const Eigen::MatrixXd *P = k.predictor->covariance();
  k.states_covariance = k.predicts && P && P->rows() == d && P->cols() == d && P->allFinite();
  if (k.states_covariance)
    k.covariance = *P;
  if (k.status == TrackStatus::tentative && k.hits >= o_.confirm_hits) {
    k.status = TrackStatus::confirmed;
    ++confirmed_;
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
