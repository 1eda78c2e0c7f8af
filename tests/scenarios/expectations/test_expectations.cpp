// Expectations: parsing with line:column errors, judging against hand
// computations, and evaluation on a run whose errors are known in closed form.
#include "chaostrack/scenarios/expectations/expectations.hpp"
#include "chaostrack/scenarios/experiments/comparison_experiment.hpp"
#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/scenarios/run/run_outputs.hpp"
#include "chaostrack/scenarios/run/runner.hpp"
#include "chaostrack/scenarios/sweeps/sweep.hpp"

#include "test_paths.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include <cmath>
#include <tuple>

using namespace chaostrack::scenarios;

namespace {

// Noise-free straight flight at 5 m/s sampled every 0.5 s: persistence is off
// by 2.5 m h at horizon h, every sample (Horizons.PersistenceIsOffBySpeedTimesHorizon).
std::string line_scenario(const std::string &expect) {
  return R"(name: line
source: {type: kinematic, model: cv, process_noise: 0, position: [0, 0, 0], velocity: [3, 4, 0]}
sampling: {interval: 0.5, samples: 40}
predictors: [{type: persistence, calibrate: false}, {type: cv-kalman, label: cv}]
metrics: {horizons: [2]}
outputs: {plots: false, video: false}
expect:
)" + expect;
}

std::string error_of(const std::string &expect) {
  try {
    parse_scenario(line_scenario(expect), "e.yaml");
  } catch (const ScenarioError &e) {
    return e.what();
  }
  return "(no error)";
}

} // namespace

// `expect: []` says there is nothing to check: accepted, and the saved
// scenario keeps no expectation.
TEST(Expectations, AnEmptyListIsAccepted) {
  const auto sc = parse_scenario(line_scenario("  []\n"), "e.yaml");
  EXPECT_TRUE(sc.expect.empty());
  EXPECT_TRUE(parse_scenario(save_scenario(sc), "again.yaml").expect.empty());
}

