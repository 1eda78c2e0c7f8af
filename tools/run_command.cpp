// chaostrack run: scenarios -> simulate, sense, predict online, score, write.
#include "cli_common.hpp"

#include "chaostrack/predictor/factory.hpp"
#include "chaostrack/render/run_render.hpp"
#include "chaostrack/render/tracking_plots.hpp"
#include "chaostrack/report/html_report.hpp"
#include "chaostrack/report/junit.hpp"
#include "chaostrack/scenarios/expectations/expectations.hpp"
#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/scenarios/run/run_outputs.hpp"
#include "chaostrack/scenarios/run/runner.hpp"
#include "chaostrack/scenarios/run/tracking_outputs.hpp"

#include <boost/program_options.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>

namespace po = boost::program_options;
namespace fs = std::filesystem;
using namespace chaostrack::scenarios;

namespace chaostrack::cli {
namespace {

std::vector<fs::path> shipped_scenarios() {
  std::vector<fs::path> files;
  for (const auto &e : fs::directory_iterator(shipped_directory()))
    if (e.path().extension() == ".yaml")
      files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

struct Options {
  std::vector<std::string> scenarios, plugins, python;
  std::string out, junit, summary_md;
  std::uint64_t seed = 0;
  int samples = 0;
  std::string video_size = "1280x720", codec = "auto", error_scale = "robust", video_frames;
  std::string preset = render::VideoOptions{}.preset;
  int crf = render::VideoOptions{}.crf;
  double fps = 30.0;
};

} // namespace

int run_command(const std::vector<std::string> &args) {
  Options o;
  po::options_description d("chaostrack run [SCENARIO.yaml ...] [options]\n\n"
                            "Runs each scenario online and writes metrics.json, metrics.csv, "
                            "trajectory.csv, plots,\nthe error video and report.html; checks "
                            "the scenario's expectations (PASS/FAIL).\nWith no scenario, runs "
                            "the shipped suite into ./results/<name>/ (and index.html).\n" +
                            std::string(kExitCodesHelp) + "\nOptions");
  d.add_options()("help,h", "show this help")(
      "out", po::value(&o.out),
      "output directory (one scenario: the files go here; several: DIR/<name>/; "
      "default ./results[/<name>])")("seed", po::value(&o.seed),
                                     "replace every noise seed by streams of this one")(
      "samples", po::value(&o.samples),
      "shorten each run to at most N samples")("list", "list the shipped scenarios and exit")(
      "list-predictors", "list the predictor types (built-in and registered) and exit")(
      "plugin", po::value(&o.plugins)->composing(), kPluginHelp)(
      "python", po::value(&o.python)->composing(), kPythonHelp)("no-video", "write no video")(
      "no-plots", "write no plots")("no-report", "write no report.html / index.html")(
      "error-scale", po::value(&o.error_scale)->default_value(o.error_scale),
      "errors.png: robust (fit every predictor within 10x of the median one, clip and name "
      "the others) or full (fit the worst)")(
      "no-expect", "check no expectation (they are of the full run, not of a --samples one)")(
      "junit", po::value(&o.junit), kJunitHelp)("summary-md", po::value(&o.summary_md),
                                                kSummaryHelp)(
      "video-size", po::value(&o.video_size)->default_value(o.video_size), "video WIDTHxHEIGHT")(
      "fps", po::value(&o.fps)->default_value(o.fps), "video frames per second")(
      "video-codec", po::value(&o.codec)->default_value(o.codec),
      "auto (H.264 avc1 where FFmpeg has libx264, else mp4v), avc1 or mp4v (browsers do not "
      "play mp4v)")("video-preset", po::value(&o.preset)->default_value(o.preset),
                    "H.264 speed preset, ultrafast ... veryslow (slower: smaller files)")(
      "video-crf", po::value(&o.crf)->default_value(o.crf),
      "H.264 constant rate factor, 0 (lossless) ... 51 (23: x264's default quality)")(
      "video-frames", po::value(&o.video_frames),
      "also write these frames of the video as PNG stills (frame-K.png; K,K,... sample "
      "indices from 0), at --video-size; with --no-video, only them");
  po::options_description hidden;
  hidden.add_options()("scenario", po::value(&o.scenarios));
  po::options_description all;
  all.add(d).add(hidden);
  po::positional_options_description positional;
  positional.add("scenario", -1);
  po::variables_map vm;
  render::VideoOptions video;
  std::vector<std::size_t> stills;
  try {
    po::store(po::command_line_parser(args).options(all).positional(positional).run(), vm);
    po::notify(vm);
    if (vm.count("samples") && o.samples < 2)
      throw po::error(fmt::format("--samples must be >= 2, got {}", o.samples));
    if (o.error_scale != "robust" && o.error_scale != "full")
      throw po::error(fmt::format("--error-scale must be robust or full, got '{}'", o.error_scale));
    int w = 0, h = 0;
    char x = 0, rest = 0;
    if (std::sscanf(o.video_size.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || x != 'x')
      throw po::error(fmt::format("--video-size must be WIDTHxHEIGHT, got '{}'", o.video_size));
    video.width = w;
    video.height = h;
    video.fps = o.fps;
    video.codec = o.codec;
    video.preset = o.preset;
    video.crf = o.crf;
    try {
      video.validate();
    } catch (const std::invalid_argument &e) {
      throw po::error(std::string("--video-*/--fps: ") + e.what());
    }
    if (vm.count("video-frames")) {
      std::stringstream list(o.video_frames);
      for (std::string item; std::getline(list, item, ',');) {
        std::size_t used = 0;
        unsigned long k = 0;
        try {
          k = std::stoul(item, &used);
        } catch (const std::exception &) {
          used = 0;
        }
        if (used == 0 || used != item.size() || item[0] == '-')
          throw po::error(fmt::format(
              "--video-frames must be sample indices K,K,... (from 0), got '{}'", o.video_frames));
        stills.push_back(k);
      }
    }
  } catch (const po::error &e) {
    std::cerr << "chaostrack run: " << option_error(e, d) << " (see --help)\n";
    return kExitBadInput;
  }
  if (vm.count("help")) {
    std::cout << d << '\n';
    return kExitOk;
  }
  std::shared_ptr<void> python;
  if (const int status = report_errors("run", [&] {
        load_plugins(o.plugins);
        python = load_python_files(o.python);
        return kExitOk;
      }))
    return status;
  if (vm.count("list-predictors")) {
    const auto &registry = predictor::predictor_registry();
    for (const auto &name : registry.names())
      fmt::print("{:<14} {}\n", name, registry.at(name).summary);
    return kExitOk;
  }

  std::vector<Scenario> scenarios;
  bool suite = o.scenarios.empty();
  constexpr int kLoaded = -1; // not an exit code: go on and run them
  const int loaded = report_errors("run", [&] {
    if (vm.count("list")) {
      for (const auto &p : shipped_scenarios())
        std::cout << p.string() << '\n';
      return kExitOk;
    }
    std::vector<fs::path> files(o.scenarios.begin(), o.scenarios.end());
    if (suite)
      files = shipped_scenarios();
    for (const auto &f : files) { // every scenario is checked before any runs
      scenarios.push_back(load_scenario(f));
      for (const auto &py : o.python) // recorded: the resolved scenario says how to rerun it
        scenarios.back().python_files.push_back(fs::absolute(py).lexically_normal().string());
      for (const auto &w : scenarios.back().warnings)
        std::cerr << w << '\n';
    }
    return kLoaded;
  });
  if (loaded != kLoaded)
    return loaded;

  RunOptions run_options;
  if (vm.count("seed"))
    run_options.seed = o.seed;
  if (vm.count("samples"))
    run_options.max_samples = o.samples;
  const bool many = scenarios.size() > 1;
  const bool reports = !vm.count("no-report");
  const fs::path root = o.out.empty() ? fs::path("results") : fs::path(o.out);
  int failures = 0, bad_input = 0;
  std::vector<std::pair<fs::path, std::string>> written;
  std::vector<report::RunRecord> records;
  std::vector<report::FailedRun> failed_runs;
  std::vector<report::TestSuite> suites;
  std::vector<ExpectationOutcome> outcomes;
  if (vm.count("no-expect"))
    for (auto &sc : scenarios)
      sc.expect.clear();
  for (const auto &sc : scenarios) {
    const fs::path dir = many || o.out.empty() ? root / sc.name : root;
    const auto start = std::chrono::steady_clock::now();
    auto seconds = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    auto failed = [&](const std::exception &e) {
      std::cerr << fmt::format("chaostrack run: {}: {}\n", sc.name, e.what());
      std::vector<std::string> names;
      for (const auto &p : sc.predictors)
        names.push_back(p.display_name());
      failed_runs.push_back({sc.name, e.what()});
      suites.push_back(report::failed_run_suite(sc.name, names, e.what(), seconds()));
    };
    try {
      if (sc.tracker) { // a tracker's run: its own outputs and table
        const auto result = run_tracking(sc, run_options);
        const auto run_outcomes = evaluate_expectations(sc, result);
        write_tracking_outputs(result, dir, expectations_json(run_outcomes));
        print_tracking_table(std::cout, result);
        outcomes.insert(outcomes.end(), run_outcomes.begin(), run_outcomes.end());
        if (sc.outputs.plots && !vm.count("no-plots"))
          render::write_tracking_plots(result, dir);
        for (std::size_t k : stills) {
          const auto png = dir / fmt::format("frame-{}.png", k);
          render::write_png(png, render::tracking_frame(result, k, {video.width, video.height}));
          std::cout << fmt::format("  still: {}\n", png.string());
        }
        if (sc.outputs.video && !vm.count("no-video")) {
          const auto v = render::write_tracking_video(result, dir / "video.mp4", video);
          std::cout << fmt::format("  video: {} frames {}x{} {} ({}) -> {}\n", v.frames,
                                   video.width, video.height, v.codec, v.encoder, v.path.string());
        }
        if (reports) // the tracking table, per target, the plots and the video
          report::write_folder_index(dir, {sc.name, sc.description,
                                           {"metrics.csv", "targets.csv"},
                                           expectations_json(run_outcomes),
                                           "report.html"});
        // Not in the suite's summary.csv: its metrics.csv has a tracker's columns.
        std::cout << fmt::format("  -> {}\n", dir.string());
        continue;
      }
      const auto result = run_scenario(sc, run_options);
      for (const auto &w : result.series.warnings)
        std::cerr << fmt::format("chaostrack run: {}: warning: {}\n", sc.name, w);
      const auto run_outcomes = evaluate_expectations(sc, result);
      const auto expectations = expectations_json(run_outcomes);
      write_run_outputs(sc, result, expectations, dir);
      print_table(std::cout, result);
      for (const auto &why : result.unscored()) { // outputs written, the run failed
        std::cerr << fmt::format("chaostrack run: {}: {}\n", sc.name, why);
        ++failures;
      }
      written.emplace_back(dir, sc.name);
      outcomes.insert(outcomes.end(), run_outcomes.begin(), run_outcomes.end());
      report::RunRecord record{sc.name, dir, metrics_json(sc, result, expectations)};
      // Plots and video come after the metrics: a failure here keeps them.
      if (sc.outputs.plots && !vm.count("no-plots"))
        render::write_run_plots(result, dir,
                                o.error_scale == "full" ? render::ErrorScale::full
                                                        : render::ErrorScale::robust);
      if (!stills.empty())
        for (const auto &png :
             render::write_video_frames(result, dir, stills, {video.width, video.height}))
          std::cout << fmt::format("  still: {}\n", png.string());
      if (sc.outputs.video && !vm.count("no-video")) {
        try {
          const auto v = render::write_run_video(result, dir / "video.mp4", video);
          std::cout << fmt::format("  video: {} frames {}x{} {} ({}) -> {}\n", v.frames,
                                   video.width, video.height, v.codec, v.encoder, v.path.string());
        } catch (const std::exception &e) {
          std::cerr << fmt::format("chaostrack run: {}: video failed (metrics were written): {}\n",
                                   sc.name, e.what());
          ++failures;
        }
      }
      if (reports)
        report::write_run_report(record);
      suites.push_back(report::run_suite(record.metrics, seconds()));
      records.push_back(std::move(record));
      std::cout << fmt::format("  -> {}\n", dir.string());
    } catch (const std::invalid_argument &e) {
      failed(e);
      ++bad_input;
    } catch (const std::exception &e) {
      failed(e);
      ++failures;
    }
  }
  if (many && !written.empty()) {
    // One table of every scenario's metrics.
    try {
      std::vector<fs::path> dirs;
      for (const auto &w : written)
        dirs.push_back(w.first);
      write_suite_summary(root / "summary.csv", dirs);
      std::cout << fmt::format("summary of {} scenarios -> {}\n", written.size(),
                               (root / "summary.csv").string());
    } catch (const std::exception &e) {
      std::cerr << "chaostrack run: " << e.what() << '\n';
      ++failures;
    }
  }
  const int written_ci = report_errors("run", [&] {
    if (many && reports && !records.empty())
      report::write_suite_index(root, records, failed_runs, "chaostrack results");
    if (!o.junit.empty())
      report::write_junit(o.junit, suites);
    if (!o.summary_md.empty())
      report::write_text_file(o.summary_md,
                              report::summary_markdown(records, failed_runs, o.summary_md));
    return kExitOk;
  });
  if (!outcomes.empty())
    std::cout << '\n' << expectations_table(outcomes);
  if (failures || written_ci == kExitFailure)
    return kExitFailure;
  if (bad_input || written_ci == kExitBadInput)
    return kExitBadInput;
  return all_passed(outcomes) ? kExitOk : kExitExpectationFailed;
}

} // namespace chaostrack::cli
