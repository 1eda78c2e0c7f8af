#pragma once
// A Markdown summary of runs for a CI job's page ($GITHUB_STEP_SUMMARY):
// per scenario the metrics table, then every failed expectation and failed
// run, with links to the videos and reports relative to the summary file.
#include "chaostrack/report/results_folder.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace chaostrack::report {

struct FailedRun {
  std::string scenario, message;
};

std::string summary_markdown(const std::vector<RunRecord> &runs,
                             const std::vector<FailedRun> &failed,
                             const std::filesystem::path &summary_file);

// An experiment's or a sweep's summary: its title and description, how many
// expectation outcomes (expectations_json) were checked and failed, each
// failure, then its table.
std::string folder_summary_markdown(const std::string &title, const std::string &description,
                                    const nlohmann::json &outcomes,
                                    const std::string &table_markdown);

// A metric cell: 4 significant digits, "-" for none.
std::string cell(const std::optional<double> &v);

} // namespace chaostrack::report