TEST(Expectations, BadEntriesAreErrorsAtTheirLine) {
  // The expect list starts on line 8; each entry is on line 8.
  EXPECT_EQ(error_of("  - {predictor: imm, metric: rmse_3d, max: 1}\n"),
            "e.yaml:8:17: expect: no predictor 'imm' here; its predictors: cv, persistence (or "
            "\"*\")");
  EXPECT_EQ(error_of("  - {predictor: persistence, metric: rmse3d, max: 1}\n"),
            "e.yaml:8:38: expect: unknown metric 'rmse3d' in a scenario (did you mean "
            "'rmse_3d'?); expected one of: coverage_95, fraction_above_threshold, interval_score, "
            "mae, max_error_3d, mse, nees, r2, region_rests_on, rmse, rmse_3d, sharpness_95, "
            "step_time_mean_us, step_time_median_us, step_time_p95_us, whole_space_share");
  EXPECT_EQ(error_of("  - {predictor: cv, metric: rmse, max: 1}\n"),
            "e.yaml:8:5: expect: metric rmse is per axis: give axis (x, y, z)");
  EXPECT_EQ(error_of("  - {predictor: cv, metric: rmse, axis: w, max: 1}\n"),
            "e.yaml:8:41: expect: axis 'w' is not one of x, y, z");
  // Horizon 1 written out is the default; 0 is refused.
  EXPECT_EQ(
      parse_scenario(line_scenario("  - {predictor: cv, metric: rmse_3d, horizon: 1, max: 1}\n"),
                     "e.yaml")
          .expect.at(0)
          .horizon,
      1);
  EXPECT_EQ(error_of("  - {predictor: cv, metric: rmse_3d, horizon: 0, max: 1}\n"),
            "e.yaml:8:47: horizon = 0 is out of range [1, 10000]");
  EXPECT_EQ(error_of("  - {predictor: cv, metric: rmse_3d, horizon: 5, max: 1}\n"),
            "e.yaml:8:47: expect: horizon 5 is not scored here (metrics horizons: 2)");
  EXPECT_EQ(error_of("  - {predictor: cv, metric: rmse_3d}\n"),
            "e.yaml:8:5: an expectation needs a bound: max and/or min; max_ratio and/or "
            "min_ratio with of; rank; or not_worse_than");
  EXPECT_EQ(error_of("  - {predictor: cv, metric: rmse_3d, min: 2, max: 1}\n"),
            "e.yaml:8:43: expect: min 2 is above max 1");
  EXPECT_EQ(error_of("  - {predictor: cv, metric: rmse_3d, max: 1, sigma: 1}\n"),
            "e.yaml:8:46: unknown key 'sigma' in an expectation; expected one of: axis, horizon, "
            "max, max_ratio, metric, min, min_ratio, not_worse_than, of, p, predictor, rank");
  EXPECT_EQ(error_of("  - {predictor: cv, metric: rmse_3d, max_ratio: 0.9}\n"),
            "e.yaml:8:5: expect: a ratio needs 'of': the predictor it is a ratio to (or best)");
  EXPECT_EQ(error_of("  - {predictor: cv, metric: rmse_3d, max_ratio: 0.9, of: imm}\n"),
            "e.yaml:8:58: expect: no predictor 'imm' here; its predictors: cv, persistence (or "
            "\"*\")");
  EXPECT_EQ(error_of("  - {predictor: cv, metric: nees, rank: 1}\n"),
            "e.yaml:8:41: expect: nees cannot be ranked (lower is not better)");
  EXPECT_EQ(error_of("  - {predictor: cv, metric: rmse_3d, max: 1, rank: 1}\n"),
            "e.yaml:8:5: an expectation takes one kind of bound (min/max, a ratio, rank or "
            "not_worse_than): write one entry per bound");
  EXPECT_EQ(error_of("  - {predictor: cv, metric: rmse_3d, not_worse_than: cv, p: 1.5}\n"),
            "e.yaml:8:61: expect: p must be in (0, 1), got 1.5");
  EXPECT_EQ(error_of("  - {predictor: cv, metric: fraction_above_threshold, horizon: 2, max: 1}\n"),
            "e.yaml:8:64: expect: metric fraction_above_threshold is scored at horizon 1 only");
}

TEST(Expectations, JudgeComparesWithTheBounds) {
  Expectation e;
  e.predictor = "imm";
  e.metric = "rmse_3d";
  e.max = 1.5;
  auto o = judge(e, "s", "imm", 1.25);
  EXPECT_TRUE(o.passed);
  EXPECT_EQ(o.message, "1.25 m within max 1.5 m");
  o = judge(e, "s", "imm", 1.75);
  EXPECT_FALSE(o.passed);
  EXPECT_EQ(o.message, "1.75 m > max 1.5 m");
  e.min = 1.0;
  o = judge(e, "s", "imm", 0.5);
  EXPECT_FALSE(o.passed);
  EXPECT_EQ(o.message, "0.5 m < min 1 m");
  EXPECT_TRUE(judge(e, "s", "imm", 1.5).passed); // bounds are inclusive
  EXPECT_TRUE(judge(e, "s", "imm", 1.0).passed);
  o = judge(e, "s", "imm", std::nullopt); // nothing measured never passes
  EXPECT_FALSE(o.passed);
  EXPECT_EQ(o.message,
            "not measured (nothing scored or no covariance); expected min 1 m, max 1.5 m");
}

