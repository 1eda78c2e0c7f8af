#include "chaostrack/predictor/tracking/association.hpp"

#include <Eigen/Cholesky>
#include <boost/math/distributions/chi_squared.hpp>
#include <dlib/optimization/max_cost_assignment.h>
#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace chaostrack::predictor::tracking {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kScale = 1099511627776.0; // 2^40

void check_threshold(double threshold) {
  if (!(threshold > 0) || !std::isfinite(threshold))
    throw std::invalid_argument(fmt::format("a gate threshold must be > 0, got {}", threshold));
}

// d2[i][j] for every pair: +inf where not gated.
std::vector<std::vector<double>> gated(const std::vector<PredictedMeasurement> &tracks,
                                       const std::vector<Eigen::VectorXd> &detections,
                                       double threshold) {
  std::vector<std::vector<double>> d2(tracks.size(), std::vector<double>(detections.size(), kInf));
  for (std::size_t i = 0; i < tracks.size(); ++i)
    for (std::size_t j = 0; j < detections.size(); ++j) {
      const double d = squared_distance(tracks[i], detections[j]);
      if (d <= threshold)
        d2[i][j] = d;
    }
  return d2;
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
  const long n = static_cast<long>(tracks.size()), m = static_cast<long>(detections.size());
  const auto d2 = gated(tracks, detections, threshold);
  // Rows: tracks, then one per detection (left unassigned at no cost).
  // Columns: detections, then each track's "missed" (the threshold).
  // Gains, maximised: 2g - cost for an allowed entry (g the threshold
  // scaled), and for a forbidden one less than any matching of allowed
  // entries can lose, so the all-missed matching always beats it.
  const long N = n + m;
  const long g = static_cast<long>(kScale);
  const long forbidden = -(N + 1) * 2 * g;
  dlib::matrix<long> gain(N, N);
  for (long i = 0; i < N; ++i)
    for (long j = 0; j < N; ++j) {
      long v = 2 * g; // a detection's own row, or dummy against dummy: cost 0
      if (i < n && j < m)
        v = std::isfinite(d2[i][j]) ? 2 * g - std::llround(kScale * d2[i][j] / threshold)
                                    : forbidden;
      else if (i < n) // track i against a missed column: its own only
        v = j - m == i ? g : forbidden;
      gain(i, j) = v;
    }
  Assignment out;
  out.detection.assign(static_cast<std::size_t>(n), -1);
  if (N == 0)
    return out;
  const auto a = dlib::max_cost_assignment(gain);
  for (long i = 0; i < n; ++i) {
    const long j = a[static_cast<std::size_t>(i)];
    if (j < m && std::isfinite(d2[i][j])) {
      out.detection[static_cast<std::size_t>(i)] = j;
      out.cost += d2[i][j];
    } else {
      out.cost += threshold;
    }
  }
  return out;
}

Assignment nearest_neighbour(const std::vector<PredictedMeasurement> &tracks,
                             const std::vector<Eigen::VectorXd> &detections, double threshold) {
  check_threshold(threshold);
  const auto d2 = gated(tracks, detections, threshold);
  std::vector<bool> taken(detections.size(), false);
  Assignment out;
  out.detection.assign(tracks.size(), -1);
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    long best = -1;
    for (std::size_t j = 0; j < detections.size(); ++j)
      if (!taken[j] && std::isfinite(d2[i][j]) &&
          (best < 0 || d2[i][j] < d2[i][static_cast<std::size_t>(best)]))
        best = static_cast<long>(j);
    if (best >= 0) {
      taken[static_cast<std::size_t>(best)] = true;
      out.detection[i] = best;
      out.cost += d2[i][static_cast<std::size_t>(best)];
    } else {
      out.cost += threshold;
    }
  }
  return out;
}

} // namespace chaostrack::predictor::tracking
