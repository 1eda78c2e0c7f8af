// Noise sweeps: expansion, resume after a kill, shards, threads, failures,
// foreign files, the summary.
#include "chaostrack/scenarios/run/runner.hpp"
#include "chaostrack/scenarios/run/tracking_run.hpp"
#include "chaostrack/scenarios/sweeps/sweep.hpp"

#include "test_paths.hpp"
#include <fmt/format.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

using namespace chaostrack::scenarios;
namespace fs = std::filesystem;

namespace {

class SweepTest : public ::testing::Test {
protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("chaostrack_sweep_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "turn.yaml") << "name: turn\n"
                                         "source:\n"
                                         "  type: uav3dof\n"
                                         "  maneuvers:\n"
                                         "    - {maneuver: level, duration: 4}\n"
                                         "    - {maneuver: turn, duration: 8, bank: 30}\n"
                                         "sampling: {interval: 0.2}\n"
                                         "metrics: {warmup: 20, horizons: [5]}\n";
    // Loads, but its simulation fails: every case of it must be recorded failed.
    std::ofstream(dir_ / "broken.yaml") << "name: broken\n"
                                           "source:\n"
                                           "  type: uav3dof\n"
                                           "  maneuvers: [{maneuver: level, duration: 10}]\n"
                                           "  integrator: {method: rk4, step: 0.07}\n"
                                           "sampling: {interval: 0.2}\n";
  }
  void TearDown() override { fs::remove_all(dir_); }

  Sweep write_and_load(const std::string &scenarios = "[turn.yaml]") {
    std::ofstream(dir_ / "sweep.yaml")
        << "experiment: sweep\nname: test\nscenarios: " << scenarios
        << "\ngrid: {sigma: [0, 1], dropout: [0, 0.1]}\nseeds: [1, 2, 3]\npredictors:\n"
           "  - {type: cv-kalman, process_noise: 3, measurement_noise: sigma}\n"
           "  - {type: krls, tau: 3, m: 2}\n"
           "  - {type: persistence}\n";
    return load_sweep(dir_ / "sweep.yaml");
  }

  // The results without timing, keyed by case.
  static std::map<int, std::string> identity(const std::vector<CaseResult> &results) {
    std::map<int, std::string> m;
    for (const auto &r : results) {
      std::ostringstream s;
      s.precision(17);
      s << r.ok << ' ' << r.error << ' ' << r.rmse_3d << ' ' << r.max_3d << ' ' << r.fraction_above
        << ' ' << r.scored;
      for (double v : r.rmse)
        s << ' ' << v;
      for (const auto &h : r.horizons)
        s << " h" << h.horizon << ' ' << h.rmse_3d << ' ' << h.max_3d << ' ' << h.scored << ' '
          << h.nees.value_or(-1) << ' ' << h.coverage_95.value_or(-1);
      m[r.id] = s.str();
    }
    return m;
  }

