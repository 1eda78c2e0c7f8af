// Rendering plus encoding speed of the error video (issue target: >= 100
// frames/s at 1280x720), on the paper's UAV run with its ten predictors: the
// overview, the follow view, the side view, the error trace and the RMSE list.
#include "chaostrack/render/run_render.hpp"
#include "chaostrack/scenarios/runner.hpp"
#include "chaostrack/scenarios/scenario.hpp"

#include <benchmark/benchmark.h>

#include <filesystem>

using namespace chaostrack;

namespace {

void BM_RunVideo(benchmark::State &state) {
  const auto sc = scenarios::load_scenario(std::filesystem::path(CHAOSTRACK_SHIPPED_SCENARIOS) /
                                           "paper-uav.yaml");
  const auto result = scenarios::run_scenario(sc);
  if (result.predictors.size() != 10)
    state.SkipWithError("paper-uav.yaml no longer has 10 predictors");
  render::VideoOptions o;
  o.width = static_cast<int>(state.range(0));
  o.height = static_cast<int>(state.range(1));
  o.codec = state.range(2) == 0 ? "avc1" : "mp4v";
  const auto path = std::filesystem::temp_directory_path() / "chaostrack_bench_video.mp4";
  long frames = 0;
  std::string codec;
  for (auto _ : state) {
    const auto report = render::write_run_video(result, path, o);
    frames += report.frames;
    codec = report.codec;
  }
  state.counters["frames"] = static_cast<double>(frames);
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.SetLabel(codec);
}
// Wall time matters: the encoder runs threads of its own. frames / wall time = frames/s.
BENCHMARK(BM_RunVideo)
    ->ArgNames({"w", "h", "mp4v"})
    ->Args({1280, 720, 0})
    ->Args({1280, 720, 1})
    ->Args({640, 360, 0})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();

} // namespace

BENCHMARK_MAIN();
