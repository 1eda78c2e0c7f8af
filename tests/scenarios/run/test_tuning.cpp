// chaostrack tune against closed forms: on a truth drawn from the CV
// filter's own model (q = 0.5, sensor sigma 2) the filter is optimal at its
// true noises. Its one-step mean depends only on their ratio (the
// maneuvering index), so RMSE finds the ratio; the log score, which also
// sees the covariance, finds both. And bad settings named.
#include "chaostrack/scenarios/run/tuning.hpp"

#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/scenarios/run/run_outputs.hpp"
#include "chaostrack/scenarios/run/runner.hpp"
#include "chaostrack/scenarios/sweeps/sweep.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

using namespace chaostrack::scenarios;

namespace {

Scenario cv_truth() {
  return parse_scenario(R"(name: cv-truth
source: {type: kinematic, model: cv, process_noise: 0.5}
sampling: {interval: 0.5, samples: 400}
sensor: {gaussian: {sigma: 2.0}}
predictors: [{type: cv-kalman}]
metrics: {warmup: 20}
)",
                        "cv-truth.yaml");
}

TuneSettings cv_settings(const std::string &objective) {
  TuneSettings t;
  t.predictor = {"cv-kalman"};
  t.predictor.parameters.set("process_noise", 2.0); // 4x the truth
  t.predictor.parameters.set("measurement_noise", 0.7);
  t.params = {"process_noise", "measurement_noise"};
  t.objective = objective;
  t.train_seeds = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  t.test_seeds = {11, 12, 13, 14, 15, 16};
  t.budget = 80;
  return t;
}

double tuned(const TuneReport &r, const std::string &key) {
  for (const auto &p : r.parameters)
    if (p.key == key)
      return p.tuned;
  return NAN;
}

} // namespace

TEST(Tune, RmseRecoversTheRatioOfTheNoisesOnTheFiltersOwnModel) {
  const auto r = tune(cv_truth(), cv_settings("rmse_3d@1"));
  const double ratio = tuned(r, "process_noise") / tuned(r, "measurement_noise");
  EXPECT_NEAR(ratio / (0.5 / 2.0), 1.0, 0.2)
      << "q " << tuned(r, "process_noise") << ", r " << tuned(r, "measurement_noise");
  EXPECT_LE(r.evaluations.size(), 80u);
  EXPECT_LE(r.evaluations[r.best].objective, r.evaluations.front().objective);
  EXPECT_EQ(r.test_rmse_tuned.size(), 6u);
}

TEST(Tune, AWeightedSumIsTheSumOfItsTerms) {
  const auto terms = parse_objective("0.5*rmse_3d@1s+mae@3+2*log_score@2", 0.5);
  ASSERT_EQ(terms.size(), 3u);
  EXPECT_EQ(terms[0].weight, 0.5);
  EXPECT_EQ(terms[0].horizon, 2); // 1 s at 0.5 s
  EXPECT_EQ(terms[1].metric, "mae");
  EXPECT_EQ(terms[1].horizon, 3);
  EXPECT_EQ(terms[2].weight, 2.0);
  // The objective of one evaluation: the terms of the same runs, weighted.
  auto t = cv_settings("rmse_3d@1");
  t.budget = 1;
  const double rmse = tune(cv_truth(), t).evaluations[0].objective;
  t.objective = "mae@1";
  const double mae = tune(cv_truth(), t).evaluations[0].objective;
  t.objective = "2*rmse_3d@1+0.5*mae@1";
  EXPECT_NEAR(tune(cv_truth(), t).evaluations[0].objective, 2 * rmse + 0.5 * mae, 1e-12);
  EXPECT_LT(mae, rmse); // per axis, and |e| <= rms
}

TEST(Tune, TheLogScoreRecoversBothNoises) {
  const auto r = tune(cv_truth(), cv_settings("log_score@1"));
  EXPECT_NEAR(tuned(r, "process_noise") / 0.5, 1.0, 0.1) << r.stop_reason;
  EXPECT_NEAR(tuned(r, "measurement_noise") / 2.0, 1.0, 0.1) << r.stop_reason;
  // The verdict is on the objective tuned (the log score, here negative
  // where the RMSE is not), seed by seed, not on the RMSE.
  ASSERT_TRUE(r.objective_test);
  std::size_t lower = 0;
  for (std::size_t i = 0; i < r.test_objective_tuned.size(); ++i)
    lower += r.test_objective_tuned[i] < r.test_objective_given[i];
  EXPECT_EQ(r.objective_test->pairs, 6u);
  EXPECT_EQ(r.objective_test->lower, lower);
  EXPECT_EQ(r.verdict, chaostrack::metrics::sign_verdict(*r.objective_test));
  EXPECT_EQ(lower, 6u) << r.verdict;
  EXPECT_EQ(r.verdict.rfind("better: lower in 6 of 6 seeds", 0), 0u) << r.verdict;
}