  fs::path dir_;
};

TEST_F(SweepTest, ExpandsTheGridWithSeedsInnermost) {
  const Sweep s = write_and_load();
  ASSERT_EQ(s.cases.size(), 3u * 2 * 2 * 3); // predictors x dropout x sigma x seeds
  EXPECT_EQ(s.cases[0].seed, 1u);
  EXPECT_EQ(s.cases[1].seed, 2u);
  EXPECT_EQ(s.cases[3].sigma, 1.0);
  EXPECT_EQ(*s.cases[6].dropout, 0.1);
  EXPECT_EQ(s.cases[12].predictor, 1);
  EXPECT_EQ(s.predictors[0].follow_sigma, std::vector<std::string>{"measurement_noise"});
  EXPECT_EQ(s.fingerprint.size(), 16u);
  EXPECT_EQ(write_and_load().fingerprint, s.fingerprint);
  // The measurement noise follows sigma (floored), the seed is the case's.
  const Scenario sc = case_scenario(s, s.cases[3]);
  EXPECT_EQ(sc.predictors.at(0).parameters.number("measurement_noise", 0), 1.0);
  EXPECT_EQ(case_scenario(s, s.cases[0]).predictors.at(0).parameters.number("measurement_noise", 0),
            0.01);
  EXPECT_EQ(sc.sensor.sigma[2], 1.0);
}

TEST_F(SweepTest, ShippedSweepIsThePapersUavUnderFiveNoiseLevels) {
  const Sweep s =
      load_sweep(chaostrack::test::shipped_scenarios() / "sweeps" / "paper-uav-noise.yaml");
  EXPECT_EQ(s.cases.size(), 5u * 20 * 10);
  std::set<double> sigmas;
  for (const auto &c : s.cases)
    sigmas.insert(c.sigma);
  EXPECT_EQ(sigmas, (std::set<double>{0, 0.1, 0.3, 1, 3}));
}

// A case is `chaostrack run SCENARIO --seed SEED` with the case's noise.
TEST_F(SweepTest, ACaseIsTheScenarioRunWithItsSeed) {
  const Sweep s = write_and_load();
  const SweepCase &c = s.cases[10]; // cv-kalman, dropout 0.1, sigma 1, seed 2
  const CaseResult r = run_case(s, c);
  ASSERT_TRUE(r.ok) << r.error;
  RunOptions o;
  o.seed = c.seed;
  const auto run = run_scenario(case_scenario(s, c), o);
  EXPECT_EQ(r.rmse_3d, run.predictors[0].next().against_truth.rmse_3d);
  EXPECT_GT(r.rmse_3d, 0.0);
  // Every horizon the scenario scores, with the filter's NEES and coverage.
  ASSERT_EQ(r.horizons.size(), 2u);
  EXPECT_EQ(r.horizons[1].horizon, 5);
  const auto &h5 = run.predictors[0].horizons[1];
  EXPECT_EQ(r.horizons[1].rmse_3d, h5.against_truth.rmse_3d);
  EXPECT_EQ(r.horizons[1].scored, h5.against_truth.scored);
  ASSERT_TRUE(r.horizons[1].nees.has_value());
  EXPECT_EQ(*r.horizons[1].nees, h5.consistency->nees);
  EXPECT_EQ(*r.horizons[1].coverage_95, h5.regions.coverage_95());
  EXPECT_EQ(*r.horizons[1].sharpness_95, h5.regions.sharpness_95);
  // Through the results file and back, bit for bit.
  {
    SweepResults file(dir_ / "one.jsonl", s);
    file.append(r);
  }
  const auto back = read_sweep_results(dir_ / "one.jsonl", s);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(identity(back), identity({r}));
}

// Two summaries agree bit for bit: each point's median, verdict and ANEES
// series (NaN where no seed scored: equal too).
void expect_same_summary(const SweepSummary &fresh, const SweepSummary &back) {
  ASSERT_EQ(fresh.curves.size(), back.curves.size());
  int tested = 0;
  for (std::size_t c = 0; c < fresh.curves.size(); ++c)
    for (std::size_t p = 0; p < fresh.curves[c].points.size(); ++p) {
      const auto &a = fresh.curves[c].points[p], &b = back.curves[c].points[p];
      EXPECT_EQ(a.rmse_median, b.rmse_median);
      EXPECT_EQ(a.verdict, b.verdict);
      for (std::size_t h = 0; h < a.horizons.size(); ++h)
        if (a.horizons[h].anees) {
          ASSERT_TRUE(b.horizons[h].anees);
          const auto &x = a.horizons[h].anees->anees, &y = b.horizons[h].anees->anees;
          ASSERT_EQ(x.size(), y.size());
          for (std::size_t k = 0; k < x.size(); ++k)
            EXPECT_TRUE(x[k] == y[k] || (std::isnan(x[k]) && std::isnan(y[k]))) << k;
          ++tested;
        }
    }
  EXPECT_GT(tested, 0);
}

TEST_F(SweepTest, ResumesAfterAKillLosingAndDuplicatingNothing) {
  const Sweep s = write_and_load();
  std::vector<CaseResult> uninterrupted;
  {
    SweepResults all(dir_ / "all.jsonl", s);
    run_sweep(s, all, {});
    uninterrupted = all.results();
  }
  const fs::path file = dir_ / "killed.jsonl";
  {
    SweepResults part(file, s);
    SweepRunOptions o;
    o.limit = 7; // stop part-way
    EXPECT_EQ(run_sweep(s, part, o), 7);
  }
  // The writer was killed in the middle of its next line.
  std::ofstream(file, std::ios::app) << R"({"case":20,"dropout":0.1,"fraction_ab)";
  SweepResults resumed(file, s);
  EXPECT_EQ(resumed.results().size(), 7u);
  EXPECT_EQ(run_sweep(s, resumed, {}), static_cast<int>(s.cases.size()) - 7);
  // On disk: the header and every case exactly once, as an uninterrupted run.
  const auto on_disk = read_sweep_results(file, s);
  EXPECT_EQ(on_disk.size(), s.cases.size());
  EXPECT_EQ(identity(on_disk), identity(uninterrupted));
  std::ifstream in(file);
  std::string line;
  int lines = 0;
  while (std::getline(in, line))
    ++lines;
  EXPECT_EQ(lines, static_cast<int>(s.cases.size()) + 1);
  // The summary read back from the file is the uninterrupted run's, bit for
  // bit, the Monte Carlo test over the NEES series too.
  expect_same_summary(summarise_sweep(s, uninterrupted), summarise_sweep(s, on_disk));
  // A rerun of a finished sweep runs nothing.
  SweepResults again(file, s);
  EXPECT_EQ(run_sweep(s, again, {}), 0);
}

// Threads finish cases in any order: the summary of the results in reverse
// order is the summary in case order, bit for bit (sums over seeds, the
// seeded bootstrap).
TEST_F(SweepTest, TheSummaryDoesNotDependOnTheOrderCasesFinished) {
  const Sweep s = write_and_load();
  SweepResults all(dir_ / "all.jsonl", s);
  run_sweep(s, all, {});
  auto results = all.results();
  std::sort(results.begin(), results.end(),
            [](const CaseResult &a, const CaseResult &b) { return a.id < b.id; });
  const auto forward = summarise_sweep(s, results);
  std::reverse(results.begin(), results.end());
  expect_same_summary(forward, summarise_sweep(s, results));
}

TEST_F(SweepTest, TheFingerprintChangesWithEveryInputThatDecidesACase) {
  // A resumed file must never hold results of another sweep: every input
  // that changes what a case computes changes the fingerprint; the breakdown
  // factor (the summary only) does not.
  const std::string scenario = "name: turn\nsource:\n  type: uav3dof\n  maneuvers:\n"
                               "    - {maneuver: turn, duration: 8, bank: 30}\n"
                               "sampling: {interval: 0.2}\n";
  const std::string sweep = "experiment: sweep\nname: test\nscenarios: [t.yaml]\n"
                            "grid: {sigma: [0, 1], outlier_rate: [0, 0.1], dropout: [0, 0.1]}\n"
                            "seeds: [1, 2]\nnoise: {outlier_scale: 10, dropout_burst: 1, "
                            "sigma_floor: 0.01}\nbreakdown_factor: 3\npredictors:\n"
                            "  - {type: cv-kalman, process_noise: 3, measurement_noise: sigma}\n"
                            "  - {type: lstm, tau: 3, m: 2}\n";
  const auto fingerprint = [&](const std::string &sc, const std::string &sw) {
    std::ofstream(dir_ / "t.yaml") << sc;
    std::ofstream(dir_ / "s.yaml") << sw;
    return load_sweep(dir_ / "s.yaml").fingerprint;
  };
  const auto edit = [](std::string text, const std::string &from, const std::string &to) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return at == std::string::npos ? text : text.replace(at, from.size(), to);
  };
  const std::string base = fingerprint(scenario, sweep);
  EXPECT_EQ(fingerprint(scenario, sweep), base);
  EXPECT_EQ(fingerprint(scenario, edit(sweep, "breakdown_factor: 3", "breakdown_factor: 5")), base);
  EXPECT_NE(fingerprint(edit(scenario, "bank: 30", "bank: 31"), sweep), base);
  EXPECT_NE(fingerprint(edit(scenario, "interval: 0.2", "interval: 0.1"), sweep), base);
  for (const auto &[from, to] : std::vector<std::pair<std::string, std::string>>{
           {"name: test", "name: other"},
           {"sigma: [0, 1]", "sigma: [0, 2]"},
           {"outlier_rate: [0, 0.1]", "outlier_rate: [0, 0.2]"},
           {"dropout: [0, 0.1]", "dropout: [0, 0.2]"},
           {"seeds: [1, 2]", "seeds: [1, 3]"},
           {"outlier_scale: 10", "outlier_scale: 20"},
           {"dropout_burst: 1", "dropout_burst: 2"},
           {"sigma_floor: 0.01", "sigma_floor: 0.02"},
           {"process_noise: 3", "process_noise: 4"},
           {"measurement_noise: sigma", "measurement_noise: 1"},
           {"type: cv-kalman", "type: ca-kalman"},
           {"tau: 3, m: 2}", "tau: 3, m: 2, label: x}"},
           {"tau: 3", "tau: 4"}}) {
    SCOPED_TRACE(from + " -> " + to);
    EXPECT_NE(fingerprint(scenario, edit(sweep, from, to)), base);
  }
}

