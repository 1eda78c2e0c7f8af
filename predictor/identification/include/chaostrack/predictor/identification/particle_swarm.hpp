#pragma once
// Room identification: the Volterra model and the searches that identify its kernels.
// Inertia-weight particle swarm (paper Eqs. 19-20) over the identification
// fitness (Eq. 18 / 21), with the initial population as a policy.
#include "chaostrack/predictor/identification/identification.hpp"
#include "chaostrack/predictor/identification/initial_population.hpp"
#include "chaostrack/predictor/parameter_table.hpp"

#include <cstdint>
#include <functional>
#include <string>

namespace chaostrack::predictor {

enum class InitialPopulation { random, chaotic, sequence, paper };
InitialPopulation parse_initial_population(const std::string &name); // throws invalid_argument
std::string to_string(InitialPopulation init);

struct PsoOptions {
  int population = 100; // N (Table 2)
  int iterations = 500; // velocity updates after the initial evaluation
  double inertia = 0.8; // w (Table 2)
  double c1 = 2.0, c2 = 2.0;
  // Search box per kernel. The paper gives none: [-2, 2] holds every kernel
  // of experiment 1 (|h| <= 1.54).
  double lower = -2.0, upper = 2.0;
  // |v| <= velocity_clamp * (upper - lower) per dimension (the paper gives
  // none; with w = 0.8 and c1 = c2 = 2 the swarm diverges without one).
  // Particles stop at the box walls (position clamped, velocity zeroed).
  double velocity_clamp = 0.2;
  InitialPopulation init = InitialPopulation::paper;
  PaperInitOptions paper;
  // With a warm start: particle 0 is the warm start, the others are spread
  // around it by N(0, (spread x range)^2), clamped to the box.
  double warm_start_spread = 0.05;
  // Stopping rule: stop early once the best fitness has improved by less than
  // stall_tolerance (relative) over stall_iterations iterations; 0 = never.
  int stall_iterations = 0;
  double stall_tolerance = 1e-6;
  std::uint64_t seed = 1;
  void validate() const; // throws ParameterError naming the key
  // The settings a scenario may give (OTP-SSCT's identification).
  static const ParameterTable<PsoOptions> &parameters();
};

class ParticleSwarm final : public Identifier {
public:
  // Called after the initial evaluation (iteration 0) and every iteration.
  using Observer =
      std::function<void(int iteration, double best_fitness, const Eigen::MatrixXd &positions)>;

  explicit ParticleSwarm(PsoOptions options = {});
  void identify_into(const IdentificationProblem &problem, IdentificationResult &out) override;
  void set_observer(Observer observer) { observer_ = std::move(observer); }
  const PsoOptions &options() const { return options_; }

private:
  PsoOptions options_;
  Rng rng_; // seeded once: successive identifications are reproducible
  Observer observer_;
  // Work arrays, kept between calls so an online run does not allocate.
  Eigen::MatrixXd x_, v_, pbest_;
  Eigen::VectorXd f_, pbest_f_;
  Eigen::RowVectorXd gbest_;
  QuadraticFitness fitness_;
};

} // namespace chaostrack::predictor
