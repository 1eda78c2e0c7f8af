#pragma once
// A Markdown summary of runs for a CI job's page ($GITHUB_STEP_SUMMARY):
// per scenario the metrics table, then every failed expectation and failed
// run, with links to the videos and reports relative to the summary file.
#include "chaostrack/report/results_folder.hpp"

#include <string>
#include <vector>

namespace chaostrack::report {

struct FailedRun {
  std::string scenario, message;
};

std::string summary_markdown(const std::vector<RunRecord> &runs,
                             const std::vector<FailedRun> &failed,
                             const std::filesystem::path &summary_file);

// A metric cell: 4 significant digits, "-" for none.
std::string cell(const std::optional<double> &v);

} // namespace chaostrack::report