TEST_F(SweepTest, ShardsPartitionTheGridExactlyAndMergeToTheWhole) {
  const Sweep s = write_and_load();
  for (int n = 1; n <= 7; ++n) {
    std::multiset<int> seen;
    for (int i = 0; i < n; ++i)
      for (int id : shard_cases(s, i, n))
        seen.insert(id);
    ASSERT_EQ(seen.size(), s.cases.size()) << n;
    for (const auto &c : s.cases)
      EXPECT_EQ(seen.count(c.id), 1u) << "case " << c.id << " of " << n << " shards";
  }
  EXPECT_THROW(shard_cases(s, 3, 3), std::invalid_argument);
  std::vector<fs::path> files;
  for (int i = 0; i < 3; ++i) {
    files.push_back(dir_ / ("shard" + std::to_string(i) + ".jsonl"));
    SweepResults shard(files.back(), s, i, 3);
    SweepRunOptions o;
    o.shard_index = i;
    o.shard_count = 3;
    run_sweep(s, shard, o);
    EXPECT_EQ(shard.results().size(), shard_cases(s, i, 3).size());
  }
  const auto merged = merge_sweep_results(s, files, dir_ / "merged.jsonl");
  SweepResults whole(dir_ / "whole.jsonl", s);
  run_sweep(s, whole, {});
  EXPECT_EQ(identity(merged), identity(whole.results()));
  EXPECT_EQ(identity(read_sweep_results(dir_ / "merged.jsonl", s)), identity(merged));
  // A shard file opened as another shard is refused.
  EXPECT_THROW(SweepResults(files[0], s, 1, 3), ScenarioError);
  // The same case in two files is refused.
  fs::copy_file(files[0], dir_ / "copy.jsonl");
  EXPECT_THROW(merge_sweep_results(s, {files[0], dir_ / "copy.jsonl"}, dir_ / "m2.jsonl"),
               ScenarioError);
}

TEST_F(SweepTest, ResultsAreTheSameForOneAndTwoThreads) {
  const Sweep s = write_and_load();
  SweepResults one(dir_ / "one.jsonl", s), two(dir_ / "two.jsonl", s);
  SweepRunOptions o;
  o.threads = 1;
  run_sweep(s, one, o);
  o.threads = 2;
  run_sweep(s, two, o);
  EXPECT_EQ(identity(one.results()), identity(two.results()));
}

TEST_F(SweepTest, AFailingCaseIsRecordedAndTheSweepGoesOn) {
  const Sweep s = write_and_load("[turn.yaml, broken.yaml]");
  SweepResults results(dir_ / "r.jsonl", s);
  std::vector<SweepProgress> seen;
  SweepRunOptions o;
  o.progress = [&](const SweepProgress &p) { seen.push_back(p); };
  run_sweep(s, results, o);
  ASSERT_EQ(results.results().size(), s.cases.size());
  int failed = 0;
  for (const auto &r : results.results()) {
    const bool broken = s.cases[r.id].scenario == 1;
    EXPECT_EQ(r.ok, !broken) << r.id;
    if (broken) {
      ++failed;
      EXPECT_EQ(r.error, "RK4 step 0.07 must divide the sample interval 0.2 into a whole number "
                         "of steps");
    }
  }
  EXPECT_EQ(failed, static_cast<int>(s.cases.size()) / 2);
  EXPECT_EQ(seen.back().done, static_cast<int>(s.cases.size()));
  EXPECT_EQ(seen.back().failed, failed);
  // ... and read back as failed, with the message.
  const auto back = read_sweep_results(dir_ / "r.jsonl", s);
  EXPECT_EQ(identity(back), identity(results.results()));
  const auto summary = summarise_sweep(s, back);
  EXPECT_EQ(summary.failed, failed);
}

