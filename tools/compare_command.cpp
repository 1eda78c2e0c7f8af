// chaostrack compare NEW BASE: the regression check of two results folders.
#include "cli_common.hpp"

#include "chaostrack/report/compare.hpp"
#include "chaostrack/report/sweep_compare.hpp"

#include <boost/program_options.hpp>
#include <fmt/format.h>

#include <cmath>
#include <iostream>

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace chaostrack::cli {
namespace {

// "5%" -> 0.05, "0.05" -> 0.05.
double parse_tolerance(const std::string &text) {
  const bool percent = !text.empty() && text.back() == '%';
  const std::string digits = percent ? text.substr(0, text.size() - 1) : text;
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(digits, &used);
  } catch (const std::exception &) {
    used = 0;
  }
  // Decimal only: stod also reads hexadecimal ("0x5" would be 5) and "inf".
  if (digits.empty() || digits.find_first_not_of("0123456789.eE+-") != std::string::npos ||
      used != digits.size() || !(v >= 0) || !std::isfinite(v))
    throw std::invalid_argument(
        fmt::format("--tolerance must be a number >= 0 or a percentage (5%), got '{}'", text));
  return percent ? v / 100 : v;
}

} // namespace

int compare_command(const std::vector<std::string> &args) {
  std::vector<std::string> folders, metrics;
  std::string tolerance = "5%", out;
  double absolute = 0, coverage_tolerance = 0.02;
  po::options_description d(
      "chaostrack compare NEW_DIR BASE_DIR [options]\n\n"
      "Matches scenario x predictor between two results folders (a run folder or a suite\n"
      "folder of `chaostrack run`), prints old, new and the change of each metric, flags\n"
      "each change beyond the tolerance (lower is better for every metric), and writes\n"
      "compare.md and compare.csv. By default: rmse_3d at every horizon, and NEES and\n"
      "coverage_95 where a predictor states a covariance (flagged when they move away\n"
      "from their ideal: the dimension, 0.95). A scenario or predictor of BASE missing\n"
      "from NEW is a regression unless --allow-missing; one only in NEW is listed.\n"
      "Two sweep folders (of `chaostrack sweep`): per scenario, setting, sigma, predictor\n"
      "and horizon, the median rmse_3d over the seeds, and the paired seed-level test\n"
      "(t on the per-seed log ratios); a regression needs the test's support (p < 0.05),\n"
      "fewer than 5 common seeds is 'not measured'.\n"
      "exit codes: 0 no regression; 2 bad input (not a results folder, an option,\n"
      "  nothing in common to compare); 3 a regression\nOptions");
  d.add_options()("help,h", "show this help")("tolerance",
                                              po::value(&tolerance)->default_value(tolerance),
                                              "relative change flagged: 5% or 0.05")(
      "absolute", po::value(&absolute)->default_value(absolute),
      "and by more than this (the metric's unit), so a change of ~0 is not flagged")(
      "coverage-tolerance", po::value(&coverage_tolerance)->default_value(coverage_tolerance),
      "coverage_95 flagged when it moves further from 0.95 by more than this")(
      "allow-missing", "a scenario or predictor of BASE missing from NEW is not a regression")(
      "metric", po::value(&metrics)->composing(),
      "metric to compare, repeatable (default: rmse_3d at every horizon, nees and "
      "coverage_95 where stated): rmse_3d, max_error_3d, fraction_above_threshold, nees, "
      "coverage_95, step_time_median_us, step_time_p95_us, rmse[x], mae[x]; "
      "error metrics take @hN for N samples ahead, e.g. rmse_3d@h5")(
      "out", po::value(&out), "where compare.md and compare.csv go (default NEW_DIR)");
  po::options_description hidden;
  hidden.add_options()("folder", po::value(&folders));
  po::options_description all;
  all.add(d).add(hidden);
  po::positional_options_description positional;
  positional.add("folder", -1);
  po::variables_map vm;
  report::CompareOptions options;
  try {
    po::store(po::command_line_parser(args).options(all).positional(positional).run(), vm);
    po::notify(vm);
    if (vm.count("help")) {
      std::cout << d << '\n';
      return kExitOk;
    }
    if (folders.size() != 2)
      throw po::error(fmt::format("needs NEW_DIR and BASE_DIR, got {} folder(s)", folders.size()));
    options.tolerance = parse_tolerance(tolerance);
    options.absolute = absolute;
    options.coverage_tolerance = coverage_tolerance;
    options.allow_missing = vm.count("allow-missing") > 0;
    if (!metrics.empty())
      options.metrics = metrics;
    options.validate();
  } catch (const std::exception &e) {
    std::cerr << "chaostrack compare: " << option_error(e, d) << " (see --help)\n";
    return kExitBadInput;
  }
  int regressions = 0;
  const int status = report_errors("compare", [&] {
    // Two sweep folders: per point and horizon, with the seed-level test.
    const bool sweeps[2] = {report::is_sweep_folder(folders[0]),
                            report::is_sweep_folder(folders[1])};
    if (sweeps[0] != sweeps[1])
      throw std::invalid_argument(
          fmt::format("{} is a sweep's folder and {} is not: compare a sweep with a sweep",
                      folders[sweeps[0] ? 0 : 1], folders[sweeps[0] ? 1 : 0]));
    const auto result =
        sweeps[0] ? report::compare_sweeps(folders[0], folders[1], options)
                  : report::compare_results(report::read_results_folder(folders[0]),
                                            report::read_results_folder(folders[1]), options);
    if (result.comparisons() == 0)
      throw std::invalid_argument(fmt::format(
          "nothing to compare: no scenario x predictor of {} is measured in {} (renamed?)",
          folders[1], folders[0]));
    std::cout << report::compare_text(result, options);
    const fs::path dir = out.empty() ? fs::path(folders[0]) : fs::path(out);
    report::write_text_file(dir / "compare.md", report::compare_markdown(result, options));
    report::write_text_file(dir / "compare.csv", report::compare_csv(result));
    regressions = result.regressions();
    return kExitOk;
  });
  if (status != kExitOk)
    return status;
  return regressions ? kExitExpectationFailed : kExitOk;
}

} // namespace chaostrack::cli
