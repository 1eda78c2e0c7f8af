// The chaostrack.external/1 protocol's cost per 3-axis step (one request and
// one answer over the socket, JSON both ways), with the C++ and the Python
// constant-velocity examples as the child (issue target: <= 30 us with C++).
#include "chaostrack/predictor/external/external.hpp"

#include <benchmark/benchmark.h>

using namespace chaostrack::predictor;

namespace {

void BM_ExternalStep(benchmark::State &state, std::vector<std::string> command) {
  ExternalOptions o;
  o.command = std::move(command);
  ExternalPredictor p(o, 3);
  p.prepare(RunInfo{0.2, {1}, {"x", "y", "z"}});
  Eigen::Vector3d z(0, 0, 1000);
  double t = 0;
  for (auto _ : state) {
    z += Eigen::Vector3d(6, 0.5, 0);
    benchmark::DoNotOptimize(p.step(t, z, true, t + 0.2));
    t += 0.2;
  }
  state.SetLabel("3-axis step, one horizon");
}
BENCHMARK_CAPTURE(BM_ExternalStep, cpp, std::vector<std::string>{CHAOSTRACK_EXTERNAL_CV})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ExternalStep, python,
                  std::vector<std::string>{CHAOSTRACK_PYTHON, CHAOSTRACK_EXTERNAL_PY})
    ->Unit(benchmark::kMicrosecond);

} // namespace

BENCHMARK_MAIN();