TEST(Expectations, RunMetricsAreJudgedPerMatchingPredictor) {
  // Persistence: 2.5 m at h 1, 5 m at h 2 (exactly, up to rounding); the CV
  // filter converges on the line, so it stays far below.
  const auto sc =
      parse_scenario(line_scenario(R"(  - {predictor: persistence, metric: rmse_3d, max: 2.5000001}
  - {predictor: persistence, metric: rmse_3d, horizon: 2, max: 4.9}
  - {predictor: "*", metric: max_error_3d, max: 10}
  - {predictor: persistence, metric: rmse, axis: y, min: 1.99999, max: 2.00001}
  - {predictor: cv-kalman, metric: nees, max: 1000}
  - {predictor: persistence, metric: coverage_95, min: 0.5}
)"),
                     "e.yaml");
  ASSERT_EQ(sc.expect.size(), 6u);
  const auto r = run_scenario(sc);
  const auto out = evaluate_expectations(sc, r);
  ASSERT_EQ(out.size(), 7u); // "*" matches both
  EXPECT_TRUE(out[0].passed) << out[0].message;
  EXPECT_NEAR(*out[0].value, 2.5, 1e-9);
  // Digits enough to tell the value from the bound.
  EXPECT_EQ(out[0].message.rfind(" within max 2.5000001 m"), out[0].message.size() - 23)
      << out[0].message;
  EXPECT_FALSE(out[1].passed);
  EXPECT_EQ(out[1].subject, "rmse_3d @h2");
  EXPECT_EQ(out[1].message, "5 m > max 4.9 m");
  EXPECT_EQ(out[2].predictor, "persistence");
  EXPECT_EQ(out[3].predictor, "cv");
  EXPECT_TRUE(out[2].passed && out[3].passed);
  EXPECT_TRUE(out[4].passed) << out[4].message; // y moves 4 m/s x 0.5 s
  EXPECT_EQ(out[4].subject, "rmse[y]");
  EXPECT_EQ(out[5].predictor, "cv"); // by type, through its label
  EXPECT_TRUE(out[5].value.has_value());
  EXPECT_FALSE(out[6].passed); // persistence states no covariance
  EXPECT_FALSE(out[6].value.has_value());
  EXPECT_FALSE(all_passed(out));
  // metrics.json carries them, and the table counts them.
  const auto j =
      metrics_json(sc, r, expectations_json(evaluate_expectations(sc, r)))["expectations"];
  ASSERT_EQ(j.size(), 7u);
  EXPECT_EQ(j[1]["message"], "5 m > max 4.9 m");
  EXPECT_EQ(j[1]["line"], 9);
  EXPECT_TRUE(j[6]["value"].is_null());
  EXPECT_NE(expectations_table(out).find("expectations: 5 passed, 2 failed of 7"),
            std::string::npos)
      << expectations_table(out);
}

TEST(Expectations, SaveAndParseGiveTheSameList) {
  const auto sc = parse_scenario(
      line_scenario(R"(  - {predictor: "*", metric: rmse_3d, horizon: 2, min: 0.5, max: 7.25}
  - {predictor: cv, metric: r2, axis: x, min: 0.99}
)"),
      "e.yaml");
  const auto again = parse_scenario(save_scenario(sc), "saved.yaml");
  EXPECT_EQ(again.expect, sc.expect);
  ASSERT_EQ(again.expect.size(), 2u);
  EXPECT_EQ(*again.expect[0].max, 7.25);
}

