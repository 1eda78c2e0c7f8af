#pragma once
// The tracking room: a multi-target tracker made of any predictors. Each
// track owns a predictor instance (built by the caller's factory, so any
// registered type, a Python or an external one, can track); a scan's
// detections are gated against each track's predicted measurement and
// associated, the confirmed tracks' first, then the tentative ones' (GNN, or
// nearest neighbour) on the detections left; each track is stepped with its
// detection(s), or with none; detections no track took start tentative
// tracks.
//
// The gate of a track: S = P + R where its predictor states a covariance P
// of its prediction (a calibrated region, which is already one for the
// measurement, is S itself); otherwise (a new track, or a predictor that
// states none) a ball of radius max_speed x (t - its last detection's t)
// about its prediction (its last detection while it predicts nothing),
// S = r^2 / threshold I, so that d^2 <= threshold is |nu| <= r.
//
// Association of the confirmed tracks: nearest (each track in turn), gnn
// (optimal assignment), pda (each track weighs the detections in its gate
// on its own) or jpda (the weights of the joint events; jpda.hpp). Under PDA and JPDA a
// Kalman-family predictor updates exactly (Predictor::step_associated);
// any other gets the beta-weighted mean of its detections, with their
// spread about that mean added to R (set_measurement_covariance, where it
// takes one): the mean and covariance of the target's detection given that
// one of them is its.
//
// Track management: a tentative track is confirmed once it has `confirm_hits`
// detections within its first `confirm_scans` scans and deleted if it has not
// by then; a confirmed track is deleted after `delete_misses` scans in a row
// without a detection, or once the largest standard deviation of its stated
// prediction passes `max_position_std`. (M of N: Blackman and Popoli 1999,
// sec. 3.3.) Under PDA and JPDA every track is updated by the detections in
// its gate, but a scan is a hit only where one of them is likelier the
// target's than none is (beta_i > beta_0), and only such detections are
// kept from starting tracks; the others may be new targets (the rule of
// Stone Soup's mixture tracker, stonesoup/tracker/simple.py).
#include "chaostrack/predictor/predictor.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace chaostrack::predictor::tracking {

struct TrackerOptions {
  std::string association = "gnn"; // nearest | gnn | pda | jpda
  double gate_probability = 0.99;  // in (0, 1)
  double max_speed = 100;          // m/s: the gate of a track without a covariance
  int confirm_hits = 3, confirm_scans = 4;
  int delete_misses = 3;
  double max_position_std = std::numeric_limits<double>::infinity(); // m
  // PDA and JPDA: Pd in (0, 1] and the clutter density (per unit volume of
  // measurement space, >= 0); JPDA's bound on the joint events of a cluster.
  double detection_probability = 0.9;
  double clutter_density = 0;
  std::size_t max_events = 100000;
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
  // After the last scan: its predictor's filtered estimate, else its
  // detection (a hit) or its prediction for this scan; and the covariance
  // of that prediction, which gated it (empty where none was stated).
  Eigen::VectorXd estimate;
  Eigen::MatrixXd gate_covariance;
  bool hit = false; // took a detection in the last scan
  Eigen::VectorXd last_detection;
  double last_detection_t = 0;
  std::unique_ptr<Predictor> predictor;
  // Its prediction for the next scan and that prediction's covariance, where stated.
  Eigen::VectorXd prediction;
  Eigen::MatrixXd covariance;
  bool predicts = false, states_covariance = false;
  bool region_is_measurement = false; // covariance is a calibrated region (S, not P)
  // Tracker::forecast's: column i its prediction at times[i], where valid;
  // its covariance where stated (empty otherwise), and whether that is the
  // predictor's own (not a calibrated region, which is one for the measurement).
  Eigen::MatrixXd forecasts;
  bool forecast_valid = false;
  std::vector<Eigen::MatrixXd> forecast_covariances;
  std::vector<bool> forecast_own;
};

class Tracker {
public:
  // `make(seed)`: a new track's predictor, seeded per track (the tracker's
  // seed and the track's id); `info` is what each is prepared with, and its
  // measurement_covariance is R (d x d).
  using Factory = std::function<std::unique_ptr<Predictor>(std::uint64_t seed)>;
  Tracker(Factory make, RunInfo info, TrackerOptions options, std::uint64_t seed = 1);

  // One scan at t, the next one at t_next. `noise`, where given, is each
  // detection's covariance (one per detection), which its update takes;
  // gating takes R, or the mean of the scan's. Throws std::invalid_argument
  // for a detection of another dimension than R's, and std::runtime_error
  // naming the track whose predictor fails.
  void scan(double t, const std::vector<Eigen::VectorXd> &detections, double t_next,
            const std::vector<Eigen::MatrixXd> *noise = nullptr);
  // After a scan: each track's predictions at `times` (ascending, after the
  // scan's t), from its predictor's forecast (the first time may be t_next,
  // whose prediction it already has).
  void forecast(const std::vector<double> &times);

  const std::vector<Track> &tracks() const { return tracks_; }
  // The confirmed tracks' estimates after the last scan, one row each.
  Eigen::MatrixXd confirmed_estimates() const;
  long tracks_started() const { return next_id_ - 1; }
  long tracks_confirmed() const { return confirmed_; }
  // JPDA: clusters with a detection, and those past max_events (approximated).
  std::size_t clusters() const { return clusters_; }
  std::size_t approximated_clusters() const { return approximated_; }

private:
  // Steps track k's predictor with z (or none) and takes its prediction,
  // covariance, counts and confirmation.
  void step(Track &k, double t, const Eigen::VectorXd &z, bool hit, double t_next,
            const Eigen::MatrixXd *R);
  // The same with several detections, weighted (PDA, JPDA).
  void step_weighted(Track &k, double t, const std::vector<Eigen::VectorXd> &detections,
                     const std::vector<long> &gated, const std::vector<double> &beta,
                     double beta_none, double t_next, const Eigen::MatrixXd &R);
  void after_step(Track &k, const Eigen::VectorXd *next, double t, bool hit);
  Track start_track(double t);
  Factory make_;
  RunInfo info_;
  TrackerOptions o_;
  std::uint64_t seed_;
  double threshold_ = 0;
  std::vector<Track> tracks_;
  long next_id_ = 1, confirmed_ = 0;
  std::size_t clusters_ = 0, approximated_ = 0;
  Forecast forecast_;
};

} // namespace chaostrack::predictor::tracking
