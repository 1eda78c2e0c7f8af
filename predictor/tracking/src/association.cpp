#include "chaostrack/predictor/tracking/association.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <boost/math/distributions/chi_squared.hpp>
#include <dlib/optimization/max_cost_assignment.h>
#include <fmt/format.h>
#include <nanoflann.hpp>

#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <stdexcept>

namespace chaostrack::predictor::tracking {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kScale = 1099511627776.0; // 2^40
// From this many detections on, the gate is searched in a k-d tree of them.
constexpr std::size_t kTreeFrom = 32;

void check_threshold(double threshold) {
  if (!(threshold > 0) || !std::isfinite(threshold))
    throw std::invalid_argument(fmt::format("a gate threshold must be > 0, got {}", threshold));
}

// The detections as nanoflann's dataset (all of one dimension).
struct Points {
  const std::vector<Eigen::VectorXd> &z;
  std::size_t kdtree_get_point_count() const { return z.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const {
    return z[i][static_cast<Eigen::Index>(d)];
  }
  template <class Box> bool kdtree_get_bbox(Box &) const { return false; }
};
using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Points>,
                                                 Points, -1, std::size_t>;

} // namespace

std::vector<std::vector<std::pair<long, double>>>
gate_detections(const std::vector<PredictedMeasurement> &tracks,
                const std::vector<Eigen::VectorXd> &detections, double threshold) {
  check_threshold(threshold);
  std::vector<std::vector<std::pair<long, double>>> out(tracks.size());
  bool uniform = !detections.empty();
  for (const auto &z : detections)
    uniform = uniform && z.size() == detections.front().size() && z.allFinite();
  const Points points{detections};
  std::unique_ptr<Tree> tree;
  if (uniform && detections.size() >= kTreeFrom) {
    tree = std::make_unique<Tree>(static_cast<int>(detections.front().size()), points,
                                  nanoflann::KDTreeSingleIndexAdaptorParams(16));
    tree->buildIndex();
  }
  std::vector<std::pair<std::size_t, double>> found;
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    const auto &t = tracks[i];
    const auto n = t.mean.size();
    if (t.innovation_covariance.rows() != n || t.innovation_covariance.cols() != n ||
        !t.mean.allFinite())
      continue;
    const Eigen::LLT<Eigen::MatrixXd> llt(t.innovation_covariance);
    if (llt.info() != Eigen::Success)
      continue;
    const auto distance = [&](const Eigen::VectorXd &z) {
      return z.size() == n && z.allFinite() ? (llt.matrixL().solve(z - t.mean)).squaredNorm()
                                            : kInf;
    };
    if (tree && n == detections.front().size()) {
      const double largest = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(t.innovation_covariance,
                                                                            Eigen::EigenvaluesOnly)
                                 .eigenvalues()
                                 .maxCoeff();
      found.clear();
      nanoflann::SearchParams params;
      params.sorted = false;
      tree->radiusSearch(t.mean.data(), threshold * largest * (1 + 1e-12), found, params);
      for (const auto &[j, unused] : found) {
        const double d = distance(detections[j]);
        if (d <= threshold)
          out[i].emplace_back(static_cast<long>(j), d);
      }
      std::sort(out[i].begin(), out[i].end());
    } else {
      for (std::size_t j = 0; j < detections.size(); ++j) {
        const double d = distance(detections[j]);
        if (d <= threshold)
          out[i].emplace_back(static_cast<long>(j), d);
      }
    }
  }
  return out;
}

