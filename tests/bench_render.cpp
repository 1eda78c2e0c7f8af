// Rendering plus encoding speed of the error video (target: >= 100
// frames/s at 1280x720), on the paper's UAV run with its ten predictors: the
// overview, the follow view, the side view, the error trace and the RMSE list.
#include "chaostrack/render/run_render.hpp"
#include "chaostrack/render/video_encoder.hpp"
#include "chaostrack/render/video_frames.hpp"
#include "chaostrack/scenarios/run/runner.hpp"
#include "chaostrack/scenarios/file/scenario.hpp"
#include "test_paths.hpp"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>
#include <tuple>
#include <utility>

using namespace chaostrack;

namespace {

const scenarios::RunResult &paper_uav_run() {
  static const auto result = scenarios::run_scenario(
      scenarios::load_scenario(chaostrack::test::shipped_scenarios() / "paper-uav.yaml"));
  return result;
}

// The codec and preset of the benchmarks' "encoder" argument: 0 MPEG-4
// Part 2; 1, 2, 3 H.264 at x264's ultrafast (the default), superfast, veryfast.
std::pair<std::string, std::string> encoder_of(std::int64_t index) {
  static const char *presets[] = {"ultrafast", "ultrafast", "superfast", "veryfast"};
  return {index == 0 ? "mp4v" : "avc1", presets[index]};
}

// The parts apart: drawing the frames alone, on one thread.
void BM_DrawFrames(benchmark::State &state) {
  const cv::Size size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  render::VideoFrames frames(paper_uav_run(), size);
  cv::Mat frame(size, CV_8UC3);
  long drawn = 0;
  for (auto _ : state)
    for (std::size_t k = 0; k < frames.count(); ++k, ++drawn)
      frames.draw(k, frame);
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(drawn), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DrawFrames)
    ->ArgNames({"w", "h"})
    ->Args({1280, 720})
    ->Args({640, 360})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();

// ... and encoding 300 drawn frames alone (drawn once, before timing).
void BM_EncodeFrames(benchmark::State &state) {
  const cv::Size size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  render::VideoFrames frames(paper_uav_run(), size);
  std::vector<cv::Mat> drawn(frames.count());
  for (std::size_t k = 0; k < drawn.size(); ++k) {
    drawn[k].create(size, CV_8UC3);
    frames.draw(k, drawn[k]);
  }
  render::EncoderSettings settings;
  std::tie(settings.codec, settings.preset) = encoder_of(state.range(2));
  const auto path = std::filesystem::temp_directory_path() / "chaostrack_bench_encode.mp4";
  long encoded = 0;
  std::string description;
  for (auto _ : state) {
    render::VideoEncoder encoder(path, size, settings);
    for (const auto &f : drawn)
      encoder.write(f);
    encoder.finish();
    encoded += static_cast<long>(drawn.size());
    description = encoder.description();
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(encoded), benchmark::Counter::kIsRate);
  state.counters["bytes"] = static_cast<double>(std::filesystem::file_size(path));
  state.SetLabel(description);
}
BENCHMARK(BM_EncodeFrames)
    ->ArgNames({"w", "h", "encoder"})
    ->ArgsProduct({{1280}, {720}, {0, 1, 2, 3}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();

void BM_RunVideo(benchmark::State &state) {
  const auto &result = paper_uav_run();
  if (result.predictors.size() != 10)
    state.SkipWithError("paper-uav.yaml no longer has 10 predictors");
  render::VideoOptions o;
  o.width = static_cast<int>(state.range(0));
  o.height = static_cast<int>(state.range(1));
  std::tie(o.codec, o.preset) = encoder_of(state.range(2));
  const auto path = std::filesystem::temp_directory_path() / "chaostrack_bench_video.mp4";
  long frames = 0;
  std::string codec;
  for (auto _ : state) {
    const auto report = render::write_run_video(result, path, o);
    frames += report.frames;
    codec = report.encoder;
  }
  state.counters["frames"] = static_cast<double>(frames);
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.SetLabel(codec);
}
// Wall time matters: the encoder runs threads of its own. frames / wall time = frames/s.
BENCHMARK(BM_RunVideo)
    ->ArgNames({"w", "h", "encoder"})
    ->ArgsProduct({{1280}, {720}, {0, 1, 2, 3}})
    ->Args({640, 360, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();

} // namespace

BENCHMARK_MAIN();
