#pragma once
// A tracker's run: its scans and truths (tracking_scans.cpp), and the
// scoring of each tracker on them (tracking_scoring.cpp).
#include "chaostrack/scenarios/run/tracking_run.hpp"

namespace chaostrack::scenarios {

// Fills r.scans, r.truths, r.interval, the counts, and the Pd and clutter
// density PDA and JPDA take (the tracker's where given).
void build_tracking_scans(const Scenario &scenario, const RunOptions &options, TrackingResult &r);
// GOSPA per scan and its means, the track metrics per target, false tracks
// and the holding tracks' RMSE per horizon, from run.tracks; `forecasts[k]`
// holds per track id at scan k its predictions at the run's horizons
// (column i for scan k + horizons[i]).
struct TrackForecasts {
  std::vector<long> ids;
  std::vector<Eigen::MatrixXd> predictions; // 3 x horizons
  std::vector<std::vector<bool>> valid;
  // Per track and horizon: the stated covariance (empty: none) and whether it is its own.
  std::vector<std::vector<Eigen::MatrixXd>> covariances;
  std::vector<std::vector<bool>> own;
};
void score_tracker(const TrackingResult &r, const std::vector<TrackForecasts> &forecasts,
                   const metrics::GospaParameters &gospa, TrackerRun &run);

} // namespace chaostrack::scenarios
