#pragma once
// Room identification: the Volterra model and the searches that identify its kernels.
// Beetle antennae search (ref. [31]; Jiang and Li, arXiv:1710.10724, 2017),
// Table 2: eta = 0.95, delta = 2. A beetle at x draws a random unit
// direction b, smells f at its antennae x + d b and x - d b, and steps
//   x <- x - delta b sign(f(x + d b) - f(x - d b)),
// then delta <- eta delta and d <- eta d + d_min. The paper gives one
// population size (100) for every algorithm; BAS has a single beetle, so we
// run `population` independent beetles and keep the best point any of them
// smelt or visited. Antenna length d = delta / 2 at the start (Jiang and Li's
// ratio c = 2), d_min = 1e-3 x delta. Each iteration costs 3 evaluations per
// beetle (two antennae and the new position).
#include "chaostrack/predictor/identification/population_search.hpp"

namespace chaostrack::predictor {

struct BasOptions {
  SearchOptions search;
  double eta = 0.95;          // decay of the step and the antennae per iteration
  double delta = 2.0;         // initial step, in kernel units
  double antenna_ratio = 2.0; // c: d = delta / c
  void validate() const;      // throws std::invalid_argument naming the value
};

class BeetleAntennaeSearch final : public Identifier {
public:
  explicit BeetleAntennaeSearch(BasOptions options = {});
  void identify_into(const IdentificationProblem &problem, IdentificationResult &out) override;
  const BasOptions &options() const { return o_; }

private:
  BasOptions o_;
  Rng rng_;
  QuadraticFitness fitness_;
  Eigen::MatrixXd x_, b_, left_, right_;
  Eigen::VectorXd f_, fl_, fr_;
};

} // namespace chaostrack::predictor
