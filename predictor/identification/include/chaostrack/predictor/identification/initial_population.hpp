#pragma once
// Room identification: the Volterra model and the searches that identify its kernels.
// Initial populations for the particle swarm (paper Section 4), each N x D
// (one particle per row) inside the search box.
#include <Eigen/Core>

#include <functional>
#include <random>

namespace chaostrack::predictor {

using Rng = std::mt19937_64;

struct SearchBox {
  Eigen::VectorXd lower, upper;                      // per dimension, lower < upper
  SearchBox(Eigen::VectorXd lo, Eigen::VectorXd hi); // throws std::invalid_argument
  static SearchBox uniform(int dimension, double lo, double hi);
  int dimension() const { return static_cast<int>(lower.size()); }
  Eigen::VectorXd range() const { return upper - lower; }
};

// Eq. 26: T/nu on [0, nu), (1 - T)/(1 - nu) on [nu, 1].
double tent_map(double t, double nu);

// `count` successive tent-map vectors from a random start in (0, 1)^D
// (Eqs. 27-28). Binary floating point can collapse an orbit (with nu = 0.5 it
// reaches 0 within ~55 steps, READING-NOTES): with nu = 0.5 every iterate
// is perturbed by up to 2^-30, and a coordinate that leaves (1e-12, 1 - 1e-12)
// or stops moving is re-drawn at random.
Eigen::MatrixXd tent_orbit(int count, int dimension, double nu, Rng &rng);

// Uniform random in the box (the paper's R-I).
Eigen::MatrixXd random_population(int n, const SearchBox &box, Rng &rng);
// Tent-map chaos mapped to the box (C-I): Eq. 29 on an orbit of n vectors.
Eigen::MatrixXd chaotic_population(int n, const SearchBox &box, double nu, Rng &rng);
// Sequence-based deterministic initialisation (S-I), after Elsayed, Sarker and
// Coello (IEEE Trans. Cybern. 47:2911, 2017), as we read it: every dimension's
// range is cut into n equal segments and particle i takes, in dimension d,
// the midpoint of segment (i * s_d + d) mod n, where s_d is the d-th stride
// coprime with n. Each dimension thus visits every segment exactly once (a
// Latin hypercube), and the population is the same in every run.
Eigen::MatrixXd sequence_population(int n, const SearchBox &box);

// Eq. 30 with the READING-NOTES fix: rx = x_max + x_min - cx (opposition-based
// learning), which stays inside the box.
Eigen::MatrixXd opposition(const Eigen::MatrixXd &population, const SearchBox &box);

// Eqs. 31-35: each dimension cut into Q intervals; the sparsity of interval j
// is f_s = 1 - r_j c_j / N (Eq. 33, r_j random in [0, 1], c_j the candidates
// in it); SX_i takes, in every dimension, the midpoint (I_i + I_{i+1}) / 2 of
// the i-th sparsest interval (Eq. 34, READING-NOTES: "median" = midpoint),
// i = 1..M.
Eigen::MatrixXd sparsity_compensation(const Eigen::MatrixXd &candidates, const SearchBox &box,
                                      int intervals, int count, int population, Rng &rng);

struct PaperInitOptions {
  int intervals = 29;     // Q (Table 2)
  int compensation = 10;  // M < Q, not given by the paper
  double tent_nu = 0.499; // not 0.5, see tent_orbit
  void validate(int population) const;
};

// The paper's strategy (Eq. 36 with C3 for the misprinted second C2): C1 (N/2
// tent vectors) u C2 (their opposites) u C3 (M compensation points); the N
// with the best fitness start the swarm. `fitness` evaluates rows; returns the
// population and their fitness.
using SwarmFitness = std::function<void(const Eigen::MatrixXd &, Eigen::VectorXd &)>;
Eigen::MatrixXd paper_population(int n, const SearchBox &box, const PaperInitOptions &options,
                                 const SwarmFitness &fitness, Rng &rng, Eigen::VectorXd &values,
                                 long &evaluations);

} // namespace chaostrack::predictor
