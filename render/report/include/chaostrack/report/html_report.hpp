#pragma once
// Self-contained HTML pages: inline CSS, no network, a few lines of plain JS
// (sortable tables, the video's duration once its metadata loads). Written
// last, after the plots and the video, and linking only files that exist.
#include "chaostrack/report/results_folder.hpp"
#include "chaostrack/report/summary_markdown.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace chaostrack::report {

// run.directory/report.html: the description, the expectations, the metrics
// table, the video and the plots.
void write_run_report(const RunRecord &run);
// root/index.html: every run (linking its report.html) and every failed run.
void write_suite_index(const std::filesystem::path &root, const std::vector<RunRecord> &runs,
                       const std::vector<FailedRun> &failed, const std::string &title);

// index.html of an experiment or a sweep folder: its CSV tables, expectation
// outcomes (expectations_json), its video.mp4 if there is one and every PNG
// in the folder; and the outcomes as expectations.json beside it. A
// tracker's run has the same page as its report.html (page), its outcomes
// in its metrics.json.
struct FolderPage {
  std::string title, description;
  std::vector<std::string> tables; // CSV file names in the folder
  nlohmann::json expectations = nlohmann::json::array();
  std::string page = "index.html";
};
void write_folder_index(const std::filesystem::path &folder, const FolderPage &page);

std::string html_escape(const std::string &text);

} // namespace chaostrack::report
