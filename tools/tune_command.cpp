// chaostrack tune SCENARIO --predictor SPEC --params a,b: a predictor's
// numeric parameters fitted on training seeds and reported on others.
#include "cli_common.hpp"

#include "chaostrack/render/tune_plots.hpp"
#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/scenarios/run/tuning.hpp"

#include <boost/program_options.hpp>
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <unistd.h>

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace chaostrack::cli {
namespace {

std::vector<std::uint64_t> parse_seeds(const std::string &option, const std::string &text) {
  try {
    return scenarios::parse_seed_list(text);
  } catch (const std::invalid_argument &e) {
    throw std::invalid_argument(fmt::format("--{}: {}", option, e.what()));
  }
}

std::vector<std::string> split_words(const std::string &text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto end = std::min(text.find(',', start), text.size());
    if (end > start)
      out.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

} // namespace

int tune_command(const std::vector<std::string> &args) {
  std::string file, predictor, params, objective = "rmse_3d@1", train = "1-10", test = "11-30";
  std::string algorithm = "bobyqa", out;
  std::vector<std::string> bounds, plugins, python_files;
  double split = 0.5;
  int budget = 60;
  std::string vary = "noise";
  po::options_description d(
      "chaostrack tune SCENARIO.yaml --predictor SPEC --params a,b [options]\n\n"
      "Fits the named numeric parameters of any predictor type (built-in, plugin, external,\n"
      "Python) to the scenario: a derivative-free search (NLopt) within the declared ranges,\n"
      "in log space for positive scales, of the objective averaged over the training seeds\n"
      "(a recorded track: its first part). Then the tuned and the given settings are scored\n"
      "side by side on the test seeds (the rest of the track) with the seed-level test.\n"
      "Writes DIR/tuned.yaml (a predictors: entry), DIR/tune.json (every evaluation) and\n"
      "DIR/convergence.png.\n" +
      std::string(kExitCodesHelp) + "\nOptions");
  d.add_options()("help,h", "show this help")(
      "predictor", po::value(&predictor),
      "the starting point: a YAML entry '{type: imm, measurement_noise: 2}', a type, or the "
      "name or label of one of the scenario's predictors")(
      "params", po::value(&params), "the parameters to tune, e.g. process_noise,measurement_noise")(
      "objective", po::value(&objective)->default_value(objective),
      "metric@H (H samples, or Hs seconds), or a weighted sum 0.5*rmse_3d@1s+0.5*rmse_3d@5s; "
      "metrics: rmse_3d, max_error_3d, mae, log_score, coverage_error")(
      "train-seeds", po::value(&train)->default_value(train), "the seeds the search averages over")(
      "test-seeds", po::value(&test)->default_value(test), "the seeds the result is reported on")(
      "split", po::value(&split)->default_value(split), "a recorded track: the share it trains on")(
      "algorithm", po::value(&algorithm)->default_value(algorithm),
      "bobyqa, neldermead, sbplx, cobyla (local); direct, crs (global)")(
      "budget", po::value(&budget)->default_value(budget), "evaluations at most")(
      "vary", po::value(&vary)->default_value(vary),
      "noise: each seed its noise on the scenario's flight; all: each seed also its own flight "
      "(random maneuvers redrawn, the initial state and waypoints within the default spreads)")(
      "bounds", po::value(&bounds)->composing(), "narrow a range: NAME=LO:HI (repeatable)")(
      "out", po::value(&out), "output directory (default results/tune-<scenario>)")(
      "plugin", po::value(&plugins)->composing(),
      kPluginHelp)("python", po::value(&python_files)->composing(), kPythonHelp);
  po::options_description hidden;
  hidden.add_options()("file", po::value(&file));
  po::options_description all;
  all.add(d).add(hidden);
  po::positional_options_description positional;
  positional.add("file", 1);
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(args).options(all).positional(positional).run(), vm);
    po::notify(vm);
  } catch (const po::error &e) {
    std::cerr << "chaostrack tune: " << option_error(e, d) << " (see --help)\n";
    return kExitBadInput;
  }
  if (vm.count("help")) {
    std::cout << d << '\n';
    return kExitOk;
  }
  std::shared_ptr<void> python;
  return report_errors("tune", [&] {
    load_plugins(plugins);
    python = load_python_files(python_files);
    if (file.empty())
      throw std::invalid_argument("needs a SCENARIO file (see --help)");
    if (predictor.empty() || params.empty())
      throw std::invalid_argument("needs --predictor and --params (see --help)");
    const scenarios::Scenario scenario = scenarios::load_scenario(file);
    scenarios::TuneSettings t;
    bool found = false;
    for (const auto &p : scenario.predictors)
      if (p.display_name() == predictor) {
        t.predictor = p;
        found = true;
        break;
      }
    if (!found)
      t.predictor = scenarios::parse_predictor_spec(predictor, "--predictor");
    t.params = split_words(params);
    t.objective = objective;
    t.train_seeds = parse_seeds("train-seeds", train);
    t.test_seeds = parse_seeds("test-seeds", test);
    t.split = split;
    t.algorithm = algorithm;
    t.budget = budget;
    t.vary = vary;
    for (const auto &b : bounds) {
      const auto eq = b.find('='), colon = b.find(':');
      if (eq == std::string::npos || colon == std::string::npos || colon < eq)
        throw std::invalid_argument(fmt::format("--bounds '{}': expected NAME=LO:HI", b));
      const auto v =
          parse_numbers("bounds", b.substr(eq + 1, colon - eq - 1) + "," + b.substr(colon + 1), 2);
      t.bounds[b.substr(0, eq)] = {v[0], v[1]};
    }
    const auto start = std::chrono::steady_clock::now();
    const bool tty = isatty(STDERR_FILENO);
    const auto progress = [&](const scenarios::TuneEvaluation &e, std::size_t made) {
      const double s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const double eta =
          s / static_cast<double>(made) * static_cast<double>(budget - static_cast<int>(made));
      if (!tty && made % 10 != 0 && static_cast<int>(made) != budget)
        return;
      std::string values;
      for (double v : e.values)
        values += fmt::format("{}{:.4g}", values.empty() ? "" : ", ", v);
      std::cerr << fmt::format(
          "{}tune: {}/{} evaluations, objective {:.5g} at ({}), ETA {:.0f} s{}", tty ? "\r" : "",
          made, budget, e.objective, values, std::max(eta, 0.0), tty ? "   " : "\n");
    };
    const auto report = scenarios::tune(scenario, t, progress);
    if (tty)
      std::cerr << '\n';
    const fs::path dir =
        out.empty() ? fs::path("results") / ("tune-" + scenario.name) : fs::path(out);
    scenarios::write_tune_outputs(report, t, dir);
    render::write_tune_plot(report, dir / "convergence.png");
    std::cout << scenarios::tune_report_text(report);
    std::cout << "  -> " << (dir / "tuned.yaml").string() << ", " << (dir / "tune.json").string()
              << ", " << (dir / "convergence.png").string() << '\n';
    return kExitOk;
  });
}

} // namespace chaostrack::cli