std::string read_file(const fs::path &p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string refusal(const fs::path &file, const Sweep &s) {
  try {
    SweepResults r(file, s);
  } catch (const ScenarioError &e) {
    return std::string(e.what()).substr(file.string().size());
  }
  return "(accepted)";
}

TEST_F(SweepTest, AForeignOrCorruptResultsFileIsRefusedAndLeftAlone) {
  const Sweep s = write_and_load();
  const fs::path f = dir_ / "foreign.jsonl";
  std::ofstream(f) << "time,x,y\n1,2,3\n";
  EXPECT_EQ(refusal(f, s), ":1: not a results line (corrupt file?); refusing to touch it");
  EXPECT_EQ(read_file(f), "time,x,y\n1,2,3\n");
  std::ofstream(f, std::ios::trunc) << "no newline at all";
  EXPECT_EQ(refusal(f, s), ": not a chaostrack sweep results file; refusing to touch it");
  EXPECT_EQ(read_file(f), "no newline at all");
  std::ofstream(f, std::ios::trunc) << R"({"schema":"something/2"})" << '\n';
  EXPECT_EQ(refusal(f, s).substr(0, 39), ":1: not a chaostrack sweep results file");
  // Another sweep's results.
  {
    SweepResults mine(dir_ / "mine.jsonl", s);
    SweepRunOptions o;
    o.limit = 2;
    run_sweep(s, mine, o);
  }
  Sweep other = s;
  other.fingerprint = "0123456789abcdef";
  const std::string before = read_file(dir_ / "mine.jsonl");
  EXPECT_NE(refusal(dir_ / "mine.jsonl", other).find("written by another sweep"),
            std::string::npos);
  EXPECT_EQ(read_file(dir_ / "mine.jsonl"), before);
  // A corrupt line in the middle.
  std::string text = before;
  text.insert(text.find('\n') + 1, "garbage\n");
  std::ofstream(f, std::ios::trunc) << text;
  EXPECT_EQ(refusal(f, s), ":2: not a results line (corrupt file?); refusing to touch it");
}

TEST_F(SweepTest, SummaryTakesMediansAndBandsOverSeedsAndFindsTheBreakdown) {
  const Sweep s = write_and_load();
  std::vector<CaseResult> fake;
  // cv-kalman, dropout 0: sigma 0 -> rmse 1, 2, 3 over the seeds; sigma 1 -> 4, 5, 6.
  for (int id = 0; id < 6; ++id) {
    CaseResult r;
    r.id = id;
    r.ok = true;
    r.rmse_3d = id + 1;
    r.max_3d = 10 * (id + 1);
    r.scored = 50;
    fake.push_back(r);
  }
  const auto summary = summarise_sweep(s, fake);
  EXPECT_EQ(summary.completed, 6);
  const auto &curve = summary.curves.at(0);
  EXPECT_EQ(curve.predictor, "cv-kalman");
  ASSERT_EQ(curve.points.size(), 2u);
  EXPECT_EQ(curve.points[0].rmse_median, 2.0);
  EXPECT_DOUBLE_EQ(curve.points[0].rmse_p10, 1.2); // type 7: 1 + 0.2 (2 - 1)
  EXPECT_DOUBLE_EQ(curve.points[1].rmse_p90, 5.8);
  EXPECT_EQ(curve.points[1].max_median, 50.0);
  ASSERT_TRUE(curve.breakdown_sigma.has_value()); // 5 > 3 x 1
  EXPECT_EQ(*curve.breakdown_sigma, 1.0);
  // Against the measurement's own error, not sigma: where the sensor's error
  // at sigma 1 is 2 per axis (a radar's cross-range noise), 5 < 3 x 2.
  {
    auto radar = fake;
    for (auto &r : radar)
      r.measurement_error = r.id < 3 ? 0.0 : 2.0; // sigma 0: none
    const auto at_radar = summarise_sweep(s, radar);
    EXPECT_EQ(at_radar.curves.at(0).points[1].measurement_median, 2.0);
    EXPECT_FALSE(at_radar.curves.at(0).breakdown_sigma.has_value());
  }
  const std::string md = sweep_summary_markdown(summary);
  EXPECT_NE(md.find("| cv-kalman | 2 [1.2, 2.8] best | 5 [4.2, 5.8] best | 1 |"), std::string::npos)
      << md;
  // Horizons: medians per horizon, NEES and coverage where given.
  for (auto &r : fake) {
    r.horizons = {
        {1, r.rmse_3d, r.max_3d, 10, std::nullopt, std::nullopt, std::nullopt, std::nullopt, {}},
        {5, 3 * r.rmse_3d, 0, 10, 2.0 * r.id, 0.9, 1.5, 0.0, {3.0, 100.0, std::nan("")}}};
  }
  const auto by_horizon = summarise_sweep(s, fake);
  const auto &h = by_horizon.curves.at(0).points[0].horizons;
  ASSERT_EQ(h.size(), 2u);
  EXPECT_EQ(h[0].rmse_median, 2.0);
  EXPECT_FALSE(h[0].nees_median.has_value());
  EXPECT_FALSE(h[0].anees.has_value());
  // The Monte Carlo test over the point's seeds: ANEES 3 (inside), 100 (not).
  ASSERT_TRUE(h[1].anees.has_value());
  EXPECT_EQ(h[1].anees->steps, 2u);
  EXPECT_EQ(h[1].anees->inside, 0.5);
  EXPECT_EQ(h[1].anees->lower, chaostrack::metrics::nees_interval(h[1].anees->full_runs, 3).first);
  EXPECT_EQ(h[1].rmse_median, 6.0);
  EXPECT_DOUBLE_EQ(h[1].rmse_p10, 3.6);
  EXPECT_EQ(*h[1].nees_median, 2.0); // of 0, 2, 4
  const std::string md5 = sweep_summary_markdown(by_horizon);
  EXPECT_NE(
      md5.find(
          "| cv-kalman | 5 | 6 [3.6, 8.4]; NEES 2, 90 %, region 1.5 m; ANEES in band 50 % best | "
          "15 [12.6, 17.4]; NEES 8, 90 %, region 1.5 m; ANEES in band 50 % best |"),
      std::string::npos)
      << md5;
  // Breakdown: above 3 sigma from some sigma on, at every larger one too.
  Sweep t = s;
  t.cases.clear();
  for (double sigma : {0.1, 0.3, 1.0}) {
    SweepCase c;
    c.id = static_cast<int>(t.cases.size());
    c.sigma = sigma;
    t.cases.push_back(c);
  }
  const auto breakdown = [&](std::vector<double> rmse) {
    std::vector<CaseResult> rs;
    for (int id = 0; id < 3; ++id) {
      CaseResult r;
      r.id = id;
      r.ok = true;
      r.rmse_3d = rmse[id];
      r.scored = 50;
      rs.push_back(r);
    }
    return summarise_sweep(t, rs).curves.at(0).breakdown_sigma;
  };
  EXPECT_FALSE(breakdown({0.5, 0.5, 0.5}).has_value()); // above 3 x 0.1 only: a model error
  EXPECT_EQ(breakdown({0.2, 1.0, 4.0}), 0.3);
  EXPECT_EQ(breakdown({0.4, 1.0, 4.0}), 0.1);
  EXPECT_FALSE(breakdown({0.4, 1.0, 2.0}).has_value());
}

std::string load_error(const fs::path &dir, const std::string &text) {
  std::ofstream(dir / "bad.yaml") << text;
  try {
    load_sweep(dir / "bad.yaml");
  } catch (const ScenarioError &e) {
    const std::string w = e.what();
    return w.substr(w.find("bad.yaml") + 8);
  }
  return "(accepted)";
}

TEST_F(SweepTest, BadSweepFilesNameTheProblem) {
  const std::string head = "experiment: sweep\nscenarios: [turn.yaml]\n";
  EXPECT_EQ(load_error(dir_, head), ":1:1: the sweep needs a grid (sigma, outlier_rate, dropout "
                                    "lists) or a list of noise settings");
  EXPECT_EQ(load_error(dir_, head + "grid: {sigma: [0, -1]}\n"),
            ":3:19: sigma -1 is out of range [0, inf]");
  EXPECT_EQ(load_error(dir_, head + "grid: {dropout: [1]}\n"),
            ":3:18: dropout 1 is out of range [0, 1)");
  EXPECT_EQ(load_error(dir_, head + "grid: {sigma: [0]}\nseeds: [1, 1]\n"),
            ":4:12: seed 1 is listed twice");
  EXPECT_EQ(load_error(dir_, "experiment: sweep\nscenarios: [nowhere.yaml]\ngrid: {sigma: [0]}\n")
                .substr(0, 24),
            ":2:13: in the scenario: ");
  EXPECT_EQ(load_error(dir_, head + "grid: {sigma: [0]}\npredictors: [{type: krls, kernel_width: "
                                    "-1}]\n"),
            ":4:27: parameter 'kernel_width' must be >= 0, got -1");
  EXPECT_EQ(load_error(dir_, head + "grid: {sigma: [0]}\nsead: 3\n").substr(0, 25),
            ":4:1: unknown key 'sead' ");
  EXPECT_EQ(load_error(dir_, "experiment: comparison\n"),
            ":1:1: this file is not a sweep (experiment: sweep)");
  // Counted before anything is built: 4 predictors x 3 settings x 1e6 seeds.
  EXPECT_EQ(load_error(dir_, head + "grid: {sigma: [0, 1, 2]}\nseeds: {from: 1, count: 1000000}\n"
                                    "predictors: [{type: persistence}, {type: cv-kalman}, {type: "
                                    "ca-kalman}, {type: imm}]\n"),
            ":1:1: 1 scenarios x 4 predictors x 3 noise settings x 1000000 seeds make 1.2e+07 "
            "cases, more than 1e+07");
  EXPECT_EQ(load_error(dir_, head + "grid: {sigma: [0], sigma: [1]}\n"),
            ":3:20: duplicate key 'sigma' (first at line 3, column 8): keys must be unique in a "
            "map");
}

} // namespace

