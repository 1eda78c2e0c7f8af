#include "chaostrack/predictor/identification/beetle_antennae_search.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace chaostrack::predictor {

void BasOptions::validate() const {
  search.validate("BAS");
  if (!(eta > 0 && eta <= 1))
    throw std::invalid_argument(fmt::format("BAS: eta must be in (0, 1], got {}", eta));
  if (!(delta > 0) || !std::isfinite(delta))
    throw std::invalid_argument(fmt::format("BAS: delta must be > 0, got {}", delta));
  if (!(antenna_ratio > 0) || !std::isfinite(antenna_ratio))
    throw std::invalid_argument(
        fmt::format("BAS: antenna ratio must be > 0, got {}", antenna_ratio));
}

BeetleAntennaeSearch::BeetleAntennaeSearch(BasOptions options)
    : o_(options), rng_(options.search.seed) {
  o_.validate();
}

void BeetleAntennaeSearch::identify_into(const IdentificationProblem &problem,
                                         IdentificationResult &out) {
  const SearchOptions &s = o_.search;
  const int N = s.population, D = static_cast<int>(problem.features.cols());
  long evaluations = start_search(s, problem, rng_, fitness_, x_, f_);
  Eigen::Index g = 0;
  double best = f_.minCoeff(&g);
  Eigen::RowVectorXd best_x = x_.row(g);
  StallRule stall(s, best);
  std::normal_distribution<double> normal(0.0, 1.0);
  double step = o_.delta, antenna = o_.delta / o_.antenna_ratio;
  const double antenna_min = 1e-3 * o_.delta;
  b_.resize(N, D);
  const auto keep_best = [&](const Eigen::MatrixXd &points, const Eigen::VectorXd &f) {
    Eigen::Index i = 0;
    if (f.minCoeff(&i) < best) {
      best = f[i];
      best_x = points.row(i);
    }
  };
  for (int t = 1; t <= s.iterations; ++t) {
    for (int i = 0; i < N; ++i) {
      for (int d = 0; d < D; ++d)
        b_(i, d) = normal(rng_);
      const double n = b_.row(i).norm();
      b_.row(i) /= n > 0 ? n : 1.0;
    }
    left_ = (x_ + antenna * b_).cwiseMax(s.lower).cwiseMin(s.upper);
    right_ = (x_ - antenna * b_).cwiseMax(s.lower).cwiseMin(s.upper);
    fitness_.evaluate(left_, fl_);
    fitness_.evaluate(right_, fr_);
    keep_best(left_, fl_);
    keep_best(right_, fr_);
    for (int i = 0; i < N; ++i) {
      const double sign = fl_[i] < fr_[i] ? 1.0 : fl_[i] > fr_[i] ? -1.0 : 0.0;
      x_.row(i) = (x_.row(i) + step * sign * b_.row(i)).cwiseMax(s.lower).cwiseMin(s.upper);
    }
    fitness_.evaluate(x_, f_);
    keep_best(x_, f_);
    evaluations += 3L * N;
    step *= o_.eta;
    antenna = o_.eta * antenna + antenna_min;
    if (stall.stalled(best))
      break;
  }
  finish(problem, best_x, evaluations, out);
}

} // namespace chaostrack::predictor
