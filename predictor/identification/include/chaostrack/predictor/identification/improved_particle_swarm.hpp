#pragma once
// Room identification: the Volterra model and the searches that identify its kernels.
// IPSO, the paper's first comparison identifier (ref. [29]: W.-D. Chang,
// Digital Signal Processing 22:1056, 2012), with Table 2's settings S = 5,
// lambda1 = lambda2 = lambda3 = 2, alpha_i = rand. Chang's paper was not
// reachable here; our reading of those settings: every particle is pulled by
// three attractors, its own best, the swarm's best and the best of its ring
// neighbourhood of S particles,
//   v <- w v + l1 a1 (pbest - x) + l2 a2 (gbest - x) + l3 a3 (lbest_S - x),
// with a1, a2, a3 ~ U[0, 1] per particle and dimension, the same velocity
// clamp and walls as our PSO (particle_swarm.hpp), and a uniform start.
#include "chaostrack/predictor/identification/population_search.hpp"

namespace chaostrack::predictor {

struct IpsoOptions {
  SearchOptions search;
  int neighbourhood = 5; // S
  double inertia = 0.8;  // as in Table 2 for the PSO
  double lambda1 = 2.0, lambda2 = 2.0, lambda3 = 2.0;
  double velocity_clamp = 0.2; // |v| <= clamp x range
  void validate() const;       // throws std::invalid_argument naming the value
};

class ImprovedParticleSwarm final : public Identifier {
public:
  explicit ImprovedParticleSwarm(IpsoOptions options = {});
  void identify_into(const IdentificationProblem &problem, IdentificationResult &out) override;
  const IpsoOptions &options() const { return o_; }

private:
  IpsoOptions o_;
  Rng rng_;
  QuadraticFitness fitness_;
  Eigen::MatrixXd x_, v_, pbest_;
  Eigen::VectorXd f_, pbest_f_;
};

} // namespace chaostrack::predictor
