#pragma once
// Shared helpers of the chaostrack subcommands: bad input is reported as one
// line and exit code 2, a failed run as one line and exit code 1.
#include "chaostrack/scenarios/expectations/expectations.hpp"

#include <filesystem>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace boost::program_options {
class options_description;
}

namespace chaostrack::cli {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitExpectationFailed = 3; // every run completed, an expectation failed

// The exit codes, for --help.
constexpr const char *kExitCodesHelp =
    "exit codes: 0 every run completed and every expectation passed; 1 a run failed;\n"
    "  2 bad input (a file, a parameter, an option); 3 runs completed but an expectation\n"
    "  failed (or, for compare, a regression)";

// Parses "a,b,c" into exactly `count` finite numbers; throws invalid_argument
// naming the option.
std::vector<double> parse_numbers(const std::string &option, const std::string &text,
                                  std::size_t count);

// Runs `body`; bad input (std::invalid_argument) prints one line and gives
// kExitBadInput, any other failure one line and kExitFailure.
int report_errors(const std::string &command, const std::function<int()> &body);

// An option error's message; an unknown option gets the nearest known one
// ("unrecognised option '--no-vido' (did you mean '--no-video'?)").
std::string option_error(const std::exception &e,
                         const boost::program_options::options_description &options);

// --plugin PATH (repeatable) of run, sweep, experiment and predictors.
constexpr const char *kPluginHelp =
    "load predictor types from a plugin (a shared library); repeatable";
// Loads each plugin; a PluginError (bad input) names the file and the reason.
void load_plugins(const std::vector<std::string> &paths);

// --python FILE.py (repeatable) of run, sweep, experiment and predictors.
constexpr const char *kPythonHelp =
    "run a Python file first; the predictor types it registers with "
    "chaostrack.register_predictor are usable by name; repeatable";
// Starts the embedded interpreter and runs the files (nothing without any);
// hold what it returns while the command runs. Bad input (a file missing or
// raising, or a chaostrack built without Python) throws invalid_argument.
std::shared_ptr<void> load_python_files(const std::vector<std::string> &paths);

// Where the shipped scenarios are: $CHAOSTRACK_SCENARIOS, the source tree this
// binary was built from, or the installed copy; throws std::runtime_error
// naming the places looked in.
std::filesystem::path shipped_directory();

// --junit FILE and --summary-md FILE of run, experiment and sweep.
constexpr const char *kJunitHelp =
    "write JUnit XML of the predictor runs and expectations (GitHub, GitLab, Jenkins)";
constexpr const char *kSummaryHelp =
    "write a Markdown summary (metrics, failures, links), e.g. $GITHUB_STEP_SUMMARY";

// What an experiment or a sweep hands to write_ci_outputs.
struct CiOutputs {
  std::string title, description;
  std::filesystem::path folder;    // the results folder
  std::vector<std::string> tables; // its CSV files for index.html
  std::string table_markdown;      // for --summary-md
  std::vector<scenarios::ExpectationOutcome> outcomes;
  std::vector<std::pair<std::string, std::string>> runs; // name, error (empty: ok)
  double seconds = 0;
  std::string junit, summary_md; // the option values (empty: not asked)
};
// expectations.json and index.html in the folder, JUnit and the summary if
// asked; prints the PASS/FAIL table. Returns kExitOk or kExitExpectationFailed.
int write_ci_outputs(const CiOutputs &outputs);

int simulate_command(const std::vector<std::string> &args);
int run_command(const std::vector<std::string> &args);
int experiment_command(const std::vector<std::string> &args);
int sweep_command(const std::vector<std::string> &args);
int predictors_command(const std::vector<std::string> &args);
int compare_command(const std::vector<std::string> &args);
int tune_command(const std::vector<std::string> &args);

} // namespace chaostrack::cli
