// chaostrack: the command-line front end. Each subcommand is a thin layer
// over the libraries.
#include "cli_common.hpp"

#include "chaostrack/predictor/parameters.hpp"
#include "chaostrack/predictor/plugin.hpp"

#include <boost/program_options.hpp>

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <set>

namespace chaostrack::cli {

std::vector<double> parse_numbers(const std::string &option, const std::string &text,
                                  std::size_t count) {
  std::vector<double> values;
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto end = std::min(text.find(',', start), text.size());
    const std::string token = text.substr(start, end - start);
    errno = 0;
    char *stop = nullptr;
    const double v = std::strtod(token.c_str(), &stop);
    if (token.empty() || *stop != '\0' || errno == ERANGE || !std::isfinite(v))
      throw std::invalid_argument(
          fmt::format("--{}: '{}' is not a finite number (in '{}')", option, token, text));
    values.push_back(v);
    start = end + 1;
  }
  if (values.size() == 1 && count == 3)
    values.assign(3, values[0]); // one value for all three axes
  if (values.size() != count)
    throw std::invalid_argument(
        fmt::format("--{}: expected {} comma-separated numbers, got '{}'", option, count, text));
  return values;
}

int report_errors(const std::string &command, const std::function<int()> &body) {
  try {
    return body();
  } catch (const std::invalid_argument &e) {
    std::cerr << "chaostrack " << command << ": " << e.what() << '\n';
    return kExitBadInput;
  } catch (const std::exception &e) {
    std::cerr << "chaostrack " << command << ": " << e.what() << '\n';
    return kExitFailure;
  }
}

std::string option_error(const std::exception &e,
                         const boost::program_options::options_description &options) {
  const auto *unknown = dynamic_cast<const boost::program_options::unknown_option *>(&e);
  if (!unknown)
    return e.what();
  std::string name = unknown->get_option_name();
  name.erase(0, name.find_first_not_of('-'));
  std::set<std::string> known;
  for (const auto &o : options.options())
    if (!o->long_name().empty())
      known.insert(o->long_name());
  const std::string hint = predictor::did_you_mean(name, known);
  return hint.empty() ? e.what()
                      : fmt::format("{} (did you mean '--{}'?)", e.what(),
                                    hint.substr(hint.find('\'') + 1,
                                                hint.rfind('\'') - hint.find('\'') - 1));
}

void load_plugins(const std::vector<std::string> &paths) {
  for (const auto &p : paths)
    predictor::load_plugin(p);
}

} // namespace chaostrack::cli

namespace {
void usage(std::ostream &out) {
  out << "usage: chaostrack <command> [options]\n\n"
         "commands:\n"
         "  run        run scenarios (YAML) online: simulate, sense, predict, score;\n"
         "             with no scenario, the shipped suite into ./results\n"
         "  experiment the paper's experiments: identification (Table 1), table3, table4,\n"
         "             or any comparison file\n"
         "  sweep      noise sweeps over a grid of cases, parallel, resumable, shardable\n"
         "             (and across machines with mpirun); 'sweep merge' joins shards\n"
         "  predictors the predictor types and every parameter each declares\n"
         "  compare    compare two results folders, flag regressions (exit 3)\n"
         "  tune       fit a predictor's parameters on training seeds, report on test seeds\n"
         "  simulate   simulate a model (UAV 3-DOF or Lorenz) and write truth and\n"
         "             measurement CSV; with no model options, the paper's cases\n\n"
         "Run 'chaostrack <command> --help' for the command's options.\n";
}
} // namespace

int main(int argc, char **argv) {
  using namespace chaostrack::cli;
  if (argc < 2) {
    usage(std::cerr);
    return kExitBadInput;
  }
  const std::string command = argv[1];
  const std::vector<std::string> args(argv + 2, argv + argc);
  if (command == "--help" || command == "-h" || command == "help") {
    usage(std::cout);
    return kExitOk;
  }
  if (command == "predictors")
    return predictors_command(args);
  if (command == "run")
    return run_command(args);
  if (command == "experiment")
    return experiment_command(args);
  if (command == "simulate")
    return simulate_command(args);
  if (command == "sweep")
    return sweep_command(args);
  if (command == "compare")
    return compare_command(args);
  if (command == "tune")
    return tune_command(args);
  std::cerr << fmt::format("chaostrack: unknown command '{}'\n", command);
  usage(std::cerr);
  return kExitBadInput;
}
