#pragma once
// Shared helpers of the chaostrack subcommands: bad input is reported as one
// line and exit code 2, a failed run as one line and exit code 1.
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace chaostrack::cli {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;

// Parses "a,b,c" into exactly `count` finite numbers; throws invalid_argument
// naming the option.
std::vector<double> parse_numbers(const std::string &option, const std::string &text,
                                  std::size_t count);

// Runs `body`; bad input (std::invalid_argument) prints one line and gives
// kExitBadInput, any other failure one line and kExitFailure.
int report_errors(const std::string &command, const std::function<int()> &body);

// --plugin PATH (repeatable) of run, sweep, experiment and predictors.
constexpr const char *kPluginHelp =
    "load predictor types from a plugin (a shared library); repeatable";
// Loads each plugin; a PluginError (bad input) names the file and the reason.
void load_plugins(const std::vector<std::string> &paths);

int simulate_command(const std::vector<std::string> &args);
int run_command(const std::vector<std::string> &args);
int experiment_command(const std::vector<std::string> &args);
int sweep_command(const std::vector<std::string> &args);
int predictors_command(const std::vector<std::string> &args);

} // namespace chaostrack::cli
