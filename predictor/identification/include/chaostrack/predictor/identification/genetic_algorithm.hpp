#pragma once
// Room identification: the Volterra model and the searches that identify its kernels.
// The real-coded genetic algorithm of experiment 2 (ref. [30], Table 2:
// p_c = 0.8, p_m = 0.01). The paper gives only the two rates; the rest is the
// textbook real-coded GA: binary tournament selection, arithmetic crossover
// of a pair with probability p_c (children a p1 + (1 - a) p2 and
// (1 - a) p1 + a p2, a ~ U[0, 1] per pair), uniform mutation of each gene with
// probability p_m, and the best individual kept (elitism 1).
#include "chaostrack/predictor/identification/population_search.hpp"

namespace chaostrack::predictor {

struct GaOptions {
  SearchOptions search;
  double crossover = 0.8; // p_c
  double mutation = 0.01; // p_m, per gene
  int tournament = 2;
  int elites = 1;
  void validate() const; // throws std::invalid_argument naming the value
};

class GeneticAlgorithm final : public Identifier {
public:
  explicit GeneticAlgorithm(GaOptions options = {});
  void identify_into(const IdentificationProblem &problem, IdentificationResult &out) override;
  const GaOptions &options() const { return o_; }

private:
  int select(const Eigen::VectorXd &f); // tournament winner
  GaOptions o_;
  Rng rng_;
  QuadraticFitness fitness_;
  Eigen::MatrixXd x_, next_;
  Eigen::VectorXd f_;
};

} // namespace chaostrack::predictor