TEST(Tune, BadSettingsAreNamed) {
  const auto message = [](TuneSettings t) {
    try {
      tune(cv_truth(), t);
    } catch (const std::invalid_argument &e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  auto t = cv_settings("rmse_3d@1");
  t.params = {"process_noice"};
  EXPECT_NE(message(t).find("cv-kalman has no parameter 'process_noice'"), std::string::npos)
      << message(t);
  t = cv_settings("rmse_3d@1");
  t.test_seeds = {10, 11};
  EXPECT_EQ(message(t), "seed 10 is both a training and a test seed: they must be disjoint");
  t = cv_settings("rmse_3d@1");
  t.bounds["process_noise"] = {2, 1};
  EXPECT_EQ(message(t), "--bounds process_noise=2:1: an empty or inverted range");
  t = cv_settings("rmse_3d@1.3s");
  EXPECT_NE(message(t).find("must be a whole number of samples"), std::string::npos) << message(t);
  t = cv_settings("rmse_3d@1");
  t.predictor = {"otp-ssct"};
  t.params = {"normalise"};
  EXPECT_NE(message(t).find("not a number"), std::string::npos) << message(t);
  t = cv_settings("rmse_3d@500"); // 400 samples: nothing 500 ahead
  EXPECT_EQ(message(t), "the run does not score rmse_3d at horizon 500");
  t = cv_settings("nees@1");
  EXPECT_EQ(message(t), "objective 'nees@1': unknown metric 'nees'; known: rmse_3d, max_error_3d, "
                        "mae, log_score, coverage_error");
}

// `tune:` on a scenario entry: fitted before the run on its training seeds,
// the resolved scenario holding the values; the run's own seed refused as a
// training seed, a recorded track refused, a mixture member refused.
TEST(Tune, AScenarioEntryIsTunedBeforeItsRunOnOtherSeeds) {
  const std::string text = R"(name: tuned
source: {type: kinematic, model: cv, process_noise: 0.5}
sampling: {interval: 0.5, samples: 400}
sensor: {gaussian: {sigma: 2.0}}
predictors:
  - {type: cv-kalman, label: tuned, tune: {params: [process_noise, measurement_noise], objective: log_score@1, train_seeds: "101-110", budget: 80}}
outputs: {plots: false, video: false}
)";
  const auto sc = parse_scenario(text, "tuned.yaml");
  ASSERT_TRUE(sc.predictors[0].tune.has_value());
  EXPECT_EQ(sc.predictors[0].tune->train_seeds.size(), 10u);
  EXPECT_EQ(parse_scenario(save_scenario(sc), "again.yaml").predictors, sc.predictors);
  const auto r = run_scenario(sc);
  const auto &spec = r.resolved.predictors[0];
  EXPECT_FALSE(spec.tune.has_value()); // the values instead: a rerun does not tune again
  EXPECT_NEAR(spec.parameters.number("process_noise", 0) / 0.5, 1.0, 0.1);
  EXPECT_NEAR(spec.parameters.number("measurement_noise", 0) / 2.0, 1.0, 0.1);
  const auto record = nlohmann::json::parse(r.predictors[0].tuned);
  EXPECT_EQ(record["train_seeds"].size(), 10u);
  EXPECT_EQ(record["values"]["process_noise"]["given"], 1.0);
  // Same bits again (from the in-process cache), and from the resolved file.
  const auto again = run_scenario(sc);
  EXPECT_EQ(again.predictors[0].next().against_truth.rmse_3d,
            r.predictors[0].next().against_truth.rmse_3d);
  const auto resolved = run_scenario(parse_scenario(save_scenario(r.resolved), "resolved.yaml"));
  EXPECT_EQ(resolved.predictors[0].next().against_truth.rmse_3d,
            r.predictors[0].next().against_truth.rmse_3d);

  RunOptions seed_105;
  seed_105.seed = 105;
  try {
    run_scenario(sc, seed_105);
    ADD_FAILURE() << "a training seed scored";
  } catch (const std::invalid_argument &e) {
    EXPECT_NE(std::string(e.what()).find("the training seeds include 105"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(parse_scenario(R"(name: m
source: {type: kinematic}
predictors: [{type: mixture, members: [{type: cv-kalman, tune: {params: [process_noise]}}]}]
)",
                              "m.yaml"),
               ScenarioError);
}

// A sweep's summary says which of its predictors are declared tuned, and on what.
TEST(Tune, ASweepSaysWhichPredictorsAreTuned) {
  const auto dir = std::filesystem::temp_directory_path() / "chaostrack-tune-sweep";
  std::filesystem::create_directories(dir);
  {
    std::ofstream(dir / "s.yaml") << save_scenario(cv_truth());
    std::ofstream(dir / "sweep.yaml") << R"(experiment: sweep
name: tuned-sweep
scenarios: [s.yaml]
grid: {sigma: [1, 2]}
seeds: {from: 1, count: 2}
predictors:
  - {type: cv-kalman}
  - {type: cv-kalman, label: cv-tuned, tune: {params: [process_noise], train_seeds: "101-103"}}
)";
  }
  const auto sweep = load_sweep(dir / "sweep.yaml");
  const auto md = sweep_summary_markdown(summarise_sweep(sweep, {}));
  EXPECT_NE(md.find("- cv-tuned: process_noise tuned for rmse_3d@1 on seeds 101-103 before each "
                    "case\n"),
            std::string::npos)
      << md;
  EXPECT_EQ(md.find("- cv-kalman:"), std::string::npos);
  std::filesystem::remove_all(dir);
}

// What chaostrack tune prints, from a report made by hand: the means over the
// test seeds are (1 + 2) / 2 and (0.5 + 1) / 2.
TEST(Tune, TheReportTextSaysTheSearchEachParameterAndTheTest) {
  TuneReport r;
  r.scenario = "s";
  r.given = parse_predictor_spec("cv-kalman", "test");
  r.objective = "rmse_3d@1";
  r.evaluations.resize(3);
  r.seconds = 1.25;
  r.stop_reason = "budget";
  TunedParameter p;
  p.key = "process_noise";
  p.lo = 0.01;
  p.hi = 100;
  p.log_scale = true;
  p.start = 1;
  p.tuned = 2.5;
  r.parameters = {p};
  r.test_seeds = {11, 12};
  r.test_objective_given = {1, 2};
  r.test_objective_tuned = {0.5, 1};
  r.verdict = "better";
  EXPECT_EQ(tune_report_text(r),
            "s: cv-kalman on rmse_3d@1 (3 evaluations in 1.2 s, stopped by budget)\n"
            "  process_noise                     1 -> 2.5          searched [0.01, 100] (log)\n"
            "  test (2 seeds): objective 1.5 given, 0.75 tuned; tuned against given: better\n");
  r.recorded = true;
  EXPECT_NE(tune_report_text(r).find("test (the rest of the track)"), std::string::npos);
}

// Under a radar that states each measurement's covariance, a filter takes it
// in place of its measurement_noise: the run says so once (a warning and
// metrics.json's unused_parameters), and tune refuses to tune it, naming why;
// with covariance: false it is used and tuned.
TEST(Tune, AParameterTheRunOverridesIsRefusedWithTheReason) {
  const std::string text = R"(name: radar-cov
source: {type: kinematic, model: cv, process_noise: 0.5, position: [0, 0, 1000], velocity: [30, 5, 0]}
sampling: {interval: 0.5, samples: 120}
sensor:
  radar: {site: [500, -800, 0], range_sigma: 5, azimuth_sigma: 0.3 deg, elevation_sigma: 0.3 deg,
          covariance: COV}
predictors: [{type: cv-kalman, process_noise: 1, measurement_noise: 10}]
metrics: {warmup: 20}
)";
  const auto with = [&](const std::string &cov) {
    std::string t = text;
    t.replace(t.find("COV"), 3, cov);
    return parse_scenario(t, "radar-cov.yaml");
  };
  const auto r = run_scenario(with("true"));
  ASSERT_EQ(r.predictors[0].unused.size(), 1u);
  EXPECT_EQ(r.predictors[0].unused[0].first, "measurement_noise");
  const auto &w = r.series.warnings;
  EXPECT_EQ(std::count_if(w.begin(), w.end(),
                          [](const std::string &s) {
                            return s.find("measurement_noise is unused") != std::string::npos;
                          }),
            1);
  EXPECT_EQ(metrics_json(
                with("true"), r,
                nlohmann::json::array())["predictors"][0]["unused_parameters"]["measurement_noise"],
            "the sensor states each measurement's covariance, which it took in its place");
  EXPECT_TRUE(run_scenario(with("false")).predictors[0].unused.empty());

  TuneSettings t;
  t.predictor = {"cv-kalman"};
  t.predictor.parameters.set("measurement_noise", 10.0);
  t.params = {"process_noise", "measurement_noise"};
  t.train_seeds = {1, 2};
  t.test_seeds = {3, 4};
  t.budget = 4;
  try {
    tune(with("true"), t);
    FAIL() << "measurement_noise was tuned where the radar overrides it";
  } catch (const std::invalid_argument &e) {
    EXPECT_EQ(std::string(e.what()),
              "cv-kalman: measurement_noise cannot be tuned on radar-cov: it is unused there (the "
              "sensor states each measurement's covariance, which it took in its place); tune the "
              "others, or let the sensor state no covariance (radar covariance: false)");
  }
  EXPECT_NO_THROW(tune(with("false"), t));
}

// A recorded track trains on its first floor(split n) samples and is tested
// on the rest: the given settings' training objective is the RMSE of a run
// cut at 60 of 200 samples (split 0.3), and their test objective the RMSE of
// the whole track scored from sample 60 on.
TEST(Tune, ARecordedTrackIsSplitIntoItsTrainingAndTestParts) {
  const auto dir = std::filesystem::temp_directory_path() / "chaostrack_tune_split";
  std::filesystem::create_directories(dir);
  {
    std::ofstream csv(dir / "track.csv");
    csv << "t,x,y,z\n";
    for (int k = 0; k < 200; ++k) // a curving track: every split point sees another error
      csv << 0.5 * k << ',' << 10.0 * k + 0.02 * k * k << ',' << 3.0 * std::sin(0.05 * k) * k
          << ",100\n";
  }
  const auto track = parse_scenario(R"(name: track
source: {type: csv, file: track.csv}
predictors: [{type: cv-kalman}]
metrics: {warmup: 10}
)",
                                    "track.yaml", dir);
  TuneSettings t;
  t.predictor = {"cv-kalman"};
  t.predictor.parameters.set("process_noise", 2.0);
  t.predictor.parameters.set("measurement_noise", 1.0);
  t.params = {"process_noise"};
  t.split = 0.3;
  t.budget = 3;
  const auto r = tune(track, t);
  ASSERT_TRUE(r.recorded);
  Scenario given = track;
  given.predictors = {t.predictor};
  RunOptions cut;
  cut.max_samples = 60;
  EXPECT_DOUBLE_EQ(r.evaluations.front().objective,
                   run_scenario(given, cut).predictors[0].next().against_truth.rmse_3d);
  given.metrics.options.warmup = 60;
  const auto rest = run_scenario(given).predictors[0].next().against_truth;
  ASSERT_EQ(r.test_objective_given.size(), 1u);
  EXPECT_DOUBLE_EQ(r.test_objective_given[0], rest.rmse_3d);
  EXPECT_EQ(rest.scored, 140u);
}

