// The CI outputs of `experiment` and `sweep`: expectations.json, index.html,
// --junit and --summary-md, and the exit code of the expectations.
#include "cli_common.hpp"

#include "chaostrack/report/html_report.hpp"
#include "chaostrack/report/junit.hpp"
#include "chaostrack/report/summary_markdown.hpp"
#include "chaostrack/scenarios/expectations/expectations.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <iostream>

namespace chaostrack::cli {

int write_ci_outputs(const CiOutputs &o) {
  const auto outcomes = scenarios::expectations_json(o.outcomes);
  report::write_folder_index(o.folder, {o.title, o.description, o.tables, outcomes});
  if (!o.junit.empty())
    report::write_junit(o.junit, {report::folder_suite(o.title, o.seconds, o.runs, outcomes)});
  if (!o.summary_md.empty())
    report::write_text_file(o.summary_md, report::folder_summary_markdown(
                                              o.title, o.description, outcomes, o.table_markdown));
  if (!o.outcomes.empty())
    std::cout << '\n' << scenarios::expectations_table(o.outcomes);
  return scenarios::all_passed(o.outcomes) ? kExitOk : kExitExpectationFailed;
}

} // namespace chaostrack::cli
