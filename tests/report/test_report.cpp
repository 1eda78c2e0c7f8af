// The report room: JUnit XML, regression compare and results folders, on
// hand-made metrics.json documents.
#include "chaostrack/report/compare.hpp"
#include "chaostrack/report/html_report.hpp"
#include "chaostrack/report/junit.hpp"
#include "chaostrack/report/results_folder.hpp"
#include "chaostrack/report/summary_markdown.hpp"
#include "chaostrack/report/sweep_compare.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include <filesystem>
#include <fstream>
#include <map>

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
  // b and lost regressed; gone, missing from the new results, counts too.
  EXPECT_EQ(r.missing(), 1);
  EXPECT_EQ(r.regressions(), 3);
  EXPECT_EQ(r.comparisons(), 4); // a, b, c, lost
  o.allow_missing = true;
  EXPECT_EQ(compare_results({now}, {base}, o).regressions(), 2);
  o.allow_missing = false;
  // An absolute floor forgives b's 0.051 m.
  o.absolute = 0.01;
  EXPECT_EQ(row(compare_results({now}, {base}, o), "b").status, ChangeStatus::same);
  const auto text = compare_text(r, CompareOptions{});
  EXPECT_NE(text.find("3 regression(s) beyond 5 % (and 0 absolute) in 4 comparisons; 1 missing "
                      "from the new results (a regression; --allow-missing accepts it)"),
            std::string::npos)
      << text;
  EXPECT_NE(compare_csv(r).find("s,b,\"rmse_3d\",1,1.051,"), std::string::npos) << compare_csv(r);
}

TEST(Report, CompareListsScenariosOnOneSideOnly) {
  const auto r = compare_results({record(metrics("new-only", {{"a", 1.0}}))},
                                 {record(metrics("base-only", {{"a", 1.0}}))}, {});
  EXPECT_TRUE(r.rows.empty());
  EXPECT_EQ(r.only_new_scenarios, std::vector<std::string>{"new-only"});
  EXPECT_EQ(r.only_base_scenarios, std::vector<std::string>{"base-only"});
  EXPECT_EQ(r.comparisons(), 0); // the CLI's exit 2: nothing in common
  EXPECT_EQ(r.regressions(), 1); // the base's scenario is missing
  CompareOptions allowed;
  allowed.allow_missing = true;
  EXPECT_EQ(compare_results({record(metrics("new-only", {{"a", 1.0}}))},
                            {record(metrics("base-only", {{"a", 1.0}}))}, allowed)
                .regressions(),
            0);
}

// By default every horizon's rmse_3d is compared, and NEES and coverage where
// stated: a +9.8 % at horizon 5 fails, and consistency is judged by how far
// it is from its ideal (NEES 3 for a 3-D error, coverage 0.95).
TEST(Report, CompareByDefaultEveryHorizonAndConsistencyAgainstTheirIdeal) {
  const auto run = [](double rmse5, double nees, double coverage) {
    json m = metrics("s", {{"kf", 1.0}, {"plain", 2.0}});
    json &kf = m["predictors"][0];
    kf["axes"] = {{"x", json::object()}, {"y", json::object()}, {"z", json::object()}};
    kf["horizons"][0]["consistency"] = {{"scored", 80}, {"nees", 3.0}, {"coverage_95", 0.95}};
    kf["horizons"].push_back(
        {{"horizon", 5},
         {"against_truth", {{"scored", 80}, {"rmse_3d", rmse5}}},
         {"consistency", {{"scored", 80}, {"nees", nees}, {"coverage_95", coverage}}}});
    return record(m);
  };
  const auto find = [](const CompareReport &r, const std::string &metric) {
    for (const auto &x : r.rows)
      if (x.predictor == "kf" && x.metric == metric)
        return x.status;
    throw std::runtime_error("no row " + metric);
  };
  const auto base = run(10.0, 4.0, 0.90);
  const auto r = compare_results({run(10.98, 4.0, 0.90)}, {base}, {});
  EXPECT_EQ(find(r, "rmse_3d"), ChangeStatus::same);
  EXPECT_EQ(find(r, "rmse_3d@h5"), ChangeStatus::regressed); // +9.8 %
  EXPECT_EQ(find(r, "nees@h5"), ChangeStatus::same);
  for (const auto &x : r.rows) // no consistency rows for a predictor without them
    EXPECT_FALSE(x.predictor == "plain" && x.metric.rfind("nees", 0) == 0) << x.metric;
  // NEES 4 -> 2.5: |ln(2.5/3)| = 0.18 < |ln(4/3)| = 0.29, closer to 3: improved
  // beyond ln(1.05) = 0.049; NEES 4 -> 4.3: 0.36 - 0.29 = 0.07 > 0.049: regressed.
  EXPECT_EQ(find(compare_results({run(10, 2.5, 0.9)}, {base}, {}), "nees@h5"),
            ChangeStatus::improved);
  EXPECT_EQ(find(compare_results({run(10, 4.3, 0.9)}, {base}, {}), "nees@h5"),
            ChangeStatus::regressed);
  // Coverage 0.90 -> 0.99 is 0.04 from 0.95 against 0.05: within 0.02, same;
  // 0.90 -> 0.87 moves 0.03 further away: regressed.
  EXPECT_EQ(find(compare_results({run(10, 4, 0.99)}, {base}, {}), "coverage_95@h5"),
            ChangeStatus::same);
  EXPECT_EQ(find(compare_results({run(10, 4, 0.87)}, {base}, {}), "coverage_95@h5"),
            ChangeStatus::regressed);
}

