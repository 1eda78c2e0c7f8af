// Gating and association: the gate's threshold in closed form, GNN against a
// brute-force search of every assignment on small random scans, and a scan
// where nearest neighbour, taking tracks in turn, pays more than GNN.
#include "chaostrack/predictor/tracking/association.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

using namespace chaostrack::predictor::tracking;

namespace {
PredictedMeasurement at(std::initializer_list<double> mean, double variance) {
  PredictedMeasurement p;
  p.mean = Eigen::Map<const Eigen::VectorXd>(mean.begin(), static_cast<Eigen::Index>(mean.size()));
  p.innovation_covariance = variance * Eigen::MatrixXd::Identity(p.mean.size(), p.mean.size());
  return p;
}
Eigen::VectorXd z(std::initializer_list<double> v) {
  return Eigen::Map<const Eigen::VectorXd>(v.begin(), static_cast<Eigen::Index>(v.size()));
}

// Every pair's gating, by squared_distance, and the least cost over every
// partial injection of the tracks into their gated detections: the brute
// force GNN is checked against.
std::vector<std::vector<std::pair<std::size_t, double>>>
every_pair(const std::vector<PredictedMeasurement> &tracks,
           const std::vector<Eigen::VectorXd> &scan, double threshold) {
  std::vector<std::vector<std::pair<std::size_t, double>>> gate(tracks.size());
  for (std::size_t i = 0; i < tracks.size(); ++i)
    for (std::size_t j = 0; j < scan.size(); ++j)
      if (const double d = squared_distance(tracks[i], scan[j]); d <= threshold)
        gate[i].emplace_back(j, d);
  return gate;
}
double least_cost(const std::vector<std::vector<std::pair<std::size_t, double>>> &gate,
                  std::size_t detections, double threshold) {
  double best = INFINITY;
  std::vector<bool> used(detections, false);
  std::function<void(std::size_t, double)> search = [&](std::size_t i, double cost) {
    if (i == gate.size()) {
      best = std::min(best, cost);
      return;
    }
    search(i + 1, cost + threshold);
    for (const auto &[j, d] : gate[i])
      if (!used[j]) {
        used[j] = true;
        search(i + 1, cost + d);
        used[j] = false;
      }
  };
  search(0, 0);
  return best;
}
} // namespace

TEST(Association, TheGateIsTheChiSquareQuantileAndTheDistanceMahalanobis) {
  // Two degrees of freedom: P(d^2 <= x) = 1 - exp(-x / 2), so x = -2 ln(1 - p).
  EXPECT_NEAR(gate_threshold(0.99, 2), -2 * std::log(0.01), 1e-9);
  EXPECT_THROW(gate_threshold(1.0, 2), std::invalid_argument);
  EXPECT_THROW(gate_threshold(0.0, 2), std::invalid_argument);
  EXPECT_THROW(gate_threshold(NAN, 2), std::invalid_argument);
  PredictedMeasurement t = at({0, 0}, 1);
  t.innovation_covariance << 4, 0, 0, 1;
  EXPECT_DOUBLE_EQ(squared_distance(t, z({2, 1})), 1 + 1); // 2^2 / 4 + 1^2 / 1
  t.innovation_covariance << 1, 2, 2, 1;                   // not positive definite
  EXPECT_EQ(squared_distance(t, z({2, 1})), INFINITY);
  EXPECT_EQ(squared_distance(at({0, 0}, 1), z({1, 2, 3})), INFINITY);
}