// The verdict follows the objective tuned, seed by seed, where the RMSE at
// its first horizon says the opposite (the case a trial met: "objective
// 34.83 given, 34.79 tuned; worse" from the RMSE).
TEST(Tune, TheVerdictIsOnTheObjectiveWhereTheRmseDisagrees) {
  TuneReport r;
  r.test_objective_given = {10, 11, 12, 13, 14, 15};
  r.test_objective_tuned = {9, 10, 11, 12, 13, 14};       // lower in every seed
  r.test_rmse_given = {5, 5.1, 5.2, 5.3, 5.4, 5.5};
  r.test_rmse_tuned = {6, 6.2, 6.1, 6.4, 6.3, 6.6};       // higher in every seed
  judge_tuned(r);
  ASSERT_TRUE(r.objective_test && r.seed_test);
  EXPECT_EQ(r.objective_test->lower, 6u);
  EXPECT_EQ(r.verdict, "better: lower in 6 of 6 seeds, higher in 0 (sign test p = 0.0312)");
  EXPECT_GT(r.seed_test->rmse_ratio, 1.0); // the RMSE's own test, beside it, says worse
  EXPECT_NE(tune_report_text(r).find("tuned against given: better: lower in 6 of 6"),
            std::string::npos)
      << tune_report_text(r);
  r.test_objective_tuned[0] = INFINITY; // a failed test run
  judge_tuned(r);
  EXPECT_EQ(r.verdict, "a test run failed: no seed test");
  EXPECT_FALSE(r.objective_test);
}
