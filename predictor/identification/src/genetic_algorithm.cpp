#include "chaostrack/predictor/identification/genetic_algorithm.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace chaostrack::predictor {

void GaOptions::validate() const {
  search.validate("GA");
  if (!(crossover >= 0 && crossover <= 1) || !(mutation >= 0 && mutation <= 1))
    throw std::invalid_argument(
        fmt::format("GA: p_c {} and p_m {} must be probabilities in [0, 1]", crossover, mutation));
  if (tournament < 1 || tournament > search.population)
    throw std::invalid_argument(
        fmt::format("GA: tournament size must be in [1, population {}], got {}", search.population,
                    tournament));
  if (elites < 0 || elites >= search.population)
    throw std::invalid_argument(
        fmt::format("GA: elites must be in [0, population {}), got {}", search.population, elites));
}

GeneticAlgorithm::GeneticAlgorithm(GaOptions options) : o_(options), rng_(options.search.seed) {
  o_.validate();
}

int GeneticAlgorithm::select(const Eigen::VectorXd &f) {
  std::uniform_int_distribution<int> pick(0, static_cast<int>(f.size()) - 1);
  int best = pick(rng_);
  for (int k = 1; k < o_.tournament; ++k) {
    const int c = pick(rng_);
    if (f[c] < f[best])
      best = c;
  }
  return best;
}

void GeneticAlgorithm::identify_into(const IdentificationProblem &problem,
                                     IdentificationResult &out) {
  const SearchOptions &s = o_.search;
  const int N = s.population, D = static_cast<int>(problem.features.cols());
  long evaluations = start_search(s, problem, rng_, fitness_, x_, f_);
  next_.resize(N, D);
  std::vector<int> order(N);
  std::uniform_real_distribution<double> unit(0.0, 1.0), gene(s.lower, s.upper);
  Eigen::Index g = 0;
  double best = f_.minCoeff(&g);
  StallRule stall(s, best);
  for (int t = 1; t <= s.iterations; ++t) {
    std::iota(order.begin(), order.end(), 0);
    std::partial_sort(order.begin(), order.begin() + o_.elites, order.end(),
                      [&](int a, int b) { return f_[a] < f_[b]; });
    for (int e = 0; e < o_.elites; ++e)
      next_.row(e) = x_.row(order[e]);
    for (int i = o_.elites; i < N; i += 2) {
      const int p1 = select(f_), p2 = select(f_);
      const bool cross = unit(rng_) < o_.crossover;
      const double a = cross ? unit(rng_) : 1.0;
      next_.row(i) = a * x_.row(p1) + (1 - a) * x_.row(p2);
      if (i + 1 < N)
        next_.row(i + 1) = (1 - a) * x_.row(p1) + a * x_.row(p2);
    }
    for (int i = o_.elites; i < N; ++i)
      for (int d = 0; d < D; ++d)
        if (unit(rng_) < o_.mutation)
          next_(i, d) = gene(rng_);
    x_.swap(next_);
    fitness_.evaluate(x_, f_);
    evaluations += N;
    best = f_.minCoeff(&g);
    if (stall.stalled(best))
      break;
  }
  finish(problem, x_.row(g), evaluations, out);
}

} // namespace chaostrack::predictor
