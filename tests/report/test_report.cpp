// The report room: JUnit XML, regression compare and results folders, on
// hand-made metrics.json documents.
#include "chaostrack/report/compare.hpp"
#include "chaostrack/report/html_report.hpp"
#include "chaostrack/report/junit.hpp"
#include "chaostrack/report/results_folder.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace chaostrack::report;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// A metrics.json of one scenario: each predictor with its 3-D RMSE (null:
// nothing scored) at horizon 1.
json metrics(const std::string &scenario,
             const std::vector<std::pair<std::string, std::optional<double>>> &predictors) {
  json m{{"schema", "chaostrack.metrics/2"},
         {"scenario", scenario},
         {"samples", 100},
         {"predictors", json::array()}};
  for (const auto &[name, rmse] : predictors) {
    const json value = rmse ? json(*rmse) : json(nullptr);
    json truth{{"scored", rmse ? 80 : 0}, {"rmse_3d", value}, {"max_error_3d", value}};
    m["predictors"].push_back(
        {{"name", name},
         {"type", name},
         {"rmse_3d", value},
         {"against_truth", truth},
         {"horizons", json::array({{{"horizon", 1}, {"against_truth", truth}}})},
         {"step_time_us", {{"median", 2.0}, {"mean", 2.5}}}});
  }
  return m;
}

RunRecord record(const json &m) { return {m["scenario"], ".", m}; }

const CompareRow &row(const CompareReport &r, const std::string &predictor) {
  for (const auto &x : r.rows)
    if (x.predictor == predictor)
      return x;
  throw std::runtime_error("no row " + predictor);
}

} // namespace

TEST(Report, CompareFlagsChangesBeyondTheTolerance) {
  const auto base = record(metrics(
      "s",
      {{"a", 1.0}, {"b", 1.0}, {"c", 2.0}, {"gone", 1.0}, {"lost", 1.0}, {"null", std::nullopt}}));
  const auto now = record(metrics("s", {{"a", 1.049},
                                        {"b", 1.051},
                                        {"c", 1.5},
                                        {"new", 3.0},
                                        {"lost", std::nullopt},
                                        {"null", std::nullopt}}));
  CompareOptions o; // 5 %
  const auto r = compare_results({now}, {base}, o);
  EXPECT_EQ(row(r, "a").status, ChangeStatus::same);
  EXPECT_NEAR(*row(r, "a").change, 0.049, 1e-12);
  EXPECT_EQ(row(r, "b").status, ChangeStatus::regressed);
  EXPECT_EQ(row(r, "c").status, ChangeStatus::improved);
  EXPECT_NEAR(*row(r, "c").change, -0.25, 1e-12);
  EXPECT_EQ(row(r, "gone").status, ChangeStatus::only_base);
  EXPECT_EQ(row(r, "new").status, ChangeStatus::only_new);
  EXPECT_EQ(row(r, "lost").status, ChangeStatus::regressed); // scored before, not now
  EXPECT_EQ(row(r, "null").status, ChangeStatus::unmeasured);
  EXPECT_EQ(r.regressions(), 2);
  // An absolute floor forgives b's 0.051 m.
  o.absolute = 0.01;
  EXPECT_EQ(row(compare_results({now}, {base}, o), "b").status, ChangeStatus::same);
  const auto text = compare_text(r, CompareOptions{});
  EXPECT_NE(text.find("2 regression(s) beyond 5 %"), std::string::npos) << text;
  EXPECT_NE(compare_csv(r).find("s,b,\"rmse_3d\",1,1.051,"), std::string::npos) << compare_csv(r);
}

TEST(Report, CompareListsScenariosOnOneSideOnly) {
  const auto r = compare_results({record(metrics("new-only", {{"a", 1.0}}))},
                                 {record(metrics("base-only", {{"a", 1.0}}))}, {});
  EXPECT_TRUE(r.rows.empty());
  EXPECT_EQ(r.only_new_scenarios, std::vector<std::string>{"new-only"});
  EXPECT_EQ(r.only_base_scenarios, std::vector<std::string>{"base-only"});
  EXPECT_EQ(r.regressions(), 0);
}

