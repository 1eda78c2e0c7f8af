#pragma once
// The tracking room: which detection of a scan belongs to which track.
// Each track states a predicted measurement and its covariance S = P + R
// (its own covariance, or its calibrated region, plus the detection's);
// a detection is in a track's gate where its squared Mahalanobis distance
// d^2 = nu^T S^-1 nu, nu = z - z_hat, is at most the chi-square quantile of
// the gate probability (Bar-Shalom, Willett and Tian, "Tracking and Data
// Fusion", sec. 2.3). Global nearest neighbour (GNN) assigns each track at
// most one gated detection and each detection at most one track, minimising
// the sum of d^2 over the pairs plus the gate's threshold for each track left
// without one (Blackman and Popoli 1999, sec. 6.2: the auction, or here
// dlib's Hungarian algorithm, on the matrix augmented with a "missed"
// column per track).
#include <Eigen/Core>

#include <vector>

namespace chaostrack::predictor::tracking {

// A track's predicted measurement: its mean and S = P + R (positive definite).
struct PredictedMeasurement {
  Eigen::VectorXd mean;
  Eigen::MatrixXd innovation_covariance;
};

// The squared distance of detection z from each track, +inf where S is not
// positive definite or the dimensions differ.
double squared_distance(const PredictedMeasurement &track, const Eigen::VectorXd &z);

// The gate's threshold: the chi-square quantile of `probability` (in (0, 1))
// for `dimension` degrees of freedom. Throws std::invalid_argument naming a
// probability outside (0, 1).
double gate_threshold(double probability, int dimension);

// Each track's gated detections as (index, d^2), ascending by index. From
// 32 detections of one dimension on, each gate is searched in a k-d tree of
// the scan (nanoflann): a gated detection lies within sqrt(threshold
// lambda_max(S)) of the predicted measurement, since d^2 >= |nu|^2 /
// lambda_max; so not every pair is tried. A track whose S is not positive
// definite gates nothing.
std::vector<std::vector<std::pair<long, double>>>
gate_detections(const std::vector<PredictedMeasurement> &tracks,
                const std::vector<Eigen::VectorXd> &detections, double threshold);

struct Assignment {
  std::vector<long> detection; // per track: the detection assigned, or -1
  double cost = 0;             // sum of d^2 over the pairs + the threshold per unassigned track
};

// GNN: the assignment of least cost among the gated pairs, optimal to within
// (tracks + detections) threshold 2^-40 (dlib's algorithm needs integer
// costs: they are scaled by 2^40 / threshold and rounded; `cost` is
// recomputed from the exact distances). Throws std::invalid_argument for a
// threshold that is not finite and > 0.
Assignment global_nearest_neighbour(const std::vector<PredictedMeasurement> &tracks,
                                    const std::vector<Eigen::VectorXd> &detections,
                                    double threshold);

// Nearest neighbour, each track on its own in turn (tracks in order): the
// gated detection of least d^2 not taken by an earlier track. The cheap
// baseline GNN improves on where gates overlap.
Assignment nearest_neighbour(const std::vector<PredictedMeasurement> &tracks,
                             const std::vector<Eigen::VectorXd> &detections, double threshold);

} // namespace chaostrack::predictor::tracking
