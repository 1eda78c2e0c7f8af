// Simulation speed of the paper's cases by integrator, with each run's work
// and its error against a tight reference (tests/bench_sim_compare.py puts
// SciPy's solve_ivp beside them).
#include "chaostrack/sim/paper_cases.hpp"
#include "chaostrack/sim/sensor.hpp"
#include "chaostrack/sim/simulator.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>

using namespace chaostrack::sim;

namespace {

// The integrators compared, by scenario name (sim::integrator_methods()).
const char *const kMethods[] = {"cvode-adams", "cvode-bdf", "arkode-dormand-prince",
                                "arkode-fehlberg"};

// Arguments: the method (index in kMethods), -log10 of the tolerances
// (relative = absolute).
IntegratorOptions options_of(const benchmark::State &state) {
  return integrator_options(kMethods[state.range(0)], std::pow(10.0, -state.range(1)),
                            std::pow(10.0, -state.range(1)), 0.02);
}

void tolerance_grid(benchmark::internal::Benchmark *b) {
  b->ArgNames({"method", "tol_exp"});
  for (int method = 0; method < 4; ++method)
    for (int tol : {4, 6, 8, 10})
      b->Args({method, tol});
  b->Unit(benchmark::kMillisecond);
}

// The largest 3-D position error against `reference`, m.
double largest_error(const Trajectory &t, const Trajectory &reference) {
  double largest = 0;
  for (std::size_t k = 0; k < std::min(t.size(), reference.size()); ++k)
    largest = std::max(largest, (t.position(k) - reference.position(k)).norm());
  return largest;
}

// Work and accuracy of one run beside the time: steps, right-hand-side
// evaluations, restarts and the largest error against a 1e-12 run of
// ARKODE's Fehlberg 8(7) (which agrees with Dormand-Prince's to 1e-7 m).
void count(benchmark::State &state, const Trajectory &t, const Trajectory &reference) {
  state.SetLabel(kMethods[state.range(0)]);
  state.counters["steps"] = static_cast<double>(t.integration.steps);
  state.counters["rhs"] = static_cast<double>(t.integration.rhs_evaluations);
  state.counters["restarts"] = static_cast<double>(t.integration.restarts);
  state.counters["error_m"] = largest_error(t, reference);
}

// The paper's UAV case: 300 samples of 0.2 s, the controls changed at
// 299 of them, so every integrator restarts there.
void BM_PaperUav(benchmark::State &state) {
  const auto c = paper_uav_case();
  const Uav3Dof model;
  const auto options = options_of(state);
  Trajectory t;
  for (auto _ : state) {
    t = simulate_uav(model, c.initial_state, c.schedule, c.grid, options);
    benchmark::DoNotOptimize(t);
  }
  static const Trajectory reference =
      simulate_uav(model, c.initial_state, c.schedule, c.grid,
                   integrator_options("arkode-fehlberg", 1e-12, 1e-12, 0));
  count(state, t, reference);
}
BENCHMARK(BM_PaperUav)->Apply(tolerance_grid);

// The paper's Lorenz case (700 samples of 0.02 s) by the adaptive
// integrators' dense output: no control, so no stop at the samples.
void BM_PaperLorenz(benchmark::State &state) {
  const auto c = paper_lorenz_case();
  const auto options = options_of(state);
  Trajectory t;
  for (auto _ : state) {
    t = simulate_lorenz(c.model, c.initial_state, c.grid, options);
    benchmark::DoNotOptimize(t);
  }
  static const Trajectory reference = simulate_lorenz(
      c.model, c.initial_state, c.grid, integrator_options("arkode-fehlberg", 1e-12, 1e-12, 0));
  count(state, t, reference);
}
BENCHMARK(BM_PaperLorenz)->Apply(tolerance_grid);

// The paper's own Lorenz data: RK4 with step 0.02.
void BM_PaperLorenzRk4(benchmark::State &state) {
  const auto c = paper_lorenz_case();
  for (auto _ : state)
    benchmark::DoNotOptimize(simulate_lorenz(c.model, c.initial_state, c.grid, c.integrator));
  state.counters["samples"] = c.grid.count;
}
BENCHMARK(BM_PaperLorenzRk4)->Unit(benchmark::kMillisecond);

void BM_SensorAllNoiseModels(benchmark::State &state) {
  const auto c = paper_uav_case();
  const auto truth = simulate_uav(Uav3Dof(), c.initial_state, c.schedule, c.grid);
  SensorModel s;
  s.gaussian = GaussianNoise{Eigen::Vector3d::Constant(1.0), 1};
  s.outliers = OutlierNoise{OutlierNoise::Kind::student_t, 0.0, 1.0, 3.0, 2};
  s.dropout = DropoutModel{0.05, 2, 3};
  s.quantization = 0.1;
  for (auto _ : state)
    benchmark::DoNotOptimize(sense(s, truth));
}
BENCHMARK(BM_SensorAllNoiseModels)->Unit(benchmark::kMicrosecond);

} // namespace

BENCHMARK_MAIN();
