// Identification speed (targets: one PSO identification of the
// experiment-1 model, N = 100, 500 iterations, 200 samples, <= 50 ms; one WLS
// solve of it <= 20 us).
#include "chaostrack/predictor/identification/identification.hpp"
#include "chaostrack/predictor/identification/particle_swarm.hpp"
#include "chaostrack/predictor/identification/volterra.hpp"

#include <benchmark/benchmark.h>

#include <random>

using namespace chaostrack::predictor;

namespace {

struct Experiment1 {
  Eigen::MatrixXd X;
  Eigen::VectorXd y;
  Experiment1() {
    const VolterraStructure s(3, 1, 3);
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(0, 1);
    Eigen::VectorXd x(200);
    for (auto &v : x)
      v = u(rng);
    X = s.feature_matrix(x, s.span(), 199);
    Eigen::VectorXd h(19);
    h << 1.54, -1, 0.56, 0.87, 0, 0, 1.13, 1.21, -1.29, 1.45, 0, 0, 0.88, 0, 0, -0.66, 0, 0, 1.06;
    y = X * h;
  }
};

void BM_PsoExperiment1(benchmark::State &state) {
  const Experiment1 e;
  PsoOptions o;
  o.init = static_cast<InitialPopulation>(state.range(0));
  std::uint64_t seed = 1;
  for (auto _ : state) {
    o.seed = seed++;
    ParticleSwarm pso(o);
    benchmark::DoNotOptimize(pso.identify({e.X, e.y}));
  }
  state.SetLabel(to_string(o.init));
}
BENCHMARK(BM_PsoExperiment1)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

void BM_WlsExperiment1(benchmark::State &state) {
  const Experiment1 e;
  WeightedLeastSquares wls;
  for (auto _ : state)
    benchmark::DoNotOptimize(wls.identify({e.X, e.y}));
}
BENCHMARK(BM_WlsExperiment1)->Unit(benchmark::kMicrosecond);

void BM_FeatureMatrixExperiment1(benchmark::State &state) {
  const VolterraStructure s(3, 1, 3);
  Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(200, 0, 1);
  Eigen::MatrixXd X;
  for (auto _ : state) {
    s.feature_matrix(x, s.span(), 199, X);
    benchmark::DoNotOptimize(X.data());
  }
}
BENCHMARK(BM_FeatureMatrixExperiment1)->Unit(benchmark::kMicrosecond);

} // namespace

BENCHMARK_MAIN();
