#pragma once
// The tracking room: a multi-target tracker made of any predictors. Each
// track owns a predictor instance (built by the caller's factory, so any
// registered type, a Python or an external one, can track); a scan's
// detections are gated against each track's predicted measurement and
// associated (nearest neighbour or GNN); each track is stepped with its
// detection, or with none; detections no track took start tentative tracks.
//
// The gate of a track: S = P + R where its predictor states a covariance P
// of its prediction; otherwise (a new track, or a predictor that states
// none) a ball of radius max_speed x (t - its last detection's t) about its
// last detection, S = r^2 / threshold I, so that d^2 <= threshold is |nu| <= r.
//
// Track management: a tentative track is confirmed once it has `confirm_hits`
// detections within its first `confirm_scans` scans and deleted if it has not
// by then; a confirmed track is deleted after `delete_misses` scans in a row
// without a detection. (M of N: Blackman and Popoli 1999, sec. 3.3.)
#include "chaostrack/predictor/predictor.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace chaostrack::predictor::tracking {

struct TrackerOptions {
  std::string association = "gnn"; // gnn | nearest
  double gate_probability = 0.99;  // in (0, 1)
  double max_speed = 100;          // m/s: the gate of a track without a covariance
  int confirm_hits = 3, confirm_scans = 4;
  int delete_misses = 3;
  // Throws std::invalid_argument naming the offending option and value.
  void validate() const;
};

enum class TrackStatus { tentative, confirmed };

struct Track {
  long id = 0;
  TrackStatus status = TrackStatus::tentative;
  double born = 0;         // t of its first detection
  int scans = 0, hits = 0; // scans it has lived through, detections it took
  int misses_in_a_row = 0;
  Eigen::VectorXd estimate; // its latest detection, or its prediction for this scan
  Eigen::VectorXd last_detection;
  double last_detection_t = 0;
  std::unique_ptr<Predictor> predictor;
  // Its prediction for the next scan and that prediction's covariance, where stated.
  Eigen::VectorXd prediction;
  Eigen::MatrixXd covariance;
  bool predicts = false, states_covariance = false;
};

class Tracker {
public:
  // `make(seed)`: a new track's predictor, seeded per track (the tracker's
  // seed and the track's id); `info` is what each is prepared with, and its
  // measurement_covariance is R (d x d).
  using Factory = std::function<std::unique_ptr<Predictor>(std::uint64_t seed)>;
  Tracker(Factory make, RunInfo info, TrackerOptions options, std::uint64_t seed = 1);

  // One scan at t, the next one at t_next. Throws std::invalid_argument for
  // a detection of another dimension than R's, and std::runtime_error naming
  // the track whose predictor fails.
  void scan(double t, const std::vector<Eigen::VectorXd> &detections, double t_next);

  const std::vector<Track> &tracks() const { return tracks_; }
  // The confirmed tracks' estimates after the last scan, one row each.
  Eigen::MatrixXd confirmed_estimates() const;
  long tracks_started() const { return next_id_ - 1; }
  long tracks_confirmed() const { return confirmed_; }

private:
  // Steps track k's predictor with z (or none) and takes its prediction,
  // covariance, counts and confirmation.
  void step(Track &k, double t, const Eigen::VectorXd &z, bool hit, double t_next);
  Factory make_;
  RunInfo info_;
  TrackerOptions o_;
  std::uint64_t seed_;
  double threshold_ = 0;
  std::vector<Track> tracks_;
  long next_id_ = 1, confirmed_ = 0;
};

} // namespace chaostrack::predictor::tracking
