#pragma once
// Room identification: the Volterra model and the searches that identify its kernels.
// What the population-based identifiers compared in experiment 2 (IPSO, GA,
// BAS) share with each other: the search box, the budget, the warm start and
// the stopping rule, so each algorithm is only its update rule.
#include "chaostrack/predictor/identification/identification.hpp"
#include "chaostrack/predictor/identification/initial_population.hpp"

#include <cstdint>
#include <string>

namespace chaostrack::predictor {

struct SearchOptions {
  int population = 100; // Section 6.2: 100 for every algorithm
  int iterations = 500; // and 500 iterations
  double lower = -2.0, upper = 2.0;
  // With a warm start: individual 0 is the warm start, the others
  // N(warm, (spread x range)^2), clamped to the box. Without: uniform.
  double warm_start_spread = 0.05;
  int stall_iterations = 0;      // stop once the best improved by < stall_tolerance
  double stall_tolerance = 1e-6; // (relative) over this many iterations; 0 = never
  std::uint64_t seed = 1;
  void validate(const std::string &owner) const; // throws std::invalid_argument
};

// The first population (rows), inside the box.
void start_population(const SearchOptions &options, const IdentificationProblem &problem, Rng &rng,
                      Eigen::MatrixXd &population);

// The start every search shares: the fitness assigned to the problem, the
// first population drawn and evaluated. Returns the evaluations used.
long start_search(const SearchOptions &options, const IdentificationProblem &problem, Rng &rng,
                  QuadraticFitness &fitness, Eigen::MatrixXd &population, Eigen::VectorXd &values);

// The early stop of SearchOptions, fed the best fitness after each iteration.
class StallRule {
public:
  StallRule(const SearchOptions &options, double initial_best)
      : iterations_(options.stall_iterations), tolerance_(options.stall_tolerance),
        reference_(initial_best) {}
  bool stalled(double best);

private:
  int iterations_;
  double tolerance_, reference_;
  int since_ = 0;
};

// The result from the best individual, with Eq. 18/21 from the residuals.
void finish(const IdentificationProblem &problem, const Eigen::Ref<const Eigen::RowVectorXd> &best,
            long evaluations, IdentificationResult &out);

} // namespace chaostrack::predictor
