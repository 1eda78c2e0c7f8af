#include "chaostrack/predictor/identification/particle_swarm.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace chaostrack::predictor {

InitialPopulation parse_initial_population(const std::string &name) {
  if (name == "random")
    return InitialPopulation::random;
  if (name == "chaotic")
    return InitialPopulation::chaotic;
  if (name == "sequence")
    return InitialPopulation::sequence;
  if (name == "paper")
    return InitialPopulation::paper;
  throw std::invalid_argument(fmt::format(
      "unknown initial population '{}' (expected random, chaotic, sequence or paper)", name));
}

std::string to_string(InitialPopulation init) {
  switch (init) {
  case InitialPopulation::random:
    return "random";
  case InitialPopulation::chaotic:
    return "chaotic";
  case InitialPopulation::sequence:
    return "sequence";
  default:
    return "paper";
  }
}

const ParameterTable<PsoOptions> &PsoOptions::parameters() {
  using P = PsoOptions;
  static const auto table =
      ParameterTable<P>()
          .add(
              "population", [](P &p) -> int & { return p.population; }, Range::between(2, 10000),
              "", "particles N (Table 2)")
          .add(
              "iterations", [](P &p) -> int & { return p.iterations; },
              Range::between(0, kMaxIterations), "", "velocity updates of the first identification")
          .add(
              "inertia", [](P &p) -> double & { return p.inertia; }, Range::at_least(0), "",
              "w (Eq. 19, Table 2)")
          .add(
              "c1", [](P &p) -> double & { return p.c1; }, Range::at_least(0), "",
              "cognitive acceleration (Eq. 19)")
          .add(
              "c2", [](P &p) -> double & { return p.c2; }, Range::at_least(0), "",
              "social acceleration (Eq. 19)")
          .add(
              "lower", [](P &p) -> double & { return p.lower; }, Range::any(), "",
              "search box per kernel, lower bound (the paper gives none)")
          .add(
              "upper", [](P &p) -> double & { return p.upper; }, Range::any(), "",
              "search box per kernel, upper bound (> lower)")
          .add(
              "velocity_clamp", [](P &p) -> double & { return p.velocity_clamp; }, Range::above(0),
              "", "|v| <= velocity_clamp (upper - lower) (the paper gives none)")
          .add(
              "Q", [](P &p) -> int & { return p.paper.intervals; }, Range::between(2, 10000), "",
              "intervals per dimension of the paper's C3 (Table 2)")
          .add(
              "M", [](P &p) -> int & { return p.paper.compensation; }, Range::between(1, 10000), "",
              "compensation points of C3, < Q")
          .add(
              "nu", [](P &p) -> double & { return p.paper.tent_nu; }, Range::open(0, 1), "",
              "tent map parameter (Eq. 26)");
  return table;
}

void PsoOptions::validate() const {
  parameters().check(*this);
  if (!(lower < upper))
    throw ParameterError(
        "upper", fmt::format("PSO: search bounds inverted: lower {} >= upper {}", lower, upper));
  if (stall_iterations < 0 || !(stall_tolerance >= 0))
    throw ParameterError("stall_iterations",
                         fmt::format("PSO: stall_iterations {} and stall_tolerance {} must be >= 0",
                                     stall_iterations, stall_tolerance));
  if (!(warm_start_spread >= 0) || !std::isfinite(warm_start_spread))
    throw std::invalid_argument(
        fmt::format("PSO: warm start spread must be >= 0, got {}", warm_start_spread));
  if (init == InitialPopulation::paper)
    paper.validate(population);
}

ParticleSwarm::ParticleSwarm(PsoOptions options) : options_(options), rng_(options.seed) {
  options_.validate();
}

