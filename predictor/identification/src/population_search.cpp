#include "chaostrack/predictor/identification/population_search.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace chaostrack::predictor {

void SearchOptions::validate(const std::string &owner) const {
  const auto fail = [&](const std::string &what) {
    throw std::invalid_argument(owner + ": " + what);
  };
  if (population < 2)
    fail(fmt::format("population must be >= 2, got {}", population));
  if (iterations < 0)
    fail(fmt::format("iterations must be >= 0, got {}", iterations));
  if (!std::isfinite(lower) || !std::isfinite(upper) || !(lower < upper))
    fail(
        fmt::format("search bounds must be finite with lower < upper, got [{}, {}]", lower, upper));
  if (!(warm_start_spread >= 0) || !std::isfinite(warm_start_spread))
    fail(fmt::format("warm start spread must be >= 0, got {}", warm_start_spread));
  if (stall_iterations < 0 || !(stall_tolerance >= 0))
    fail(fmt::format("stall_iterations {} and stall_tolerance {} must be >= 0", stall_iterations,
                     stall_tolerance));
}

void start_population(const SearchOptions &o, const IdentificationProblem &problem, Rng &rng,
                      Eigen::MatrixXd &x) {
  const int N = o.population, D = static_cast<int>(problem.features.cols());
  x.resize(N, D);
  if (problem.warm_start) {
    std::normal_distribution<double> normal(0.0, 1.0);
    const double sd = o.warm_start_spread * (o.upper - o.lower);
    for (int i = 0; i < N; ++i)
      for (int d = 0; d < D; ++d)
        x(i, d) = std::clamp((*problem.warm_start)[d] + (i == 0 ? 0.0 : sd * normal(rng)), o.lower,
                             o.upper);
  } else {
    std::uniform_real_distribution<double> unit(o.lower, o.upper);
    for (int i = 0; i < N; ++i)
      for (int d = 0; d < D; ++d)
        x(i, d) = unit(rng);
  }
}

long start_search(const SearchOptions &o, const IdentificationProblem &problem, Rng &rng,
                  QuadraticFitness &fitness, Eigen::MatrixXd &x, Eigen::VectorXd &f) {
  fitness.assign(problem); // validates the problem
  start_population(o, problem, rng, x);
  fitness.evaluate(x, f);
  return o.population;
}

bool StallRule::stalled(double best) {
  if (iterations_ <= 0 || ++since_ < iterations_)
    return false;
  if (reference_ - best <= tolerance_ * std::abs(reference_))
    return true;
  reference_ = best;
  since_ = 0;
  return false;
}

void finish(const IdentificationProblem &problem, const Eigen::Ref<const Eigen::RowVectorXd> &best,
            long evaluations, IdentificationResult &out) {
  out.kernels = best.transpose();
  out.fitness = fitness(problem, out.kernels);
  out.evaluations = evaluations;
}

} // namespace chaostrack::predictor
