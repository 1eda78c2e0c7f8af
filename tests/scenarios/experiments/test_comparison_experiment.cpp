// Experiments 2 and 3 (Tables 3 and 4): loading, averaging over seeded runs,
// the reports, and the file's bad input.
#include "chaostrack/scenarios/experiments/comparison_experiment.hpp"
#include "chaostrack/scenarios/run/runner.hpp"

#include "chaostrack/predictor/seeds.hpp"

#include "test_paths.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

using namespace chaostrack::scenarios;
namespace fs = std::filesystem;

namespace {

fs::path shipped() { return chaostrack::test::shipped_scenarios() / "experiments"; }

TEST(ComparisonExperiment, ShippedTablesLoadWithThePapersValues) {
  const auto t3 = load_comparison_experiment(shipped() / "paper-table3.yaml");
  EXPECT_EQ(t3.runs, 50);
  ASSERT_EQ(t3.scenario.predictors.size(), 6u);
  EXPECT_EQ(t3.scenario.predictors[1].parameters.text("identifier", ""), "ipso");
  EXPECT_EQ(*t3.paper.at("ours").axes.at("x").rmse, 0.1618);
  EXPECT_EQ(*t3.paper.at("bas").fraction_above, 0.384);
  const auto t4 = load_comparison_experiment(shipped() / "paper-table4.yaml");
  EXPECT_EQ(t4.scenario.name, "paper-uav");
  EXPECT_EQ(*t4.paper.at("krls").axes.at("z").mse, 0.7959);
  EXPECT_EQ(*t4.paper.at("svr").max_3d, 8.93);
  EXPECT_EQ(*t4.paper.at("lstm").step_ms, 43.44);
}

// A short experiment, against the same runs made one by one here.
ComparisonExperiment short_experiment() {
  auto e = load_comparison_experiment(shipped() / "paper-table4.yaml");
  e.runs = 3;
  e.seed = 10;
  e.scenario.sampling.samples = 70;
  chaostrack::predictor::Parameters lstm;
  lstm.set("tau", std::vector<double>{5, 6, 6});
  lstm.set("m", 2.0);
  lstm.set("initial_epochs", 30.0);
  lstm.set("epochs", 5.0);
  e.scenario.predictors = {{"lstm", "", lstm}, {"cv-kalman", "", {}}};
  return e;
}

TEST(ComparisonExperiment, AveragesOverRunsSeededOneByOne) {
  const auto e = short_experiment();
  const auto report = run_comparison_experiment(e, 1);
  ASSERT_EQ(report.rows.size(), 2u);
  std::vector<double> rmse_x, rmse_3d, lstm_h25, cv_nees_h5;
  std::vector<std::vector<double>> differential; // lstm's squared 3-D error minus cv's, per run
  for (int r = 0; r < 3; ++r) {
    Scenario s = e.scenario;
    // Run r's seed of predictor 0: derived from the experiment's seed and its
    // name (Seeds tests the derivation).
    s.predictors[0].parameters.set("seed",
                                   static_cast<double>(chaostrack::predictor::predictor_seed(
                                       e.seed, s.predictors[0].display_name(), r)));
    const auto run = run_scenario(s);
    rmse_x.push_back(run.predictors[0].next().against_truth.axes[0].rmse);
    rmse_3d.push_back(run.predictors[0].next().against_truth.rmse_3d);
    lstm_h25.push_back(run.predictors[0].horizons.at(2).against_truth.rmse_3d);
    cv_nees_h5.push_back(run.predictors[1].horizons.at(1).consistency->nees);
    std::vector<double> d;
    const auto &a = run.predictors[0].next(), &b = run.predictors[1].next();
    for (Eigen::Index k = s.metrics.options.warmup; k < run.series.truth.rows(); ++k)
      if (run.series.truth_valid[k] && a.predicted[k] && b.predicted[k])
        d.push_back((a.prediction.row(k) - run.series.truth.row(k)).squaredNorm() -
                    (b.prediction.row(k) - run.series.truth.row(k)).squaredNorm());
    differential.push_back(d);
  }
  const double mean = (rmse_x[0] + rmse_x[1] + rmse_x[2]) / 3;
  double ss = 0;
  for (double v : rmse_x)
    ss += (v - mean) * (v - mean);
  const auto &lstm = report.rows[0];
  EXPECT_EQ(lstm.name, "lstm");
  EXPECT_NEAR(lstm.rmse[0].mean, mean, 1e-14);
  EXPECT_NEAR(lstm.rmse[0].sd, std::sqrt(ss / 2), 1e-14);
  EXPECT_EQ(lstm.rmse_3d.max, *std::max_element(rmse_3d.begin(), rmse_3d.end()));
  EXPECT_GT(lstm.rmse[0].sd, 0.0); // the seeds made different runs
  const auto &cv = report.rows[1]; // deterministic: no spread
  EXPECT_EQ(cv.rmse_3d.sd, 0.0);
  EXPECT_FALSE(cv.paper.has_value());
  // The shipped scenario's horizons (1, 5, 25), each averaged over the same runs.
  ASSERT_EQ(lstm.horizons.size(), 3u);
  EXPECT_EQ(lstm.horizons[2].horizon, 25);
  EXPECT_NEAR(lstm.horizons[2].rmse_3d.mean, (lstm_h25[0] + lstm_h25[1] + lstm_h25[2]) / 3, 1e-12);
  EXPECT_FALSE(lstm.horizons[2].nees.has_value());
  ASSERT_TRUE(cv.horizons[1].nees.has_value());
  EXPECT_EQ(cv.horizons[1].nees->mean, cv_nees_h5[0]); // deterministic: every run the same
  EXPECT_EQ(cv.horizons[1].nees->sd, 0.0);
  // Diebold-Mariano of the worse at h = 1 against the better by hand: the
  // Newey-West variance with Bartlett weights, lags within a run only.
  const bool lstm_best = lstm.rmse_3d.mean < cv.rmse_3d.mean;
  const auto &better = lstm_best ? lstm : cv, &worse = lstm_best ? cv : lstm;
  EXPECT_EQ(worse.horizons[0].best, better.name);
  EXPECT_FALSE(better.horizons[0].vs_best.has_value());
  ASSERT_TRUE(worse.horizons[0].vs_best.has_value());
  double sum = 0, T = 0;
  std::size_t longest = 0;
  for (auto &d : differential) {
    for (double &v : d)
      sum += (v = lstm_best ? -v : v), ++T; // worse minus better
    longest = std::max(longest, d.size());
  }
  const double mean_d = sum / T;
  const int L = static_cast<int>(std::max(0.0, std::floor(4 * std::pow(longest / 100.0, 2.0 / 9))));
  double V = 0;
  for (int k = 0; k <= L; ++k) {
    double g = 0;
    for (const auto &d : differential)
      for (std::size_t t = k; t < d.size(); ++t)
        g += (d[t] - mean_d) * (d[t - k] - mean_d);
    V += (k == 0 ? 1.0 : 2.0 * (1.0 - k / (L + 1.0))) * g / T;
  }
  EXPECT_EQ(worse.horizons[0].vs_best->lags, L);
  EXPECT_NEAR(worse.horizons[0].vs_best->uncorrected, mean_d / std::sqrt(V / T), 1e-9);
  EXPECT_NEAR(worse.horizons[0].vs_best->statistic,
              mean_d / std::sqrt(V / T) * std::sqrt((T + 1 - 2) / T), 1e-9); // HLN at h = 1
  EXPECT_GT(worse.horizons[0].vs_best->statistic, 0); // its errors are the larger
  // Across the runs: 3 seeds, too few for a verdict; the ratio is pooled.
  ASSERT_TRUE(worse.horizons[0].across_runs.has_value());
  EXPECT_EQ(worse.horizons[0].across_runs->seeds, 3u);
  EXPECT_EQ(worse.horizons[0].verdict, "too few seeds to tell (3 < 5)");
  const std::string md = comparison_markdown(report);
  EXPECT_NE(md.find("| 3-D RMSE, h = 25 (sd) | scored | against " + lstm.horizons[2].best +
                    " | NEES, coverage |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| best |"), std::string::npos);
}

TEST(ComparisonExperiment, ResultsDoNotDependOnTheJobs) {
  const auto e = short_experiment();
  const auto one = run_comparison_experiment(e, 1), two = run_comparison_experiment(e, 2);
  for (std::size_t p = 0; p < one.rows.size(); ++p)
    for (std::size_t a = 0; a < 3; ++a) {
      EXPECT_EQ(one.rows[p].mse[a].mean, two.rows[p].mse[a].mean);
      // R2 is undefined (NaN, shown as "-") on an axis whose truth is constant.
      const double r1 = one.rows[p].r2[a].mean, r2 = two.rows[p].r2[a].mean;
      EXPECT_TRUE(r1 == r2 || (std::isnan(r1) && std::isnan(r2))) << r1 << " " << r2;
    }
}

TEST(ComparisonExperiment, WritesCsvAndMarkdownBesideThePaper) {
  auto e = short_experiment();
  e.scenario.predictors[0].label = "ours"; // the label the paper's values are under
  e.scenario.predictors[0].type = "otp-ssct-wls";
  e.scenario.predictors[0].parameters = {};
  e.scenario.predictors[0].parameters.set("tau", std::vector<double>{5, 6, 6});
  e.scenario.predictors[0].parameters.set("m", 2.0);
  e.runs = 1;
  const auto report = run_comparison_experiment(e);
  ASSERT_TRUE(report.rows[0].paper.has_value());
  const fs::path dir = fs::temp_directory_path() / "chaostrack_comparison_test";
  fs::remove_all(dir);
  write_comparison_report(report, dir);
  std::ifstream table(dir / "table.csv"), summary(dir / "summary.csv");
  std::string header, first;
  std::getline(table, header);
  std::getline(table, first);
  EXPECT_EQ(header, "predictor,type,axis,runs,mse,mse_sd,rmse,rmse_sd,mae,mape,r2,paper_mse,"
                    "paper_rmse,paper_mape,paper_r2");
  EXPECT_EQ(first.substr(0, 21), "ours,otp-ssct-wls,x,1");
  EXPECT_EQ(first.substr(first.size() - 28), ",0.3521,0.5934,0.0059,0.9998");
  std::getline(summary, header);
  EXPECT_EQ(header.substr(0, 33), "predictor,type,runs,rmse_3d,rmse_");
  const std::string md = comparison_markdown(report);
  EXPECT_NE(md.find("| x | ours | "), std::string::npos);
  EXPECT_NE(md.find("| 0.5934 |"), std::string::npos);
  fs::remove_all(dir);
}

// With vary: all each run draws its own truth and noise: the deterministic
// filters then differ run to run, and the Monte Carlo test across the runs
// finds the matched filter inside its band, the overconfident one outside.
TEST(ComparisonExperiment, RunsThatVaryTheDataGiveTheMonteCarloConsistencyTest) {
  auto e = load_comparison_experiment(shipped() / "consistency-cv.yaml");
  EXPECT_EQ(e.vary, "all");
  e.runs = 30;
  const auto report = run_comparison_experiment(e);
  ASSERT_EQ(report.rows.size(), 2u);
  const auto &matched = report.rows[0], &small = report.rows[1];
  EXPECT_GT(matched.rmse_3d.sd, 0.0);
  ASSERT_EQ(matched.horizons.size(), 3u);
  const auto [lo, hi] = chaostrack::metrics::nees_interval(30, 3);
  for (std::size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE("horizon " + std::to_string(matched.horizons[i].horizon));
    const auto &a = matched.horizons[i].anees, &b = small.horizons[i].anees;
    ASSERT_TRUE(a && b);
    EXPECT_EQ(a->lower, lo);
    EXPECT_EQ(a->upper, hi);
    EXPECT_GT(a->steps, 800u);
    EXPECT_GT(a->inside, 0.85);
    EXPECT_LT(b->inside, 0.05);
    EXPECT_GT(*matched.horizons[i].nees_inside_runs, 0.8);
    EXPECT_EQ(*small.horizons[i].nees_inside_runs, 0.0);
    EXPECT_EQ(small.horizons[i].verdict, "worse");
  }
}

std::string error_of(const std::string &text) {
  const fs::path dir = fs::temp_directory_path() / "chaostrack_comparison_bad";
  fs::create_directories(dir);
  fs::copy_file(chaostrack::test::shipped_scenarios() / "paper-uav.yaml", dir / "uav.yaml",
                fs::copy_options::overwrite_existing);
  std::ofstream(dir / "e.yaml") << text;
  try {
    load_comparison_experiment(dir / "e.yaml");
  } catch (const ScenarioError &e) {
    const std::string what = e.what();
    return what.substr(what.find(".yaml") + 5);
  }
  return "";
}

TEST(ComparisonExperiment, BadFilesNameTheProblem) {
  const std::string head = "experiment: comparison\nscenario: uav.yaml\n";
  EXPECT_EQ(error_of(head + "paper:\n  kmls: {max_3d: 1}\n"),
            ":4:3: paper values for 'kmls', which is not a predictor here (did you mean 'krls'?)");
  EXPECT_EQ(error_of(head + "paper:\n  otp-ssct: {w: {mse: 1}}\n").substr(0, 26),
            ":4:14: unknown key 'w' in ");
  EXPECT_EQ(error_of(head + "runs: 0\n"), ":3:7: runs = 0 is out of range [1, 100000]");
  EXPECT_EQ(error_of(head + "predictors:\n  - {type: cv-kalman}\n  - {type: cv-kalman}\n"),
            ":5:5: two predictors are called 'cv-kalman': give them labels");
  EXPECT_EQ(error_of(head + "predictors:\n  - {type: krls, kernel_width: -1}\n"),
            ":4:18: parameter 'kernel_width' must be >= 0, got -1");
  EXPECT_EQ(error_of("experiment: comparison\nscenario: nowhere.yaml\n").substr(0, 17),
            ":2:11: in the sce");
  EXPECT_EQ(error_of(head + "vary: noise\n").substr(0, 35), ":3:7: vary 'noise' is not one of al");
  EXPECT_EQ(error_of("experiment: identification\n"),
            ":1:1: this file is not a comparison experiment (experiment: comparison)");
}

} // namespace