// Each tolerance at its exact boundary: a change of exactly the tolerance is
// no regression (inclusive), the next double past it is; for RMSE at 5 % plus
// an absolute floor, for NEES its distance ln(1.05) from 3, for coverage 0.02.
TEST(Report, CompareToleranceBoundariesAreExact) {
  const auto status = [](const json &base_m, const json &now_m, const std::string &metric,
                         CompareOptions o) {
    const auto r = compare_results({record(now_m)}, {record(base_m)}, o);
    for (const auto &x : r.rows)
      if (x.predictor == "a" && x.metric == metric)
        return x.status;
    throw std::runtime_error("no row " + metric);
  };
  CompareOptions o;
  o.absolute = 0.01;
  const double b = 2.0, edge = b + o.tolerance * std::abs(b) + o.absolute;
  const double low = b - o.tolerance * std::abs(b) - o.absolute;
  const auto base = metrics("s", {{"a", b}});
  EXPECT_EQ(status(base, metrics("s", {{"a", edge}}), "rmse_3d", o), ChangeStatus::same);
  EXPECT_EQ(status(base, metrics("s", {{"a", std::nextafter(edge, 9.0)}}), "rmse_3d", o),
            ChangeStatus::regressed);
  EXPECT_EQ(status(base, metrics("s", {{"a", low}}), "rmse_3d", o), ChangeStatus::same);
  EXPECT_EQ(status(base, metrics("s", {{"a", std::nextafter(low, 0.0)}}), "rmse_3d", o),
            ChangeStatus::improved);
  // max_error_3d, asked for by name, follows the same rule (metrics() writes
  // it equal to rmse_3d).
  o.metrics = {"max_error_3d"};
  EXPECT_EQ(status(base, metrics("s", {{"a", std::nextafter(edge, 9.0)}}), "max_error_3d", o),
            ChangeStatus::regressed);
  EXPECT_EQ(status(base, metrics("s", {{"a", edge}}), "max_error_3d", o), ChangeStatus::same);

  const auto with = [](double nees, double coverage) {
    json m = metrics("s", {{"a", 1.0}});
    m["predictors"][0]["axes"] = {
        {"x", json::object()}, {"y", json::object()}, {"z", json::object()}};
    m["predictors"][0]["horizons"][0]["consistency"] = {
        {"scored", 80}, {"nees", nees}, {"coverage_95", coverage}};
    return m;
  };
  const CompareOptions plain;
  // NEES from 3 (the ideal): allowed ln(1.05) away, either side; 1e-9 past it regresses.
  const double up = 3 * std::exp(std::log1p(plain.tolerance)), down = 3 / 1.05;
  EXPECT_EQ(status(with(3, 0.95), with(up * (1 - 1e-9), 0.95), "nees", plain), ChangeStatus::same);
  EXPECT_EQ(status(with(3, 0.95), with(up * (1 + 1e-9), 0.95), "nees", plain),
            ChangeStatus::regressed);
  EXPECT_EQ(status(with(3, 0.95), with(down * (1 + 1e-9), 0.95), "nees", plain),
            ChangeStatus::same);
  EXPECT_EQ(status(with(3, 0.95), with(down * (1 - 1e-9), 0.95), "nees", plain),
            ChangeStatus::regressed);
  // Coverage from 0.95: 0.02 away either side.
  EXPECT_EQ(status(with(3, 0.95), with(3, 0.93 + 1e-9), "coverage_95", plain), ChangeStatus::same);
  EXPECT_EQ(status(with(3, 0.95), with(3, 0.93 - 1e-9), "coverage_95", plain),
            ChangeStatus::regressed);
  EXPECT_EQ(status(with(3, 0.95), with(3, 0.97 - 1e-9), "coverage_95", plain), ChangeStatus::same);
  EXPECT_EQ(status(with(3, 0.95), with(3, 0.97 + 1e-9), "coverage_95", plain),
            ChangeStatus::regressed);
}