// Relative bounds on a noisy CV flight, where the matched CV filter is far
// better than persistence.
TEST(Expectations, RelativeBoundsCompareWithTheOtherPredictors) {
  const auto sc = parse_scenario(R"(name: noisy
source: {type: kinematic, model: cv, process_noise: 1, position: [0, 0, 0], velocity: [30, 4, 0]}
sampling: {interval: 0.2, samples: 200}
sensor: {gaussian: {sigma: 1}}
predictors: [{type: persistence, calibrate: false}, {type: cv-kalman, label: cv}]
metrics: {horizons: [2]}
outputs: {plots: false, video: false}
expect:
  - {predictor: cv, metric: rmse_3d, max_ratio: 0.5, of: persistence}
  - {predictor: persistence, metric: rmse_3d, max_ratio: 1.1, of: best}
  - {predictor: "*", metric: rmse_3d, rank: 1}
  - {predictor: persistence, metric: rmse_3d, not_worse_than: cv, p: 0.05}
  - {predictor: cv, metric: rmse_3d, horizon: 2, not_worse_than: persistence}
)",
                                 "e.yaml");
  const auto r = run_scenario(sc);
  const auto out = evaluate_expectations(sc, r);
  ASSERT_EQ(out.size(), 6u);
  // Relative bounds compare on the samples both scored (the common ones):
  // there the ratio differs from that of each one's own RMSE.
  const double cv = r.predictors[1].next().on_common->rmse_3d;
  const double persistence = r.predictors[0].next().on_common->rmse_3d;
  ASSERT_NE(r.predictors[0].next().against_truth.scored, r.predictors[0].next().on_common->scored);
  ASSERT_LT(cv, 0.5 * persistence);
  EXPECT_TRUE(out[0].passed) << out[0].message;
  EXPECT_EQ(out[0].subject, "rmse_3d / persistence");
  EXPECT_NEAR(*out[0].value, cv / persistence, 1e-12);
  EXPECT_FALSE(out[1].passed);
  EXPECT_EQ(out[1].subject, "rmse_3d / best cv");
  EXPECT_NEAR(*out[1].value, persistence / cv, 1e-9);
  EXPECT_EQ(out[2].predictor, "persistence");
  EXPECT_FALSE(out[2].passed);
  EXPECT_EQ(*out[2].value, 2);
  EXPECT_EQ(out[2].message.substr(0, 14), "2 > max 1 of 2") << out[2].message;
  EXPECT_TRUE(out[3].passed) << out[3].message; // cv ranks first
  EXPECT_FALSE(out[4].passed);
  EXPECT_EQ(out[4].message.substr(0, 42), "worse: one-sided Diebold-Mariano (HLN) p =")
      << out[4].message;
  EXPECT_TRUE(out[5].passed) << out[5].message;
  EXPECT_EQ(out[5].subject, "rmse_3d @h2 not worse than persistence");
  EXPECT_EQ(parse_scenario(save_scenario(sc), "saved.yaml").expect, sc.expect);
}

// Consistency metrics by name, at their exact boundaries: a bound equal to the
// value passes (bounds are inclusive), the next double past it fails, and each
// name reads its own number at its own horizon.
TEST(Expectations, ConsistencyBoundsAreJudgedAtTheirExactValues) {
  auto sc = parse_scenario(R"(name: noisy
source: {type: kinematic, model: cv, process_noise: 1, position: [0, 0, 0], velocity: [30, 4, 0]}
sampling: {interval: 0.2, samples: 120}
sensor: {gaussian: {sigma: 1}}
predictors: [{type: cv-kalman, label: cv}]
metrics: {warmup: 10, horizons: [5]}
outputs: {plots: false, video: false}
)",
                           "e.yaml");
  const auto r = run_scenario(sc);
  for (const int horizon : {1, 5}) {
    const auto &c = *r.predictors[0].horizons[horizon == 1 ? 0 : 1].consistency;
    for (const std::string metric : {"nees", "coverage_95"}) {
      SCOPED_TRACE(metric + " @h" + std::to_string(horizon));
      const double value = metric == "nees" ? c.nees : c.coverage_95;
      const auto outcome = [&](std::optional<double> min, std::optional<double> max) {
        Expectation e;
        e.predictor = "cv";
        e.metric = metric;
        e.horizon = horizon;
        e.min = min;
        e.max = max;
        sc.expect = {e};
        const auto out = evaluate_expectations(sc, r);
        EXPECT_EQ(out.size(), 1u);
        EXPECT_EQ(*out[0].value, value);
        return out[0].passed;
      };
      EXPECT_TRUE(outcome(std::nullopt, value));
      EXPECT_TRUE(outcome(value, std::nullopt));
      EXPECT_FALSE(outcome(std::nullopt, std::nextafter(value, 0.0)));
      EXPECT_FALSE(outcome(std::nextafter(value, 10.0), std::nullopt));
    }
  }
}

