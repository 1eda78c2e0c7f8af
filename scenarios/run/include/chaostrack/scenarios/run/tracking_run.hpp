#pragma once
// The run room: a tracker's run. Every target is simulated (or recorded
// detections loaded) and sensed as a single-target run senses its source;
// per scan the targets' detections and the sensor's false alarms form one
// unordered set, whose origins are kept for scoring only. Each predictor of
// the scenario tracks in a tracker of its own, all on the same scans; each
// is scored by GOSPA per scan and by track metrics per target, and the
// track holding a target (by the GOSPA assignment) is scored at the run's
// horizons as a single-target run scores its predictor.
#include "chaostrack/metrics/gospa.hpp"
#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/scenarios/run/series.hpp"
#include "chaostrack/scenarios/tracks/detections.hpp"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace chaostrack::scenarios {

// A target's truth at the scan times: row k its position where alive[k].
struct TargetTruthSeries {
  std::string id;
  Eigen::MatrixXd position; // scans x 3
  std::vector<bool> alive;
};

struct TrackSnapshot {
  long id = 0;
  bool confirmed = false;
  bool hit = false;           // took a detection this scan
  Eigen::Vector3d estimate;   // its estimate after the scan
  Eigen::Matrix3d covariance; // of its prediction for this scan (its gate's P); NaN if none
  long target = -1;           // the target (index) GOSPA assigned it to, or -1
};

struct TargetTrackMetrics {
  std::string id;
  long scans_alive = 0, scans_held = 0;    // held: assigned to a confirmed track
  std::optional<double> time_to_confirmed; // s from its first scan alive to its first held
  long breaks = 0;                         // held, then not, while alive (and held again or not)
  long id_switches = 0;                    // held by another track than the one that held it last
  double held_share() const { return scans_alive ? double(scans_held) / double(scans_alive) : 0.0; }
  // Per run horizon: the RMSE (3-D) of the holding track's prediction
  // issued at scan k for scan k + h, and how many it rests on.
  std::vector<double> rmse;
  std::vector<long> scored;
  // Of those with a stated region: the share whose truth is inside its 95 %
  // ellipsoid, and the mean NEES over those where it is the predictor's own
  // Gaussian (3 when consistent); NaN where there is none.
  std::vector<double> coverage_95, nees;
  std::vector<long> with_region, with_own;
};

struct TrackerRun {
  std::string name, type;
  predictor::Parameters parameters;
  std::vector<std::vector<TrackSnapshot>> tracks; // per scan, after it
  std::vector<metrics::Gospa> gospa;              // per scan
  std::vector<double> ospa;
  double mean_gospa = 0, mean_ospa = 0;
  // Means per scan of GOSPA's parts (of d^p; alpha = 2) and counts.
  double mean_localisation = 0, mean_missed = 0, mean_false = 0;
  double mean_missed_count = 0, mean_false_count = 0;
  std::vector<TargetTrackMetrics> targets;
  long tracks_started = 0, tracks_confirmed = 0;
  // Confirmed tracks assigned to no target in more than half of their
  // confirmed scans, and their mean confirmed life.
  long false_tracks = 0;
  double false_track_life = 0; // s
  std::vector<double> rmse;    // per horizon, over every target's scored predictions
  std::vector<long> scored;
  std::size_t clusters = 0, approximated_clusters = 0; // JPDA's
  double time_per_scan_us = 0;
};

struct TrackingResult {
  std::string scenario;
  std::uint64_t seed = 0;
  Scenario resolved;
  double interval = 0; // s between scans
  std::vector<DetectionScan> scans;
  std::vector<TargetTruthSeries> truths;
  std::vector<int> horizons;                             // in scans, ascending, 1 first
  double detection_probability = 1, clutter_density = 0; // what PDA/JPDA took
  // R: the mean of the detections' covariances (a Gaussian sensor's is every
  // detection's), what gates take where a scan states none; 1e-6 m^2 is
  // added to a noise-free one (a gate of about a millimetre).
  Eigen::Matrix3d noise = Eigen::Matrix3d::Identity();
  std::size_t detections = 0, false_alarms = 0;
  std::vector<TrackerRun> trackers;
};

// Throws ScenarioError for a scenario without a tracker, no detection in
// any scan, or targets whose sampling differs; std::runtime_error naming
// the track whose predictor fails.
TrackingResult run_tracking(const Scenario &scenario, const RunOptions &options = {});
// Its phases, for the benchmarks: the scans alone (no tracker run yet),
// then the tracker of predictor `index` over them, unscored.
TrackingResult tracking_scans(const Scenario &scenario, const RunOptions &options = {});
TrackerRun track_scans(const TrackingResult &scans, std::size_t index);

} // namespace chaostrack::scenarios