namespace {

// Two scenarios x two predictors, 4 cases each; class k = scenario * 2 + predictor.
Sweep eta_sweep() {
  Sweep s;
  s.scenarios.resize(2);
  s.predictors.resize(2);
  for (int id = 0; id < 16; ++id) {
    SweepCase c;
    c.id = id;
    c.scenario = id / 8;
    c.predictor = id / 4 % 2;
    s.cases.push_back(c);
  }
  return s;
}

CaseResult took(int id, double seconds) {
  CaseResult r;
  r.id = id;
  r.ok = true;
  r.seconds = seconds;
  return r;
}

TEST(SweepSummary, CasesThatScoredNothingGiveNoValueNotAPerfectZero) {
  auto sweep = eta_sweep();
  for (auto &c : sweep.cases)
    c.sigma = c.id % 2; // per class: sigma 0 (ids 0, 2), sigma 1 (ids 1, 3)
  std::vector<CaseResult> results = {took(0, 1), took(2, 1), took(1, 1), took(3, 1)};
  results[0].scored = 0; // rmse_3d stays 0
  results[1].scored = 10;
  results[1].rmse_3d = 2.0;
  results[1].max_3d = 3.0;
  results[2].scored = results[3].scored = 0;
  const auto summary = summarise_sweep(sweep, results);
  const auto &points = summary.curves.at(0).points;
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0].runs, 2);
  EXPECT_EQ(points[0].rmse_median, 2.0);          // not (0 + 2) / 2
  EXPECT_TRUE(std::isnan(points[1].rmse_median)); // "-" in summary.md, empty in summary.csv
  EXPECT_NE(sweep_summary_markdown(summary).find("| - |"), std::string::npos)
      << sweep_summary_markdown(summary);
}

TEST(SweepEta, CostsTheCasesLeftByTheirScenarioAndPredictor) {
  const auto sweep = eta_sweep();
  SweepEta eta(sweep, 1);
  EXPECT_FALSE(eta.seconds_left(0.0)); // nothing finished: no estimate
  // Predictor 0 of scenario 0 costs 1 s (cases 0-3 done); predictor 1 costs
  // 10 s (case 4 done, 5-7 left). A mean rate over the 5 cases done (14 s)
  // would say 3 x 2.8 = 8.4 s; the cost per class says 30 s.
  for (int id = 0; id < 4; ++id)
    eta.finished(took(id, 1.0));
  eta.finished(took(4, 10.0));
  for (int id = 5; id < 8; ++id)
    eta.pending(id);
  EXPECT_DOUBLE_EQ(*eta.seconds_left(14.0), 30.0);
  // Case 5 has run 4 s of its 10: 6 + 10 + 10 left.
  eta.started(5, 10.0);
  EXPECT_DOUBLE_EQ(*eta.seconds_left(14.0), 26.0);
  eta.finished(took(5, 12.0)); // the class's mean is now 11 s
  eta.ended(5);
  EXPECT_DOUBLE_EQ(*eta.seconds_left(22.0), 22.0);
}