// In an experiment (the mean over the runs) and a sweep (medians over seeds)
// each consistency name reads its own number at its own horizon.
TEST(Expectations, ConsistencyNamesReadTheirOwnNumbersInExperimentsAndSweeps) {
  ComparisonReport report;
  report.name = "x";
  ComparisonRow row;
  row.name = "cv";
  row.type = "cv-kalman";
  row.axes = {"x", "y", "z"};
  for (const auto &[h, nees, coverage] :
       std::vector<std::tuple<int, double, double>>{{1, 3.1, 0.94}, {5, 3.7, 0.91}}) {
    HorizonSpread s;
    s.horizon = h;
    // The mean is judged: min, max and sd differ from it, so reading any of
    // them instead fails.
    s.nees = Spread{nees, 0.2, nees - 1, nees + 1};
    s.coverage_95 = Spread{coverage, 0.01, coverage - 0.05, coverage + 0.03};
    row.horizons.push_back(s);
  }
  report.rows.push_back(row);
  ComparisonExperiment e;
  SweepSummary summary;
  SweepCurve curve;
  curve.scenario = "s";
  curve.predictor = "cv";
  SweepPoint point;
  point.sigma = 1;
  point.runs = 5;
  for (const auto &h : row.horizons) {
    HorizonPoint p;
    p.horizon = h.horizon;
    p.nees_median = h.nees->mean;
    p.coverage_median = h.coverage_95->mean;
    point.horizons.push_back(p);
  }
  curve.points.push_back(point);
  summary.curves.push_back(curve);
  Sweep sweep;
  for (const auto &[metric, horizon, value] :
       std::vector<std::tuple<std::string, int, double>>{{"nees", 1, 3.1},
                                                         {"nees", 5, 3.7},
                                                         {"coverage_95", 1, 0.94},
                                                         {"coverage_95", 5, 0.91}}) {
    SCOPED_TRACE(metric + " @h" + std::to_string(horizon));
    Expectation x;
    x.predictor = "cv";
    x.metric = metric;
    x.horizon = horizon;
    x.max = value;
    e.expect = {x};
    sweep.expect = {x};
    const auto in_experiment = evaluate_expectations(e, report);
    const auto in_sweep = evaluate_expectations(sweep, summary);
    ASSERT_EQ(in_experiment.size(), 1u);
    ASSERT_EQ(in_sweep.size(), 1u);
    EXPECT_EQ(*in_experiment[0].value, value);
    EXPECT_EQ(*in_sweep[0].value, value);
    EXPECT_TRUE(in_experiment[0].passed && in_sweep[0].passed);
    x.max = std::nextafter(value, 0.0);
    e.expect = {x};
    sweep.expect = {x};
    EXPECT_FALSE(evaluate_expectations(e, report)[0].passed);
    EXPECT_FALSE(evaluate_expectations(sweep, summary)[0].passed);
  }
}

// not_worse_than on a comparison: the one-sided paired t test across its
// runs. The overconfident filter's errors are larger than the matched one's.
TEST(Expectations, NotWorseThanIsTestedAcrossTheRunsOfAComparison) {
  auto e = load_comparison_experiment(chaostrack::test::shipped_scenarios() / "experiments" /
                                      "consistency-cv.yaml");
  e.runs = 30;
  const auto report = run_comparison_experiment(e);
  Expectation worse;
  worse.predictor = "q-tenth";
  worse.metric = "rmse_3d";
  worse.horizon = 5;
  worse.not_worse_than = "matched";
  Expectation fine = worse;
  fine.predictor = "matched";
  fine.not_worse_than = "q-tenth";
  e.expect = {worse, fine};
  const auto out = evaluate_expectations(e, report);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_FALSE(out[0].passed);
  EXPECT_EQ(out[0].message.substr(0, 37), "worse: one-sided paired t over runs p")
      << out[0].message;
  EXPECT_TRUE(out[1].passed) << out[1].message;
  // Three runs are too few for the test: it cannot pass.
  e.runs = 3;
  const auto few = evaluate_expectations(e, run_comparison_experiment(e));
  EXPECT_FALSE(few[1].passed);
  EXPECT_EQ(few[1].message, "cannot tell: too few seeds (3 < 5)");
}