TEST(ComparisonExperiment, RunsCsvRecomputesTheSeedLevelTest) {
  // runs.csv holds each run's figures: from its RMSE column alone the
  // seed-level test of lstm against cv-kalman is recomputed exactly.
  auto e = short_experiment();
  e.runs = 5;
  const auto report = run_comparison_experiment(e, 1);
  const fs::path dir = fs::temp_directory_path() / "chaostrack_comparison_runs";
  fs::remove_all(dir);
  write_comparison_report(report, dir);
  std::ifstream in(dir / "runs.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "run,seed,predictor,predictor_seed,horizon,scored,common,any,rmse_3d,max_3d,"
                  "own_rmse_3d,coverage_95");
  std::map<std::string, std::vector<double>> rmse; // at horizon 1, in run order
  int rows = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');)
      f.push_back(x);
    ASSERT_GE(f.size(), 11u) << line;
    ++rows;
    if (f[4] == "1")
      rmse[f[2]].push_back(std::stod(f[8]));
  }
  EXPECT_EQ(rows, 5 * 2 * 3); // runs x predictors x horizons
  // The row tested against the best at horizon 1 (the best has no test).
  const std::size_t tested = report.rows[0].horizons[0].across_runs ? 0 : 1;
  const auto &h = report.rows[tested].horizons[0];
  ASSERT_TRUE(h.across_runs.has_value());
  ASSERT_EQ(rmse[report.rows[tested].name].size(), 5u);
  const auto again = chaostrack::metrics::seed_test(rmse[report.rows[tested].name], rmse[h.best]);
  EXPECT_NEAR(again->t_p_value, h.across_runs->t_p_value, 1e-12);
  EXPECT_NEAR(again->rmse_ratio, h.across_runs->rmse_ratio, 1e-12);
  fs::remove_all(dir);
}

TEST(ComparisonExperiment, AOneAxisTableSaysWhichAxisItsRmseIsOf) {
  // The paper's Lorenz x case: one axis, so no "3-D" anywhere in its table.
  ComparisonExperiment e;
  e.name = "lorenz-x";
  e.scenario = load_scenario(chaostrack::test::shipped_scenarios() / "paper-lorenz-x.yaml");
  e.scenario.sampling.samples = 260; // past its warm-up of 200
  e.scenario.predictors = {{"persistence", "", {}}, {"cv-kalman", "", {}}};
  e.runs = 2;
  const std::string md = comparison_markdown(run_comparison_experiment(e, 1));
  EXPECT_NE(md.find("| RMSE of x (sd over runs) |"), std::string::npos) << md;
  EXPECT_NE(md.find("largest error of x"), std::string::npos) << md;
  EXPECT_EQ(md.find("3-D"), std::string::npos) << md;
}