TEST(SweepEta, AClassNotYetFinishedCostsAtLeastWhatItsRunningCasesHaveTaken) {
  const auto sweep = eta_sweep();
  SweepEta eta(sweep, 2);
  eta.finished(took(0, 1.0));
  eta.finished(took(1, 3.0)); // the mean over all finished: 2 s
  for (int id : {8, 9, 10})
    eta.pending(id);                             // class 2: none finished
  EXPECT_DOUBLE_EQ(*eta.seconds_left(0.0), 3.0); // 3 x 2 s over 2 threads
  eta.started(8, 0.0);
  // At t = 20 s case 8 has taken 20 s: the others of its class cost 20 s each,
  // 40 s over 2 threads; case 8 itself: nothing known to be left.
  EXPECT_DOUBLE_EQ(*eta.seconds_left(20.0), 20.0);
  // With 4 threads the sweep still lasts its longest case left.
  SweepEta wide(sweep, 4);
  wide.finished(took(0, 1.0));
  wide.finished(took(4, 50.0));
  wide.pending(5);
  wide.pending(1);
  EXPECT_DOUBLE_EQ(*wide.seconds_left(0.0), 50.0);
}

} // namespace

TEST_F(SweepTest, EachPointIsTestedAgainstTheBestPairedBySeed) {
  const Sweep s = write_and_load();
  const SweepCase &first = s.cases.at(0);
  // Another predictor's cases at the same setting and sigma, by seed.
  std::vector<CaseResult> fake;
  const std::vector<double> best_values = {1, 2, 3}, other_values = {3, 5, 4};
  int other = -1;
  for (const auto &c : s.cases) {
    if (c.scenario != first.scenario || c.sigma != first.sigma || c.dropout != first.dropout ||
        c.outlier_rate != first.outlier_rate)
      continue;
    if (c.predictor != first.predictor && other < 0)
      other = c.predictor;
    if (c.predictor != first.predictor && c.predictor != other)
      continue;
    CaseResult r;
    r.id = c.id;
    r.ok = true;
    r.scored = 50;
    const auto &values = c.predictor == first.predictor ? best_values : other_values;
    const std::size_t seed_index =
        static_cast<std::size_t>(std::count_if(fake.begin(), fake.end(), [&](const CaseResult &f) {
          return s.cases.at(f.id).predictor == c.predictor;
        }));
    ASSERT_LT(seed_index, 3u);
    r.rmse_3d = values[seed_index];
    r.max_3d = r.rmse_3d;
    fake.push_back(r);
  }
  ASSERT_EQ(fake.size(), 6u);
  const auto summary = summarise_sweep(s, fake);
  const SweepPoint *worse = nullptr;
  for (const auto &c : summary.curves)
    if (c.predictor == s.predictors[other].spec.display_name() && !c.points.empty() &&
        c.points[0].vs_best)
      worse = &c.points[0];
  ASSERT_NE(worse, nullptr);
  EXPECT_EQ(worse->best, s.predictors[first.predictor].spec.display_name());
  // Log ratios ln(3 / 1), ln(5 / 2), ln(4 / 3), paired by seed in case order:
  // the paired t test on them with 2 degrees of freedom.
  const double x[3] = {std::log(3.0), std::log(2.5), std::log(4.0 / 3)};
  const double mean = (x[0] + x[1] + x[2]) / 3;
  const double var = ((x[0] - mean) * (x[0] - mean) + (x[1] - mean) * (x[1] - mean) +
                      (x[2] - mean) * (x[2] - mean)) /
                     2;
  const double t = mean / std::sqrt(var / 3);
  EXPECT_NEAR(worse->vs_best->t_statistic, t, 1e-12);
  EXPECT_NEAR(worse->vs_best->t_p_value, 1 - t / std::sqrt(2 + t * t), 1e-12);
  EXPECT_NEAR(worse->vs_best->rmse_ratio, std::sqrt(50.0 / 14), 1e-12);
  EXPECT_EQ(worse->vs_best->seeds, 3u);
  // Three seeds are too few for a verdict, whatever the p.
  EXPECT_EQ(worse->verdict, "too few seeds to tell (3 < 5)");
  EXPECT_NE(sweep_summary_markdown(summary).find(" too few seeds to tell (3 < 5)"),
            std::string::npos);
}