// A sweep's verdict names every swept axis of its curve: detection
// probability and delay beside outliers and dropout; two curves that differ
// only there get different names.
TEST(Expectations, ASweepVerdictNamesEverySweptAxis) {
  SweepSummary summary;
  for (const double pd : {0.9, 0.5})
    for (const double delay : {0.0, 0.5}) {
      SweepCurve curve;
      curve.scenario = "radar";
      curve.predictor = "cv";
      curve.detection_probability = pd;
      curve.delay = delay;
      SweepPoint point;
      point.sigma = 5;
      point.runs = 5;
      point.rmse_median = 10 * pd + delay;
      point.horizons.push_back(HorizonPoint{});
      point.horizons.back().rmse_median = point.rmse_median;
      curve.points.push_back(point);
      summary.curves.push_back(curve);
    }
  Sweep sweep;
  Expectation x;
  x.predictor = "cv";
  x.metric = "rmse_3d";
  x.max = 8;
  sweep.expect = {x};
  const auto out = evaluate_expectations(sweep, summary);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[0].scenario, "radar Pd=0.9 delay=0 s");
  EXPECT_EQ(out[1].scenario, "radar Pd=0.9 delay=0.5 s");
  EXPECT_EQ(out[2].scenario, "radar Pd=0.5 delay=0 s");
  EXPECT_FALSE(out[0].passed); // 9 > 8
  EXPECT_TRUE(out[2].passed);  // 5
  std::set<std::string> names;
  for (const auto &o : out)
    names.insert(o.scenario + " " + o.predictor + " " + o.subject);
  EXPECT_EQ(names.size(), 4u);
}

// The region metrics of a run read their own numbers at their own horizon:
// sharpness, the interval score, the whole-space share and the share of
// samples with a region, each bound at exactly its value.
TEST(Expectations, RegionMetricsReadTheirOwnNumbers) {
  const auto sc = parse_scenario(R"(name: regions
source: {type: kinematic, model: cv, process_noise: 0.5, seed: 3}
sampling: {interval: 0.2, samples: 200}
sensor: {gaussian: {sigma: 1.0}}
predictors: [{type: persistence}]
metrics: {horizons: [5]}
outputs: {plots: false, video: false}
)",
                                 "r.yaml");
  const auto r = run_scenario(sc);
  const auto &g = r.predictors[0].horizons[1].regions;
  ASSERT_GT(g.finite, 0u);
  ASSERT_NE(g.sharpness_95, g.interval_score);
  for (const auto &[metric, value] :
       std::vector<std::pair<std::string, double>>{{"sharpness_95", g.sharpness_95},
                                                   {"interval_score", g.interval_score},
                                                   {"whole_space_share", g.whole_space_share()},
                                                   {"region_rests_on", g.rests_on()}}) {
    SCOPED_TRACE(metric);
    auto with = sc;
    Expectation x;
    x.predictor = "persistence";
    x.metric = metric;
    x.horizon = 5;
    x.max = value;
    with.expect = {x};
    const auto out = evaluate_expectations(with, r);
    ASSERT_EQ(out.size(), 1u);
    ASSERT_TRUE(out[0].value);
    EXPECT_EQ(*out[0].value, value);
    EXPECT_TRUE(out[0].passed);
  }
}
