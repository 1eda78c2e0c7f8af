// The chaostrack.external/1 protocol's cost per 3-axis step (one request and
// one answer over the socket, JSON both ways), with the C++ and the Python
// constant-velocity examples as the child (target: <= 30 us with C++).
#include "chaostrack/predictor/external/external.hpp"
#include "test_paths.hpp"

#include <benchmark/benchmark.h>

using namespace chaostrack::predictor;

namespace {

// The child: the C++ example built beside this program, or the Python one.
std::vector<std::string> child(bool python) {
  namespace test = chaostrack::test;
  if (python)
    return {CHAOSTRACK_PYTHON,
            (test::source_dir() / "examples" / "external" / "cv_extrapolator.py").string()};
  return {(test::test_binary_dir() / "chaostrack_external_cv").string()};
}

void BM_ExternalStep(benchmark::State &state, bool python) {
  ExternalOptions o;
  o.command = child(python);
  ExternalPredictor p(o, 3);
  RunInfo info;
  info.interval = 0.2;
  info.axes = {"x", "y", "z"};
  p.prepare(info);
  Eigen::Vector3d z(0, 0, 1000);
  double t = 0;
  for (auto _ : state) {
    z += Eigen::Vector3d(6, 0.5, 0);
    benchmark::DoNotOptimize(p.step(t, z, true, t + 0.2));
    t += 0.2;
  }
  state.SetLabel("3-axis step, one horizon");
}
BENCHMARK_CAPTURE(BM_ExternalStep, cpp, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ExternalStep, python, true)->Unit(benchmark::kMicrosecond);

} // namespace

BENCHMARK_MAIN();