TEST(Report, CompareMetricNamesAreChecked) {
  for (const char *ok :
       {"rmse_3d", "rmse_3d@h5", "max_error_3d", "rmse[z]", "mae[x]@h2", "step_time_median_us"})
    EXPECT_TRUE(is_compare_metric(ok)) << ok;
  for (const char *ok : {"nees", "nees@h5", "coverage_95@h25"})
    EXPECT_TRUE(is_compare_metric(ok)) << ok;
  for (const char *bad : {"rmse", "rmse_3d[x]", "step_time_median_us@h2", "rmse_3d@h0", "nees[x]"})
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

// An experiment's or a sweep's suite and summary, from the outcomes as
// expectations_json writes them: a case per run, then per outcome; the
// summary counts the failed outcome and lists it.
TEST(Report, FolderSuiteAndSummaryCountRunsAndFailedExpectations) {
  const auto outcomes = json::array({{{"scenario", "s"},
                                      {"predictor", "a"},
                                      {"metric", "rmse_3d"},
                                      {"passed", true},
                                      {"message", "ok"}},
                                     {{"scenario", "s"},
                                      {"predictor", "b"},
                                      {"metric", "nees @h5"},
                                      {"passed", false},
                                      {"message", "4 > max 3"}}});
  const auto suite =
      folder_suite("sweep", 2.5, {{"s a", ""}, {"s b", "1 of 4 cases failed"}}, outcomes);
  EXPECT_EQ(suite.name, "sweep");
  EXPECT_EQ(suite.seconds, 2.5);
  ASSERT_EQ(suite.cases.size(), 4u);
  EXPECT_EQ(suite.cases[0].name, "run s a");
  EXPECT_EQ(suite.cases[0].classname, "sweep");
  EXPECT_FALSE(suite.cases[0].error);
  EXPECT_EQ(*suite.cases[1].error, "1 of 4 cases failed");
  EXPECT_FALSE(suite.cases[2].failure);
  EXPECT_EQ(*suite.cases[3].failure, "4 > max 3");
  EXPECT_EQ(folder_summary_markdown("sweep", "what it is", outcomes, "| t |"),
            "## sweep\n\nwhat it is\n\nExpectations: 2 checked, 1 failed.\n\n"
            "### Failures\n\n- **s** b nees @h5: 4 > max 3\n\n| t |\n");
  EXPECT_EQ(folder_summary_markdown("e", "", json::array(), "| t |"),
            "## e\n\nExpectations: 0 checked, 0 failed.\n\n| t |\n");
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

// JUnit names are unique within a suite: two expectations on one subject
// (a min and a max, say) get " #2", as CI reports key cases by name.
TEST(Report, JunitNamesAreUniqueWithinASuite) {
  auto m = metrics("s", {{"a", 1.0}});
  const json one = {{"scenario", "s"},
                    {"predictor", "a"},
                    {"metric", "rmse_3d"},
                    {"passed", true},
                    {"message", "ok"}};
  m["expectations"] = json::array({one, one, one});
  const auto suite = run_suite(m, 1.0);
  ASSERT_EQ(suite.cases.size(), 4u);
  EXPECT_EQ(suite.cases[1].name, "expect a rmse_3d");
  EXPECT_EQ(suite.cases[2].name, "expect a rmse_3d #2");
  EXPECT_EQ(suite.cases[3].name, "expect a rmse_3d #3");
}

namespace {
// A sweep folder with one results file: predictor "p" at sigma 1, seeds
// 1..n, horizon 1 RMSE (1 + 0.01 seed) factor (1 + jitter (seed mod 3)) and
// horizon 5 twice that.
std::filesystem::path sweep_folder(const std::string &name, int seeds, double factor,
                                   double jitter = 0) {
  const auto dir = std::filesystem::temp_directory_path() / ("chaostrack_sweep_compare_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream out(dir / "results.jsonl");
  out << json{{"schema", "chaostrack.sweep/1"}, {"sweep", "s"}}.dump() << '\n';
  for (int seed = 1; seed <= seeds; ++seed) {
    const double rmse = (1 + 0.01 * seed) * factor * (1 + jitter * (seed % 3));
    out << json{{"scenario", "sc"},
                {"predictor", "p"},
                {"sigma", 1.0},
                {"seed", seed},
                {"status", "ok"},
                {"detection_probability", 0.9},
                {"horizons",
                 json::array({{{"horizon", 1}, {"scored", 10}, {"rmse_3d", rmse}},
                              {{"horizon", 5}, {"scored", 10}, {"rmse_3d", 2 * rmse}}})}}
               .dump()
        << '\n';
  }
  return dir;
}
} // namespace

// Two sweep folders: a predictor 10 % worse on every seed is a regression at
// every horizon with the paired test's support; within the tolerance it is
// not; with 3 common seeds there is no test and no verdict of "ok".
TEST(Report, SweepFoldersCompareWithTheSeedLevelTest) {
  const auto base = sweep_folder("base", 8, 1.0), worse = sweep_folder("worse", 8, 1.1, 0.001);
  ASSERT_TRUE(is_sweep_folder(base));
  EXPECT_FALSE(is_sweep_folder(std::filesystem::temp_directory_path() / "no-such-sweep"));
  CompareOptions o;
  o.tolerance = 0.05;
  const auto r = compare_sweeps(worse, base, o);
  ASSERT_EQ(r.rows.size(), 2u);
  EXPECT_EQ(r.rows[0].scenario, "sc Pd=0.9 sigma=1");
  EXPECT_EQ(r.rows[0].metric, "rmse_3d");
  EXPECT_EQ(r.rows[1].metric, "rmse_3d@h5");
  for (const auto &row : r.rows) {
    EXPECT_EQ(row.status, ChangeStatus::regressed) << row.metric;
    EXPECT_NEAR(*row.change, 0.1, 0.003);
  }
  EXPECT_EQ(r.regressions(), 2);
  o.tolerance = 0.2;
  EXPECT_EQ(compare_sweeps(worse, base, o).regressions(), 0);
  o.tolerance = 0.05;
  const auto few = compare_sweeps(sweep_folder("few", 3, 1.1, 0.001), base, o);
  EXPECT_EQ(few.rows[0].status, ChangeStatus::unmeasured);
  EXPECT_EQ(few.rows[0].note, "too few common seeds to tell (3 < 5)");
  o.metrics = {"nees"};
  EXPECT_THROW(compare_sweeps(worse, base, o), std::invalid_argument);
}

// compare judges what is reported: the interval score beside coverage by
// default (a region that grows is worse), and no NEES of a calibrated region
// (an older base reported one, 4e30; the new results rightly report none).
TEST(Report, CompareJudgesTheIntervalScoreAndNoNeesOfACalibratedRegion) {
  auto base = metrics("s", {{"p", 1.0}}), now = metrics("s", {{"p", 1.0}});
  base["predictors"][0]["horizons"][0]["consistency"] = {
      {"scored", 80},
      {"against", "the measurement (calibrated region)"},
      {"nees", 4.07e30},
      {"coverage_95", 0.95},
      {"interval_score", 10.0}};
  now["predictors"][0]["horizons"][0]["consistency"] = {
      {"scored", 80}, {"nees", nullptr}, {"coverage_95", 0.95}, {"interval_score", 12.0}};
  const auto r = compare_results({record(now)}, {record(base)}, CompareOptions{});
  std::map<std::string, const CompareRow *> by;
  for (const auto &x : r.rows)
    by[x.metric] = &x;
  EXPECT_FALSE(by.count("nees"));
  ASSERT_TRUE(by.count("interval_score"));
  EXPECT_EQ(by["interval_score"]->status, ChangeStatus::regressed);
  EXPECT_NEAR(*by["interval_score"]->change, 0.2, 1e-12);
  EXPECT_EQ(by["coverage_95"]->status, ChangeStatus::same);
  EXPECT_EQ(r.regressions(), 1);
}

// report.html shows each region's size and whole-space share beside its
// coverage, and its flags.
TEST(Report, TheRunPageShowsSharpnessBesideCoverage) {
  auto m = metrics("s", {{"p", 1.0}});
  m["predictors"][0]["consistency"] = {
      {"scored", 80},
      {"coverage_95", 0.95},
      {"sharpness_95", 12.5},
      {"whole_space_share", 0.25},
      {"flags", {"uninformative: the whole space in more than 1 % of its predictions"}}};
  const auto dir = std::filesystem::temp_directory_path() / "chaostrack_report_sharpness";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  write_run_report({"s", dir, m});
  std::ifstream in(dir / "report.html");
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(html.find("<th>95 % region, mean semi-axis (m)</th><th>whole space</th>"),
            std::string::npos);
  EXPECT_NE(html.find("title=\"uninformative: the whole space in more than 1 % of its "
                      "predictions\">!</span></td><td class=\"n\">12.5</td><td "
                      "class=\"n\">25.0 %</td>"),
            std::string::npos)
      << html.substr(html.find("<tbody>"), 800);
}
