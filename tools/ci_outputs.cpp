// The CI outputs of `experiment` and `sweep`: expectations.json, index.html,
// --junit and --summary-md, and the exit code of the expectations.
#include "cli_common.hpp"

#include "chaostrack/report/html_report.hpp"
#include "chaostrack/report/junit.hpp"
#include "chaostrack/scenarios/run/run_outputs.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <iostream>

namespace chaostrack::cli {

int write_ci_outputs(const CiOutputs &o) {
  const auto outcomes = scenarios::expectations_json(o.outcomes);
  report::write_folder_index(o.folder, {o.title, o.description, o.tables, outcomes});
  if (!o.junit.empty()) {
    report::TestSuite suite;
    suite.name = o.title;
    suite.seconds = o.seconds;
    for (const auto &[name, error] : o.runs) {
      report::TestCase c;
      c.classname = o.title;
      c.name = "run " + name;
      if (!error.empty())
        c.error = error, c.detail = error;
      suite.cases.push_back(c);
    }
    report::add_expectation_cases(suite, outcomes);
    report::write_junit(o.junit, {suite});
  }
  if (!o.summary_md.empty()) {
    std::string md = fmt::format("## {}\n\n", o.title);
    if (!o.description.empty())
      md += o.description + "\n\n";
    std::string failures;
    for (const auto &e : o.outcomes)
      if (!e.passed)
        failures +=
            fmt::format("- **{}** {} {}: {}\n", e.scenario, e.predictor, e.subject, e.message);
    md += fmt::format("Expectations: {} checked, {} failed.\n\n", o.outcomes.size(),
                      std::count_if(o.outcomes.begin(), o.outcomes.end(),
                                    [](const auto &e) { return !e.passed; }));
    if (!failures.empty())
      md += "### Failures\n\n" + failures + "\n";
    md += o.table_markdown + "\n";
    report::write_text_file(o.summary_md, md);
  }
  if (!o.outcomes.empty())
    std::cout << '\n' << scenarios::expectations_table(o.outcomes);
  return scenarios::all_passed(o.outcomes) ? kExitOk : kExitExpectationFailed;
}

} // namespace chaostrack::cli
