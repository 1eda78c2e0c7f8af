// Sweep throughput, cases per second, on 1 and 2 threads (target on
// this 2-core machine: 2 threads at least 1.8 x one): the shipped UAV sweep's
// scenario and a mix of cheap and costly predictors, 40 cases.
#include "chaostrack/scenarios/sweeps/sweep.hpp"
#include "test_paths.hpp"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>

using namespace chaostrack::scenarios;
namespace fs = std::filesystem;

namespace {

const Sweep &bench_sweep() {
  static const Sweep s = [] {
    const fs::path dir = fs::temp_directory_path() / "chaostrack_bench_sweep";
    fs::create_directories(dir);
    std::ofstream(dir / "sweep.yaml")
        << "experiment: sweep\nname: bench\nscenarios: ["
        << (chaostrack::test::shipped_scenarios() / "paper-uav.yaml").string()
        << "]\n"
           "grid: {sigma: [0.1, 1]}\nseeds: {from: 1, count: 4}\npredictors:\n"
           "  - {type: ca-kalman, measurement_noise: sigma}\n"
           "  - {type: imm, measurement_noise: sigma}\n"
           "  - {type: krls, tau: [5, 6, 6], m: 2}\n"
           "  - {type: svr, tau: [5, 6, 6], m: 2}\n"
           "  - {type: otp-ssct, tau: [5, 6, 6], m: 2}\n";
    return load_sweep(dir / "sweep.yaml");
  }();
  return s;
}

void BM_Sweep(benchmark::State &state) {
  const Sweep &s = bench_sweep();
  const fs::path file = fs::temp_directory_path() / "chaostrack_bench_sweep" / "results.jsonl";
  SweepRunOptions o;
  o.threads = static_cast<int>(state.range(0));
  long cases = 0;
  for (auto _ : state) {
    state.PauseTiming();
    fs::remove(file);
    state.ResumeTiming();
    SweepResults results(file, s);
    cases += run_sweep(s, results, o);
  }
  state.counters["cases_per_s"] =
      benchmark::Counter(static_cast<double>(cases), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Sweep)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3);

} // namespace

BENCHMARK_MAIN();