TEST(Report, CompareMetricNamesAreChecked) {
  for (const char *ok :
       {"rmse_3d", "rmse_3d@h5", "max_error_3d", "rmse[z]", "mae[x]@h2", "step_time_median_us"})
    EXPECT_TRUE(is_compare_metric(ok)) << ok;
  for (const char *bad : {"rmse", "rmse_3d[x]", "step_time_median_us@h2", "rmse_3d@h0", "nees"})
    EXPECT_FALSE(is_compare_metric(bad)) << bad;
  CompareOptions o;
  o.tolerance = -1;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

TEST(Report, ResultsFoldersAreRecognised) {
  const fs::path dir = fs::temp_directory_path() / "chaostrack-test-report";
  fs::remove_all(dir);
  fs::create_directories(dir / "suite" / "one");
  fs::create_directories(dir / "empty");
  std::ofstream(dir / "suite" / "one" / "metrics.json") << metrics("one", {{"a", 1.0}}).dump();
  EXPECT_EQ(read_results_folder(dir / "suite").size(), 1u);
  EXPECT_EQ(read_results_folder(dir / "suite" / "one")[0].scenario, "one");
  try {
    read_results_folder(dir / "empty");
    ADD_FAILURE() << "no error";
  } catch (const ResultsFolderError &e) {
    EXPECT_EQ(std::string(e.what()),
              (dir / "empty").string() +
                  ": not a results folder (no metrics.json in it or in its subfolders)");
  }
  std::ofstream(dir / "empty" / "metrics.json") << "{\"schema\": \"other\"}";
  EXPECT_THROW(read_results_folder(dir / "empty"), ResultsFolderError);
  fs::remove_all(dir);
}

TEST(Report, JunitCountsAndEscapes) {
  auto m = metrics("s<1>", {{"a", 1.0}, {"b&c", 2.0}});
  m["expectations"] = json::array({{{"scenario", "s<1>"},
                                    {"predictor", "a"},
                                    {"metric", "rmse_3d"},
                                    {"passed", true},
                                    {"message", "1 m within max 2 m"}},
                                   {{"scenario", "s<1>"},
                                    {"predictor", "b&c"},
                                    {"metric", "rmse_3d"},
                                    {"passed", false},
                                    {"message", "2 m > max 1.5 m"}}});
  const auto suite = run_suite(m, 1.5);
  ASSERT_EQ(suite.cases.size(), 4u);
  EXPECT_EQ(suite.cases[0].name, "run a");
  EXPECT_NEAR(suite.cases[0].seconds, 2.5e-6 * 100, 1e-15); // mean step x samples
  EXPECT_FALSE(suite.cases[2].failure);
  EXPECT_EQ(*suite.cases[3].failure, "2 m > max 1.5 m");
  const auto failed = failed_run_suite("t", {"x", "y"}, "boom", 0.25);
  const auto xml = junit_xml({suite, failed});
  EXPECT_NE(xml.find("<testsuites name=\"chaostrack\" tests=\"6\" failures=\"1\" errors=\"2\" "
                     "time=\"1.750\">"),
            std::string::npos)
      << xml;
  EXPECT_NE(xml.find("<testsuite name=\"s&lt;1&gt;\" id=\"0\" tests=\"4\" failures=\"1\""),
            std::string::npos);
  EXPECT_NE(xml.find("<failure message=\"2 m &gt; max 1.5 m\" type=\"expectation\">"),
            std::string::npos);
  EXPECT_NE(xml.find("<testcase name=\"run b&amp;c\""), std::string::npos);
  EXPECT_NE(xml.find("<error message=\"boom\" type=\"run\">boom</error>"), std::string::npos);
  EXPECT_EQ(xml_escape(std::string("a\x01"
                                   "b")),
            "a\xEF\xBF\xBD"
            "b");
}