// Detection probability and delay as sweep axes; with a radar,
// sigma is its range sigma and the angles scale with it.
TEST_F(SweepTest, DetectionProbabilityAndDelayAreAxesAndSigmaScalesARadar) {
  std::ofstream(dir_ / "radar.yaml")
      << "name: radar\nsource:\n  type: uav3dof\n  maneuvers:\n"
         "    - {maneuver: turn, duration: 8, bank: 30}\nsampling: {interval: 0.2}\n"
         "sensor:\n  radar: {site: [0, 3000, 0], range_sigma: 4, azimuth_sigma: 0.2, "
         "elevation_sigma: 0.1}\n  latency: {delay: 0, jitter: 0.1}\n";
  std::ofstream(dir_ / "sweep.yaml")
      << "experiment: sweep\nname: radar\nscenarios: [radar.yaml]\n"
         "grid: {sigma: [2, 8], detection_probability: [1, 0.6], delay: [0, 0.5]}\n"
         "seeds: [1, 2]\npredictors:\n  - {type: cv-kalman}\n";
  const Sweep s = load_sweep(dir_ / "sweep.yaml");
  ASSERT_EQ(s.cases.size(), 2u * 2 * 2 * 2);
  // Seeds innermost, then sigma, delay, detection probability.
  EXPECT_EQ(s.cases[2].sigma, 8.0);
  EXPECT_EQ(*s.cases[4].delay, 0.5);
  EXPECT_EQ(*s.cases[8].detection_probability, 0.6);
  const SweepCase &c = s.cases[2 + 4 + 8]; // sigma 8, delay 0.5, Pd 0.6
  const Scenario sc = case_scenario(s, c);
  EXPECT_EQ(sc.sensor.radar->range_sigma, 8.0);
  EXPECT_DOUBLE_EQ(sc.sensor.radar->azimuth_sigma, 0.4); // x 8 / 4
  EXPECT_DOUBLE_EQ(sc.sensor.radar->elevation_sigma, 0.2);
  EXPECT_EQ(sc.sensor.radar->detection_probability, 0.6);
  EXPECT_EQ(sc.sensor.latency->delay, 0.5);
  EXPECT_EQ(sc.sensor.latency->jitter, 0.1); // the scenario's
  EXPECT_EQ(sc.sensor.sigma, (std::array<double, 3>{0, 0, 0}));
  // The summary keeps each setting's curve apart and the results file says it.
  const CaseResult r = run_case(s, c);
  ASSERT_TRUE(r.ok) << r.error;
  {
    SweepResults file(dir_ / "results.jsonl", s);
    file.append(r);
  }
  std::ifstream in(dir_ / "results.jsonl");
  std::string header, line;
  std::getline(in, header);
  std::getline(in, line);
  EXPECT_NE(line.find("\"detection_probability\":0.6"), std::string::npos) << line;
  EXPECT_NE(line.find("\"delay\":0.5"), std::string::npos) << line;
  const auto summary = summarise_sweep(s, {r});
  EXPECT_EQ(summary.curves.size(), 4u);
  const auto md = sweep_summary_markdown(summary);
  EXPECT_NE(md.find("### radar Pd 0.6 delay 0.5 s"), std::string::npos) << md;
  // And the two axes at a glance: delay by detection probability, per sigma.
  EXPECT_NE(md.find("### radar: detection probability x delay, sigma 8\n\n"
                    "| predictor | delay (s) | Pd 0.6 | Pd 1 |\n|---|---|---|---|\n"
                    "| cv-kalman | 0 | - | - |\n" +
                    fmt::format("| cv-kalman | 0.5 | {:.3g} | - |\n", r.rmse_3d)),
            std::string::npos)
      << md;
  // A swept axis changes the fingerprint; detection probability needs a radar.
  std::ofstream(dir_ / "other.yaml")
      << "experiment: sweep\nname: radar\nscenarios: [radar.yaml]\n"
         "grid: {sigma: [2, 8], detection_probability: [1, 0.7], delay: [0, 0.5]}\n"
         "seeds: [1, 2]\npredictors:\n  - {type: cv-kalman}\n";
  EXPECT_NE(load_sweep(dir_ / "other.yaml").fingerprint, s.fingerprint);
  std::ofstream(dir_ / "bad.yaml") << "experiment: sweep\nname: bad\nscenarios: [turn.yaml]\n"
                                      "grid: {sigma: [1], detection_probability: [0.5]}\n"
                                      "seeds: [1]\n";
  try {
    load_sweep(dir_ / "bad.yaml");
    ADD_FAILURE() << "a detection probability swept without a radar was accepted";
  } catch (const ScenarioError &e) {
    EXPECT_NE(std::string(e.what()).find("scenario 'turn' has no radar"), std::string::npos)
        << e.what();
  }
}

TEST_F(SweepTest, ShippedRadarSweepIsDetectionByDelay) {
  const Sweep s =
      load_sweep(chaostrack::test::shipped_scenarios() / "sweeps" / "radar-detection-delay.yaml");
  EXPECT_EQ(s.cases.size(), 4u * 4 * 10 * 4);
  std::set<double> pd, delay;
  for (const auto &c : s.cases) {
    pd.insert(*c.detection_probability);
    delay.insert(*c.delay);
  }
  EXPECT_EQ(pd, (std::set<double>{0.5, 0.7, 0.9, 1}));
  EXPECT_EQ(delay, (std::set<double>{0, 0.2, 0.5, 1}));
}

// --shard's text and the shard files' names: only i/N of digits is a shard,
// and a folder's shard files are found by name, sorted, nothing else.
TEST(Sweep, ShardTextsAndFilesAreReadByTheirNames) {
  EXPECT_EQ(parse_shard("3/8"), std::make_pair(3, 8));
  EXPECT_EQ(parse_shard("0/0"), std::make_pair(0, 0)); // the range is the caller's to check
  for (const char *bad : {"3", "3/", "/8", "a/2", "-1/2", "1/-2", "1/1234567", "1.0/2", ""})
    EXPECT_EQ(parse_shard(bad), std::nullopt) << bad;
  const fs::path dir = fs::temp_directory_path() / "chaostrack_shard_names";
  fs::remove_all(dir);
  EXPECT_TRUE(shard_results_files(dir).empty()); // no folder: none
  fs::create_directories(dir);
  EXPECT_EQ(shard_results_file(dir, 1, 4), dir / "results.shard-1-of-4.jsonl");
  for (const char *name :
       {"results.shard-1-of-2.jsonl", "results.shard-0-of-2.jsonl", "results.shard-x-of-2.jsonl",
        "results.shard-0-of-0.jsonl", "results.shard-0-of-2.json", "results.jsonl"})
    std::ofstream(dir / name) << "{}\n";
  EXPECT_EQ(shard_results_files(dir), (std::vector<fs::path>{dir / "results.shard-0-of-2.jsonl",
                                                             dir / "results.shard-1-of-2.jsonl"}));
  fs::remove_all(dir);
}

