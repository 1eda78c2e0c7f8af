#pragma once
// JUnit XML as GitHub (test-reporter, dorny), GitLab (artifacts:reports:junit)
// and Jenkins (junit step) read it: <testsuites> > <testsuite> per scenario
// > <testcase> per predictor run and per expectation; a failed expectation is
// a <failure> with the measured value and the bound, a failed run an <error>.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace chaostrack::report {

struct TestCase {
  std::string name, classname;
  double seconds = 0;
  std::optional<std::string> failure, error; // message; at most one of them
  std::string detail;                        // the element's text
};

struct TestSuite {
  std::string name;
  double seconds = 0;
  std::vector<TestCase> cases;
};

// A run's suite from its metrics.json: "run <predictor>" per predictor (its
// step times summed) and one case per expectation outcome.
TestSuite run_suite(const nlohmann::json &metrics, double seconds);
// A scenario whose run failed: an error case per predictor it was to run.
TestSuite failed_run_suite(const std::string &scenario, const std::vector<std::string> &predictors,
                           const std::string &message, double seconds);
// Cases of expectation outcomes (expectations_json) for a suite named `name`.
void add_expectation_cases(TestSuite &suite, const nlohmann::json &outcomes);
// An experiment's or a sweep's suite named `name`: "run <name>" per run
// (name, error; an empty error passed), then a case per expectation outcome.
TestSuite folder_suite(const std::string &name, double seconds,
                       const std::vector<std::pair<std::string, std::string>> &runs,
                       const nlohmann::json &outcomes);

// Characters XML 1.0 cannot hold are replaced by U+FFFD; &, <, >, " escaped.
std::string xml_escape(const std::string &text);
std::string junit_xml(const std::vector<TestSuite> &suites, const std::string &name = "chaostrack");
void write_junit(const std::filesystem::path &path, const std::vector<TestSuite> &suites,
                 const std::string &name = "chaostrack");

} // namespace chaostrack::report