void ParticleSwarm::identify_into(const IdentificationProblem &problem, IdentificationResult &out) {
  fitness_.assign(problem); // validates the problem
  const QuadraticFitness &q = fitness_;
  const int N = options_.population, D = static_cast<int>(problem.features.cols());
  const double vmax = options_.velocity_clamp * (options_.upper - options_.lower);
  const auto evaluate = [&](const Eigen::MatrixXd &P, Eigen::VectorXd &f) { q.evaluate(P, f); };
  long evaluations = 0;

  if (problem.warm_start) {
    std::normal_distribution<double> normal(0.0, 1.0);
    const double sd = options_.warm_start_spread * (options_.upper - options_.lower);
    x_.resize(N, D); // no-op once sized
    for (int i = 0; i < N; ++i)
      for (int d = 0; d < D; ++d)
        x_(i, d) = std::clamp((*problem.warm_start)[d] + (i == 0 ? 0.0 : sd * normal(rng_)),
                              options_.lower, options_.upper);
    evaluate(x_, f_);
    evaluations += N;
  } else if (options_.init == InitialPopulation::paper) {
    const SearchBox box = SearchBox::uniform(D, options_.lower, options_.upper);
    x_ = paper_population(N, box, options_.paper, evaluate, rng_, f_, evaluations);
  } else {
    const SearchBox box = SearchBox::uniform(D, options_.lower, options_.upper);
    x_ = options_.init == InitialPopulation::random ? random_population(N, box, rng_)
         : options_.init == InitialPopulation::chaotic
             ? chaotic_population(N, box, options_.paper.tent_nu, rng_)
             : sequence_population(N, box);
    evaluate(x_, f_);
    evaluations += N;
  }
  v_.setZero(N, D);
  pbest_ = x_; // same sizes as last time: no allocation
  pbest_f_ = f_;
  Eigen::Index g = 0;
  pbest_f_.minCoeff(&g);
  gbest_ = pbest_.row(g);
  auto &gbest = gbest_;
  double gbest_f = pbest_f_[g];
  if (observer_)
    observer_(0, gbest_f, x_);

  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double w = options_.inertia, c1 = options_.c1, c2 = options_.c2;
  double reference = gbest_f; // best fitness stall_iterations ago
  int since_reference = 0;
  for (int t = 1; t <= options_.iterations; ++t) {
    for (int i = 0; i < N; ++i)
      for (int d = 0; d < D; ++d) {
        // Eq. 19, then the clamp; Eq. 20, then the walls. r1 before r2, in
        // statements of their own: the order of two calls in one expression
        // is the compiler's, and the same seed must give the same bits.
        const double r1 = unit(rng_);
        const double r2 = unit(rng_);
        double vel =
            w * v_(i, d) + c1 * r1 * (pbest_(i, d) - x_(i, d)) + c2 * r2 * (gbest[d] - x_(i, d));
        vel = std::clamp(vel, -vmax, vmax);
        double pos = x_(i, d) + vel;
        if (pos < options_.lower || pos > options_.upper) {
          pos = std::clamp(pos, options_.lower, options_.upper);
          vel = 0.0;
        }
        v_(i, d) = vel;
        x_(i, d) = pos;
      }
    evaluate(x_, f_); // one N x D x D product
    evaluations += N;
    for (int i = 0; i < N; ++i)
      if (f_[i] < pbest_f_[i]) {
        pbest_f_[i] = f_[i];
        pbest_.row(i) = x_.row(i);
        if (f_[i] < gbest_f) {
          gbest_f = f_[i];
          gbest = x_.row(i);
        }
      }
    if (observer_)
      observer_(t, gbest_f, x_);
    if (options_.stall_iterations > 0 && ++since_reference >= options_.stall_iterations) {
      if (reference - gbest_f <= options_.stall_tolerance * std::abs(reference))
        break;
      reference = gbest_f;
      since_reference = 0;
    }
  }
  out.kernels = gbest.transpose();
  out.fitness = fitness(problem, out.kernels);
  out.evaluations = evaluations;
}

} // namespace chaostrack::predictor