// Every horizon has its own best and its own test against it: here the
// filter is best at the next sample and persistence at 5 samples ahead; with
// 3 seeds, too few to tell, said at that horizon.
TEST_F(SweepTest, EveryHorizonHasItsBestAndItsSeedTest) {
  const Sweep s = write_and_load();
  std::vector<CaseResult> fake;
  for (const auto &c : s.cases) {
    CaseResult r;
    r.id = c.id;
    r.ok = c.predictor != 1; // krls: failed
    const bool filter = c.predictor == 0;
    r.rmse_3d = filter ? 1.0 + 0.01 * c.seed : 2.0;
    r.max_3d = 2 * r.rmse_3d;
    r.scored = 50;
    r.horizons = {
        {1, r.rmse_3d, r.max_3d, 50, std::nullopt, std::nullopt, std::nullopt, std::nullopt, {}},
        {5,
         filter ? 10.0 : 5.0 + 0.01 * c.seed,
         0,
         50,
         std::nullopt,
         std::nullopt,
         std::nullopt,
         std::nullopt,
         {}}};
    fake.push_back(r);
  }
  const auto summary = summarise_sweep(s, fake);
  const auto &filter = summary.curves.at(0).points.at(0),
             &persistence = summary.curves.at(2).points.at(0);
  ASSERT_EQ(summary.curves.at(2).predictor, "persistence");
  ASSERT_EQ(filter.horizons.size(), 2u);
  EXPECT_EQ(filter.horizons[0].best, "cv-kalman");
  EXPECT_EQ(filter.horizons[1].best, "persistence");
  EXPECT_EQ(filter.horizons[1].verdict, "too few seeds to tell (3 < 5)");
  EXPECT_EQ(persistence.horizons[0].verdict, "too few seeds to tell (3 < 5)");
  EXPECT_TRUE(persistence.horizons[1].verdict.empty()); // the best itself
  const std::string md = sweep_summary_markdown(summary);
  EXPECT_NE(md.find("| cv-kalman | 5 | 10 [10, 10] too few seeds to tell (3 < 5) |"),
            std::string::npos)
      << md;
}

TEST_F(SweepTest, ATrackersSweepCrossesClutterAndAssociationAndTestsItsGospa) {
  std::ofstream(dir_ / "pair.yaml")
      << "name: pair\ntargets:\n"
         "  - {id: a, source: {type: kinematic, process_noise: 0.5, position: [0, 0, 1000], "
         "velocity: [20, 0, 0]}}\n"
         "  - {id: b, source: {type: kinematic, process_noise: 0.5, position: [0, 300, 1000], "
         "velocity: [20, -5, 0]}}\n"
         "sampling: {interval: 1, samples: 30}\nsensor: {gaussian: {sigma: 5}, clutter: {rate: "
         "1}}\ntracker: {association: gnn}\n";
  std::ofstream(dir_ / "sweep.yaml")
      << "experiment: sweep\nname: tracking\nscenarios: [pair.yaml]\n"
         "grid: {sigma: [5], clutter_rate: [0, 8], association: [gnn, jpda]}\nseeds: {from: 1, "
         "count: 5}\npredictors:\n  - {type: cv-kalman, process_noise: 0.5, measurement_noise: "
         "5}\n  - {type: persistence}\nexpect:\n  - {predictor: cv-kalman, metric: gospa, "
         "max_ratio: 1, of: persistence}\n";
  const Sweep sweep = load_sweep(dir_ / "sweep.yaml");
  ASSERT_EQ(sweep.cases.size(), 2u * 2 * 2 * 5);
  // A case is the tracker's run of its scenario with that clutter and association.
  const SweepCase &c = sweep.cases.at(7);
  const Scenario sc = case_scenario(sweep, c);
  EXPECT_EQ(*sc.sensor.clutter->rate, *c.clutter_rate);
  EXPECT_EQ(sc.tracker->options.association, c.association);
  RunOptions o;
  o.seed = c.seed;
  const auto direct = run_tracking(sc, o);
  const CaseResult r = run_case(sweep, c);
  ASSERT_TRUE(r.ok && r.tracking) << r.error;
  EXPECT_EQ(r.tracking->gospa, direct.trackers.at(0).mean_gospa);
  // Results go through the file and back unchanged; the summary tests GOSPA by seed.
  {
    SweepResults file(dir_ / "results.jsonl", sweep);
    run_sweep(sweep, file, {});
  }
  const auto results = read_sweep_results(dir_ / "results.jsonl", sweep);
  ASSERT_EQ(results.size(), sweep.cases.size());
  for (const auto &x : results) {
    if (x.id == 7) {
      EXPECT_EQ(x.tracking->gospa, r.tracking->gospa);
    }
  }
  const auto summary = summarise_sweep(sweep, results);
  ASSERT_EQ(summary.curves.size(), 2u * 2 * 2);
  for (const auto &curve : summary.curves) {
    ASSERT_TRUE(curve.points.at(0).tracking) << curve.predictor;
    const auto &t = *curve.points[0].tracking;
    EXPECT_EQ(t.best, "cv-kalman") << curve.predictor << " clutter " << *curve.clutter_rate;
    if (curve.predictor == "persistence") {
      EXPECT_TRUE(t.vs_best) << "five seeds: a test";
    }
  }
  EXPECT_NE(sweep_summary_markdown(summary).find("Tracking: GOSPA"), std::string::npos);
  // Swept clutter on a scenario without a tracker is refused.
  std::ofstream(dir_ / "bad.yaml") << "experiment: sweep\nscenarios: [turn.yaml]\ngrid: {sigma: "
                                      "[1], clutter_rate: [5]}\n";
  try {
    load_sweep(dir_ / "bad.yaml");
    FAIL() << "no error";
  } catch (const ScenarioError &e) {
    EXPECT_NE(std::string(e.what()).find("clutter_rate or association is swept, but scenario "
                                         "'turn' has no tracker:"),
              std::string::npos)
        << e.what();
  }
}