TEST(Association, GnnPaysLessThanNearestNeighbourWhereGatesOverlap) {
  // Tracks at 0 and 1 (S = 1), detections at 0.6 and -1.5, threshold 9:
  // nearest neighbour gives 0.6 to the first track (0.36) and -1.5 to the
  // second (6.25): 6.61; GNN crosses them, 2.25 + 0.16 = 2.41.
  const std::vector<PredictedMeasurement> tracks = {at({0}, 1), at({1}, 1)};
  const std::vector<Eigen::VectorXd> scan = {z({0.6}), z({-1.5})};
  const auto nn = nearest_neighbour(tracks, scan, 9);
  EXPECT_EQ(nn.detection, (std::vector<long>{0, 1}));
  EXPECT_NEAR(nn.cost, 6.61, 1e-12);
  const auto gnn = global_nearest_neighbour(tracks, scan, 9);
  EXPECT_EQ(gnn.detection, (std::vector<long>{1, 0}));
  EXPECT_NEAR(gnn.cost, 2.41, 1e-12);
  // A detection outside every gate is nobody's; a track without one pays the threshold.
  const auto far = global_nearest_neighbour({at({0}, 1)}, {z({5})}, 9);
  EXPECT_EQ(far.detection, (std::vector<long>{-1}));
  EXPECT_EQ(far.cost, 9);
  EXPECT_TRUE(global_nearest_neighbour({}, {z({5})}, 9).detection.empty());
  EXPECT_EQ(global_nearest_neighbour({at({0}, 1)}, {}, 9).detection, (std::vector<long>{-1}));
  EXPECT_THROW(global_nearest_neighbour(tracks, scan, 0), std::invalid_argument);
}

TEST(Association, GnnMatchesABruteForceSearchOnSmallRandomScans) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-4, 4);
  std::uniform_int_distribution<int> count(0, 5);
  const double threshold = gate_threshold(0.99, 2);
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<PredictedMeasurement> tracks(static_cast<std::size_t>(count(rng) % 5));
    for (auto &t : tracks) {
      t = at({u(rng), u(rng)}, 0.5 + 0.25 * (u(rng) + 4));
      t.innovation_covariance(0, 1) = t.innovation_covariance(1, 0) = 0.1 * u(rng);
    }
    std::vector<Eigen::VectorXd> scan(static_cast<std::size_t>(count(rng)));
    for (auto &d : scan)
      d = z({u(rng), u(rng)});
    const double best = least_cost(every_pair(tracks, scan, threshold), scan.size(), threshold);
    const auto gnn = global_nearest_neighbour(tracks, scan, threshold);
    EXPECT_NEAR(gnn.cost, best, 1e-9) << "trial " << trial;
    EXPECT_LE(gnn.cost, nearest_neighbour(tracks, scan, threshold).cost + 1e-9);
    // Each detection at most once, each pair inside its gate.
    std::vector<int> taken(scan.size(), 0);
    for (std::size_t i = 0; i < tracks.size(); ++i)
      if (const long j = gnn.detection[i]; j >= 0) {
        ++taken[static_cast<std::size_t>(j)];
        EXPECT_LE(squared_distance(tracks[i], scan[static_cast<std::size_t>(j)]), threshold);
      }
    for (int t : taken)
      EXPECT_LE(t, 1);
  }
}

TEST(Association, ManyDetectionsAreGatedThroughTheTreeAsByEveryPair) {
  // 300 detections, past the k-d tree's threshold: the gates found in the
  // tree give the assignment a search over every pair's distances gives.
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(-20, 20);
  const double threshold = gate_threshold(0.99, 2);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<PredictedMeasurement> tracks;
    for (int t = 0; t < 4; ++t) {
      tracks.push_back(at({u(rng) / 4, u(rng) / 4}, 1.0 + 0.1 * t));
      tracks.back().innovation_covariance(0, 1) = tracks.back().innovation_covariance(1, 0) = 0.3;
    }
    std::vector<Eigen::VectorXd> scan;
    for (int j = 0; j < 300; ++j)
      scan.push_back(z({u(rng), u(rng)}));
    const double best = least_cost(every_pair(tracks, scan, threshold), scan.size(), threshold);
    EXPECT_NEAR(global_nearest_neighbour(tracks, scan, threshold).cost, best, 1e-9)
        << "trial " << trial;
  }
}