namespace {

std::size_t root(std::vector<std::size_t> &parent, std::size_t i) {
  while (parent[i] != i)
    i = parent[i] = parent[parent[i]];
  return i;
}

// GNN on one cluster: its tracks and the detections gated to them.
void assign_cluster(const std::vector<std::size_t> &cluster,
                    const std::vector<std::vector<std::pair<long, double>>> &gates,
                    double threshold, Assignment &out) {
  std::vector<long> local; // the cluster's detections
  for (std::size_t t : cluster)
    for (const auto &[j, d] : gates[t])
      local.push_back(j);
  std::sort(local.begin(), local.end());
  local.erase(std::unique(local.begin(), local.end()), local.end());
  const long n = static_cast<long>(cluster.size()), m = static_cast<long>(local.size());
  // Rows: tracks, then one per detection (left unassigned at no cost).
  // Columns: detections, then each track's "missed" (the threshold).
  // Gains, maximised: 2g - cost for an allowed entry (g the threshold
  // scaled), and for a forbidden one less than any matching of allowed
  // entries can lose, so the all-missed matching always beats it.
  const long N = n + m;
  const long g = static_cast<long>(kScale);
  const long forbidden = -(N + 1) * 2 * g;
  dlib::matrix<long> gain(N, N);
  gain = 2 * g; // a detection's own row, or dummy against dummy: cost 0
  for (long i = 0; i < n; ++i) {
    for (long j = 0; j < N; ++j)
      gain(i, j) = j - m == i ? g : forbidden; // its own "missed" column only
    for (const auto &[det, d] : gates[cluster[static_cast<std::size_t>(i)]]) {
      const long j = std::lower_bound(local.begin(), local.end(), det) - local.begin();
      gain(i, j) = 2 * g - std::llround(kScale * d / threshold);
    }
  }
  const auto a = dlib::max_cost_assignment(gain);
  for (long i = 0; i < n; ++i) {
    const std::size_t t = cluster[static_cast<std::size_t>(i)];
    const long j = a[static_cast<std::size_t>(i)];
    bool paired = false;
    if (j < m)
      for (const auto &[det, d] : gates[t])
        if (det == local[static_cast<std::size_t>(j)]) {
          out.detection[t] = det;
          out.cost += d;
          paired = true;
        }
    if (!paired)
      out.cost += threshold;
  }
}

} // namespace

double squared_distance(const PredictedMeasurement &track, const Eigen::VectorXd &z) {
  const auto n = track.mean.size();
  if (z.size() != n || track.innovation_covariance.rows() != n ||
      track.innovation_covariance.cols() != n || !z.allFinite() || !track.mean.allFinite())
    return kInf;
  const Eigen::LLT<Eigen::MatrixXd> llt(track.innovation_covariance);
  if (llt.info() != Eigen::Success)
    return kInf;
  const Eigen::VectorXd w = llt.matrixL().solve(z - track.mean);
  return w.squaredNorm();
}

double gate_threshold(double probability, int dimension) {
  if (!(probability > 0 && probability < 1))
    throw std::invalid_argument(
        fmt::format("the gate probability must be in (0, 1), got {}", probability));
  if (dimension < 1)
    throw std::invalid_argument(fmt::format("a gate needs dimension >= 1, got {}", dimension));
  return boost::math::quantile(boost::math::chi_squared(dimension), probability);
}

Assignment global_nearest_neighbour(const std::vector<PredictedMeasurement> &tracks,
                                    const std::vector<Eigen::VectorXd> &detections,
                                    double threshold) {
  check_threshold(threshold);
  const auto gates = gate_detections(tracks, detections, threshold);
  const std::size_t T = tracks.size();
  Assignment out;
  out.detection.assign(T, -1);
  // Clusters: tracks joined by a shared gated detection; each solved alone
  // (the assignment decomposes), a track with an empty gate at once.
  std::vector<std::size_t> parent(T), owner(detections.size(), T);
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t t = 0; t < T; ++t)
    for (const auto &[j, d] : gates[t]) {
      auto &o = owner[static_cast<std::size_t>(j)];
      if (o == T)
        o = t;
      else
        parent[root(parent, t)] = root(parent, o);
    }
  std::vector<std::vector<std::size_t>> clusters(T);
  for (std::size_t t = 0; t < T; ++t)
    clusters[root(parent, t)].push_back(t);
  for (const auto &cluster : clusters) {
    if (cluster.empty())
      continue;
    if (cluster.size() == 1 && gates[cluster[0]].empty()) {
      out.cost += threshold;
      continue;
    }
    assign_cluster(cluster, gates, threshold, out);
  }
  return out;
}

Assignment nearest_neighbour(const std::vector<PredictedMeasurement> &tracks,
                             const std::vector<Eigen::VectorXd> &detections, double threshold) {
  check_threshold(threshold);
  const auto gates = gate_detections(tracks, detections, threshold);
  std::vector<bool> taken(detections.size(), false);
  Assignment out;
  out.detection.assign(tracks.size(), -1);
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    long best = -1;
    double least = kInf;
    for (const auto &[j, d] : gates[i])
      if (!taken[static_cast<std::size_t>(j)] && d < least) {
        best = j;
        least = d;
      }
    if (best >= 0) {
      taken[static_cast<std::size_t>(best)] = true;
      out.detection[i] = best;
      out.cost += least;
    } else {
      out.cost += threshold;
    }
  }
  return out;
}

} // namespace chaostrack::predictor::tracking
