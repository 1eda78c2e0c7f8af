// chaostrack experiment: the paper's experiment 1 (Table 1, identification)
// and the comparisons of experiments 2 and 3 (Tables 3 and 4).
#include "cli_common.hpp"

#include "chaostrack/render/experiment_plots.hpp"
#include "chaostrack/scenarios/experiments/comparison_experiment.hpp"
#include "chaostrack/scenarios/experiments/identification_experiment.hpp"
#include "chaostrack/scenarios/experiments/ngrc_experiment.hpp"

#include <boost/program_options.hpp>
#include <fmt/format.h>

#include <chrono>

#include <filesystem>
#include <iostream>

namespace po = boost::program_options;
using namespace chaostrack::scenarios;

namespace chaostrack::cli {

int experiment_command(const std::vector<std::string> &args) {
  std::string which, file, out, junit, summary_md;
  std::vector<std::string> plugins, python_files;
  int runs = 0, jobs = 0;
  std::uint64_t seed = 0;
  po::options_description d(
      "chaostrack experiment identification|table3|table4|ngrc|comparison [FILE] [options]\n\n"
      "  identification  the paper's experiment 1 (Table 1): identify a known Volterra filter\n"
      "                  with the PSO under each initial population\n"
      "  table3          experiment 2: Lorenz-X with OTP-SSCT identified by our PSO, IPSO, GA,\n"
      "                  BAS and WLS\n"
      "  table4          experiment 3: the UAV run with OTP-SSCT, LSTM, KLMS, KRLS, SVR, WLS,\n"
      "                  the Kalman filters and the IMM\n"
      "  ngrc            NG-RC as published (Gauthier et al. 2021) on Lorenz63, beside the\n"
      "                  ngrc predictor; --runs sets the trials (default 10)\n"
      "  comparison      any comparison experiment file (FILE required)\n"
      "Without FILE, the shipped file in scenarios/shipped/experiments/.\nA comparison "
      "file's expectations are checked on the means over its runs.\n" +
      std::string(kExitCodesHelp) + "\nOptions");
  d.add_options()("help,h", "show this help")(
      "out", po::value(&out), "output directory (default results/<experiment name>)")(
      "runs", po::value(&runs), "runs (default: the file's)")("seed", po::value(&seed),
                                                              "master seed (default: the file's)")(
      "jobs", po::value(&jobs), "comparison runs at a time (default: one per core)")(
      "plugin", po::value(&plugins)->composing(),
      kPluginHelp)("python", po::value(&python_files)->composing(), kPythonHelp)(
      "junit", po::value(&junit), kJunitHelp)("summary-md", po::value(&summary_md), kSummaryHelp);
  po::options_description hidden;
  hidden.add_options()("which", po::value(&which))("file", po::value(&file));
  po::options_description all;
  all.add(d).add(hidden);
  po::positional_options_description positional;
  positional.add("which", 1).add("file", 1);
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(args).options(all).positional(positional).run(), vm);
    po::notify(vm);
    if (vm.count("runs") && runs < 1)
      throw po::error(fmt::format("--runs must be >= 1, got {}", runs));
    if (vm.count("jobs") && jobs < 1)
      throw po::error(fmt::format("--jobs must be >= 1, got {}", jobs));
  } catch (const po::error &e) {
    std::cerr << "chaostrack experiment: " << option_error(e, d) << " (see --help)\n";
    return kExitBadInput;
  }
  if (vm.count("help")) {
    std::cout << d << '\n';
    return kExitOk;
  }
  std::shared_ptr<void> python;
  if (const int status = report_errors("experiment", [&] {
        load_plugins(plugins);
        python = load_python_files(python_files);
        return kExitOk;
      }))
    return status;
  const std::filesystem::path shipped = shipped_directory() / "experiments";
  if (which == "table3" || which == "table4" || which == "comparison") {
    if (which == "comparison" && file.empty()) {
      std::cerr << "chaostrack experiment comparison: needs an experiment FILE (see --help)\n";
      return kExitBadInput;
    }
    return report_errors("experiment", [&] {
      auto experiment =
          load_comparison_experiment(file.empty() ? shipped / fmt::format("paper-{}.yaml", which)
                                                  : std::filesystem::path(file));
      if (vm.count("runs"))
        experiment.runs = runs;
      if (vm.count("seed"))
        experiment.seed = seed;
      const auto start = std::chrono::steady_clock::now();
      const auto report = run_comparison_experiment(experiment, jobs);
      const std::string dir = out.empty() ? "results/" + experiment.name : out;
      write_comparison_report(report, dir);
      if (const auto plot = render::write_anees_plot(report, dir))
        std::cout << fmt::format("  Monte Carlo NEES -> {}\n", plot->string());
      if (const auto plot = render::write_truths_plot(report, dir))
        std::cout << fmt::format("  the runs' flights -> {}\n", plot->string());
      const std::string table = comparison_markdown(report);
      std::cout << table
                << fmt::format("\n-> {0}/table.md, {0}/table.csv, {0}/summary.csv, "
                               "{0}/runs.csv, {0}/index.html\n",
                               dir);
      CiOutputs ci;
      ci.title = report.name;
      ci.description = report.description;
      ci.folder = dir;
      ci.tables = {"summary.csv", "horizons.csv", "table.csv"};
      ci.table_markdown = table;
      ci.outcomes = evaluate_expectations(experiment, report);
      for (const auto &row : report.rows)
        ci.runs.emplace_back(row.name, "");
      ci.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      ci.junit = junit;
      ci.summary_md = summary_md;
      return write_ci_outputs(ci);
    });
  }
  if (which == "ngrc") {
    return report_errors("experiment", [&] {
      for (NgrcExperiment experiment : ngrc_trajectories()) {
        if (vm.count("runs"))
          experiment.trials = runs;
        const auto report = run_ngrc_experiment(experiment);
        print_ngrc_report(std::cout, report);
        const std::string dir =
            (out.empty() ? "results/" + experiment.name : out) + "/" + experiment.trajectory;
        write_ngrc_report(report, dir);
        std::cout << fmt::format("-> {0}/trials.csv, {0}/summary.csv\n\n", dir);
      }
      return kExitOk;
    });
  }
  if (which != "identification") {
    std::cerr << fmt::format("chaostrack experiment: unknown experiment '{}' (expected "
                             "identification, table3, table4, ngrc or comparison)\n",
                             which);
    return kExitBadInput;
  }
  if (out.empty())
    out = "results/identification";
  return report_errors("experiment", [&] {
    const std::filesystem::path path =
        file.empty() ? shipped / "paper-identification.yaml" : std::filesystem::path(file);
    auto experiment = load_identification_experiment(path);
    if (vm.count("runs"))
      experiment.runs = runs;
    if (vm.count("seed"))
      experiment.seed = seed;
    const auto report = run_identification_experiment(experiment);
    print_identification_report(std::cout, report);
    write_identification_report(report, out);
    std::cout << fmt::format("-> {}/table1.csv, {}/summary.csv\n", out, out);
    return kExitOk;
  });
}

} // namespace chaostrack::cli
