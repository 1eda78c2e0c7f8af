#pragma once
// The tracking room: joint probabilistic data association (JPDA; Fortmann,
// Bar-Shalom and Scheffe 1983; Bar-Shalom, Daum and Huang 2009, sec.
// "JPDAF") of several Kalman-family tracks with one scan. Tracks that share
// a gated detection form a cluster; within it a joint event gives each track
// at most one detection and each detection at most one track, with weight
//   prod over assigned pairs (Pd N_tj) x prod over tracks left out
//   (1 - Pd Pg) x lambda^(detections left to clutter),
// and beta_tj is the weight of the events pairing t with j over them all.
// Each track is then updated as PDA does with its own betas. A cluster with
// more joint events than `max_events` is not enumerated: its betas are the
// marginals of loopy belief propagation over the association (Williams and
// Lau 2014, "Approximate evaluation of marginal association probabilities
// with belief propagation", IEEE TAES 50(4), Eqs. (28)-(30); it converges,
// and is PDA exactly for a track alone), iterated until the messages move
// by less than 1e-12 or 1000 times. Against the exact enumeration, on
// random clusters of 2-3 tracks all in one another's gates, its betas
// differ by 0.022 on average and 0.22 at most (loopy propagation is exact
// on trees only). With no clutter a track's miss weighs 1e-12 of the largest
// likelihood there, so that no weight is 0. Clusters of tracks far apart
// are independent: JPDA of two tracks without a shared detection is two PDAs.
#include "chaostrack/predictor/tracking/association.hpp"
#include "chaostrack/predictor/tracking/pda.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace chaostrack::predictor::tracking {

struct KalmanTrack {
  Eigen::VectorXd state;
  Eigen::MatrixXd covariance, measurement, noise; // P, H, R
};

struct JpdaResult {
  std::vector<PdaUpdate> tracks;  // per track, in order
  std::size_t clusters = 0;       // clusters with a detection
  std::size_t approximated = 0;   // of those, past max_events: cheap JPDA
  std::size_t largest_events = 0; // the most joint events enumerated in a cluster
};

// The association weights alone, for tracks of any predictor: per track
// its gated detections (indices into the scan, ascending), beta for each and
// beta_none. A track whose S is not positive definite gates nothing.
struct JpdaWeights {
  std::vector<std::vector<long>> detections;
  std::vector<std::vector<double>> beta;
  std::vector<double> beta_none;
  std::size_t clusters = 0, approximated = 0, largest_events = 0; // as JpdaResult's
};
JpdaWeights jpda_weights(const std::vector<PredictedMeasurement> &tracks,
                         const std::vector<Eigen::VectorXd> &detections,
                         const PdaParameters &parameters, double threshold,
                         std::size_t max_events = 100000);

// Detections outside every gate (d^2 > threshold) are clutter. Throws
// std::invalid_argument as pda_update does, and for a threshold that is not
// finite and > 0 or max_events < 1.
JpdaResult jpda_update(const std::vector<KalmanTrack> &tracks,
                       const std::vector<Eigen::VectorXd> &detections,
                       const PdaParameters &parameters, double threshold,
                       std::size_t max_events = 100000);

} // namespace chaostrack::predictor::tracking
