#pragma once
// The experiments room: identification of a known filter by the PSO.
// The paper's experiment 1 (Section 6.1, Table 1): identify a known Volterra
// filter y(n) = sum_k h_k prod_j x(n - i_j), driven by white noise x ~ U[a, b],
// with the particle swarm under each initial population, many seeded runs
// each, and the exact weighted least squares beside them.
#include "chaostrack/predictor/identification/particle_swarm.hpp"
#include "chaostrack/predictor/identification/volterra.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace chaostrack::scenarios {

struct IdentificationExperiment {
  std::string name = "paper-identification";
  // The 19 kernels of the paper, m = 3, p = 3, in the order of Table 1.
  std::vector<double> kernels = {1.54, -1, 0.56, 0.87, 0, 0,     1.13, 1.21, -1.29, 1.45,
                                 0,    0,  0.88, 0,    0, -0.66, 0,    0,    1.06};
  int memory = 3, order = 3, delay = 1;
  bool constant = false;
  int samples = 200; // the paper does not say; the benchmark uses 200
  double input_low = 0.0, input_high = 1.0;
  double output_noise = 0.0; // std of Gaussian noise on y (the paper: none)
  int runs = 50;
  std::uint64_t seed = 1;    // data from derive_seed(seed, 0), run r from derive_seed(seed, r + 1)
  predictor::PsoOptions pso; // Table 2: N 100, 500 iterations, w 0.8, c1 = c2 = 2, Q 29
  std::vector<std::string> methods = {"paper", "sequence", "chaotic", "random"};
};

// Throws ScenarioError (file:line:column) on bad input.
IdentificationExperiment load_identification_experiment(const std::filesystem::path &path);

struct MethodSummary {
  std::string method;
  Eigen::VectorXd mean_kernels;                        // H*: the mean over the runs (Table 1)
  Eigen::VectorXd error;                               // E = |H* - H| per kernel (Table 1)
  double mean_error = 0, min_error = 0, max_error = 0; // over the kernels
  double mean_run_error = 0;                           // mean over runs and kernels of |H*_run - H|
  double mean_fitness = 0;                             // Eq. 18 at each run's result, averaged
  double milliseconds_per_run = 0;
};

struct IdentificationReport {
  std::vector<std::string> kernel_names;
  Eigen::VectorXd truth;
  std::vector<MethodSummary> methods; // then "wls"
};

IdentificationReport run_identification_experiment(const IdentificationExperiment &experiment);
void print_identification_report(std::ostream &out, const IdentificationReport &report);
// table1.csv (kernel, true value, then H* and E per method) and summary.csv.
void write_identification_report(const IdentificationReport &report,
                                 const std::filesystem::path &directory);

} // namespace chaostrack::scenarios
