// The run loop, pinned end to end: whole runs whose metrics follow from a
// derivation (given in each test), so that a loop that fed the truth instead
// of the measurement, scored the wrong sample or dropped a rule would fail.
#include "chaostrack/predictor/factory.hpp"
#include "chaostrack/scenarios/experiments/comparison_experiment.hpp"
#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/scenarios/run/run_outputs.hpp"
#include "chaostrack/scenarios/run/runner.hpp"
#include "registry_fixture.hpp"
#include "test_paths.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <sstream>

using namespace chaostrack::scenarios;

namespace {

// metrics.json with no expectation judged (the expectations room judges them).
const nlohmann::json kNoExpectations = nlohmann::json::array();

// Straight level flight at 30 m/s along x, sampled every 0.2 s for 60 s.
Scenario straight_level(double sigma) {
  auto s = parse_scenario(R"(name: straight
seed: 3
source:
  type: uav3dof
  initial: {x: 0, y: 0, z: 1000, v: 30, theta: 0, psi: 0}
  maneuvers:
    - {maneuver: level, duration: 60}
predictors:
  - {type: persistence}
  - {type: cv-kalman, process_noise: 0.01, measurement_noise: 1}
)",
                          "straight.yaml");
  s.sensor.sigma = {sigma, sigma, sigma};
  s.outputs = {false, false, false, false};
  return s;
}

} // namespace

TEST(Runner, PersistenceOnStraightLevelFlightIsOffByOneStep) {
  // Noise-free: persistence predicts x(k) for x(k+1), off by v dt = 6 m
  // along x only, at every scored sample; the CV filter is exact.
  const auto r = run_scenario(straight_level(0.0));
  const auto &persistence = r.predictors[0].next().against_truth;
  EXPECT_EQ(persistence.scored, 300u); // samples 1..300 of 301
  EXPECT_NEAR(persistence.rmse_3d, 6.0, 1e-9);
  EXPECT_NEAR(persistence.max_error_3d, 6.0, 1e-9);
  EXPECT_NEAR(persistence.axes[0].rmse, 6.0, 1e-9);
  EXPECT_NEAR(persistence.axes[1].rmse, 0.0, 1e-9);
  const auto &cv = r.predictors[1].next().against_truth;
  EXPECT_EQ(cv.scored, 299u); // from its second sample on
  EXPECT_LT(cv.rmse_3d, 1e-9);
}

TEST(Runner, PersistenceUnderSensorNoiseCarriesTheNoise) {
  // sigma = 2 m: persistence's error is x(k) + n(k) - x(k+1), so along z
  // (level) it is the noise alone, RMSE_z ~ sigma, and along x RMSE_x^2 ~
  // (v dt)^2 + sigma^2. With N = 300 samples, RMSE_z has a relative sd of
  // 1/sqrt(2N) = 4 %: tolerance 4 sd. Fed the truth, RMSE_z would be 0 and
  // RMSE_x 6.
  const double sigma = 2.0, n = 300;
  const auto r = run_scenario(straight_level(sigma));
  const auto &m = r.predictors[0].next().against_truth;
  ASSERT_EQ(m.scored, 300u);
  EXPECT_NEAR(m.axes[2].rmse / sigma, 1.0, 4 / std::sqrt(2 * n));
  // x: var(e^2) = 2 sigma^4 + 4 (v dt)^2 sigma^2 per sample.
  const double mse_x = 36 + sigma * sigma;
  const double sd = std::sqrt((2 * std::pow(sigma, 4) + 4 * 36 * sigma * sigma) / n);
  EXPECT_NEAR(m.axes[0].rmse * m.axes[0].rmse, mse_x, 4 * sd);
}

// The sample count is computed in floating point and bounded before it becomes
// an int: 60 s every 1e-9 s is 6e10 samples, not an overflowed negative count.
TEST(Runner, ASampleCountBeyondTheLimitIsRefusedBeforeItOverflows) {
  auto s = straight_level(0.0);
  s.sampling.interval = 1e-9;
  try {
    run_scenario(s);
    FAIL();
  } catch (const ScenarioError &e) {
    EXPECT_STREQ(e.what(),
                 "straight: 60 s sampled every 1e-09 s makes 60000000001 samples, more than "
                 "5000000");
  }
}

TEST(Runner, NothingScoredIsNullAndADashNeverAPerfectZero) {
  // 4 samples, 10 of warmup: no prediction is scored, as the scenario allows.
  auto sc = straight_level(0.0);
  sc.metrics.options.warmup = 10;
  sc.sampling.samples = 4;
  sc.allow_unscored = true;
  const auto r = run_scenario(sc);
  ASSERT_EQ(r.predictors[0].next().against_truth.scored, 0u);
  EXPECT_TRUE(r.unscored().empty());
  ASSERT_EQ(r.series.warnings.size(), 2u); // one per predictor
  EXPECT_EQ(r.series.warnings[0],
            "persistence scored none of the 4 samples: 4 measurements on time, 0 missing, 0 "
            "dropped as late; warmup 10: its metrics are null (allow_unscored)");
  const auto j = metrics_json(sc, r, kNoExpectations);
  for (const auto &p : j["predictors"]) {
    EXPECT_EQ(p["scored"], 0);
    EXPECT_TRUE(p["rmse_3d"].is_null()) << p["rmse_3d"];
    EXPECT_TRUE(p["max_error_3d"].is_null());
    EXPECT_TRUE(p["axes"]["x"]["rmse"].is_null());
    for (const auto &h : p["horizons"]) {
      EXPECT_TRUE(h["against_truth"]["rmse_3d"].is_null());
      EXPECT_TRUE(h["against_truth"]["fraction_above_threshold"].is_null());
    }
  }
  std::ostringstream table;
  print_table(table, r);
  EXPECT_NE(table.str().find("persistence                     -          -          -"),
            std::string::npos)
      << table.str();
  // metrics.csv: the scored count 0 and empty metric cells.
  const auto dir = std::filesystem::temp_directory_path() / "chaostrack_nothing_scored";
  sc.outputs = {false, true, false, false};
  write_run_outputs(sc, r, kNoExpectations, dir);
  std::ifstream csv(dir / "metrics.csv");
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  EXPECT_EQ(row.substr(0, 47), "straight,persistence,persistence,0,,,,,,,,,,,,,") << row;
  std::filesystem::remove_all(dir);
}

// `delay: 300` meant as milliseconds reads as 300 s: in a run of 39 samples
// 0.2 s apart (7.6 s) no measurement arrives in time, and the run says why.
TEST(Runner, ALatencyLongerThanTheRunIsWarnedAsALikelyUnitMistake) {
  auto sc = straight_level(0.0);
  sc.sampling.samples = 39;
  sc.sensor.latency = LatencySpec{};
  sc.sensor.latency->delay = 300;
  const auto r = run_scenario(sc);
  const std::string expected =
      "latency delay 300 s is longer than the run (7.6 s), so no measurement arrives in time; "
      "if 300 ms was meant, write 'delay: 300 ms'";
  EXPECT_NE(std::find(r.series.warnings.begin(), r.series.warnings.end(), expected),
            r.series.warnings.end())
      << (r.series.warnings.empty() ? "no warning" : r.series.warnings[0]);
  sc.sensor.latency->delay = 0.3; // shorter than the run: no such warning
  for (const auto &w : run_scenario(sc).series.warnings)
    EXPECT_EQ(w.find("latency delay"), std::string::npos) << w;
}

// A predictor that scores nothing fails the run, saying what it was given;
// `allow_unscored` makes that a warning.
TEST(Runner, APredictorThatScoredNothingFailsTheRunWithTheReason) {
  auto sc = straight_level(0.0);
  sc.sampling.samples = 39;
  sc.sensor.latency = LatencySpec{};
  sc.sensor.latency->delay = 300; // every measurement arrives after the last step
  const auto r = run_scenario(sc);
  ASSERT_EQ(r.unscored().size(), 2u);
  EXPECT_EQ(r.unscored()[0],
            "persistence scored none of the 39 samples: 0 measurements on time, 0 missing, 0 "
            "dropped as late, 39 never delivered; warmup 0; write 'allow_unscored: true' in the "
            "scenario if that is expected");
  EXPECT_EQ(metrics_json(sc, r, kNoExpectations)["predictors"][1]["unscored"],
            r.predictors[1].unscored);
  sc.allow_unscored = true;
  const auto allowed = run_scenario(sc);
  EXPECT_TRUE(allowed.unscored().empty());
  EXPECT_FALSE(metrics_json(sc, allowed, kNoExpectations)["predictors"][0].contains("unscored"));
  // Scoring something, however little, is a verdict: a short warm-up passes.
  sc.allow_unscored = false;
  sc.sensor.latency.reset();
  sc.metrics.options.warmup = 37;
  EXPECT_TRUE(run_scenario(sc).unscored().empty());
}

TEST(Runner, PredictionsBeyondOneGibibyteAreRefusedBeforeAllocation) {
  // 5e6 samples x 10 predictors x 3 horizons x (3 + 9 + 0.25) doubles: 13.7 GiB.
  try {
    check_prediction_memory("big", 5000000, 10, 3, 3);
    FAIL() << "no error";
  } catch (const ScenarioError &e) {
    EXPECT_EQ(std::string(e.what()),
              "big: 5000000 samples x 10 predictors x 3 horizons of predictions need 13.7 GiB, "
              "more than 1 GiB: shorten the run (sampling, --samples) or score fewer predictors "
              "or horizons");
  }
  // The shipped flights: 3000 samples x 12 predictors x 3 horizons, 10.5 MiB.
  EXPECT_NO_THROW(check_prediction_memory("shipped", 3000, 12, 3, 3));
  // The bound itself: 1 GiB / (8 x 12.25) = 10956549.2 sample-predictor-horizons.
  EXPECT_NO_THROW(check_prediction_memory("edge", 10956549, 1, 1, 3));
  EXPECT_THROW(check_prediction_memory("edge", 10956550, 1, 1, 3), ScenarioError);
}

namespace {

// A noisy turn watched by a mixture and an IMM, whose weights the run records.
Scenario weighed_turn() {
  auto s = parse_scenario(R"(name: weighed
seed: 5
source:
  type: uav3dof
  initial: {x: 0, y: 0, z: 1000, v: 30, theta: 0, psi: 0}
  maneuvers:
    - {maneuver: level, duration: 10}
    - {maneuver: turn, duration: 10, bank: 30}
sensor: {gaussian: {sigma: 1.0}, dropout: {probability: 0.05, burst: 2}}
predictors:
  - {type: persistence}
  - {type: mixture, members: [{type: cv-kalman}, {type: persistence}]}
  - {type: imm}
)",
                          "weighed.yaml");
  s.outputs = {false, false, false, false};
  return s;
}

} // namespace

// Row k of a predictor's component weights is what it stated after the step
// on sample k: the same predictor built alone from the resolved spec and fed
// the run's measurements states the same weights, bit for bit, and they sum
// to 1. A predictor without components has none.
TEST(Runner, ComponentWeightsAreRecordedAfterEachStep) {
  const auto r = run_scenario(weighed_turn());
  ASSERT_EQ(r.predictors.size(), 3u);
  EXPECT_FALSE(r.predictors[0].has_components());
  EXPECT_EQ(r.predictors[0].component_weights.cols(), 0);
  const auto &s = r.series;
  for (std::size_t p : {1u, 2u}) {
    const auto &run = r.predictors[p];
    auto alone =
        chaostrack::predictor::predictor_registry().build(r.resolved.predictors[p], 3).predictor;
    chaostrack::predictor::RunInfo info;
    info.interval = s.t[1] - s.t[0];
    info.axes = s.axes;
    alone->prepare(info);
    ASSERT_EQ(run.component_labels, alone->component_labels());
    ASSERT_EQ(run.component_weights.rows(), static_cast<Eigen::Index>(s.size()));
    std::size_t valid = 0;
    for (std::size_t k = 0; k + 1 < s.size(); ++k) {
      alone->step(s.t[k], s.measured.row(k).transpose(), s.measured_valid[k], s.t[k + 1]);
      const Eigen::VectorXd *w = alone->component_weights();
      ASSERT_EQ(run.component_weights_valid[k], w != nullptr) << run.name << " sample " << k;
      if (!w)
        continue;
      ++valid;
      EXPECT_EQ(run.component_weights.row(static_cast<Eigen::Index>(k)), w->transpose())
          << run.name << " sample " << k;
      EXPECT_NEAR(w->sum(), 1.0, 1e-12);
    }
    EXPECT_GT(valid, s.size() - 5) << run.name;
  }
  EXPECT_EQ(r.predictors[1].component_labels,
            (std::vector<std::string>{"cv-kalman", "persistence"}));
  EXPECT_EQ(r.predictors[2].component_labels, (std::vector<std::string>{"cv", "ct"}));
}

// weights.csv holds every recorded weight, one row per sample, predictor
// and component, and metrics.json names the components.
TEST(Runner, WeightsCsvHoldsEveryRecordedWeight) {
  auto sc = weighed_turn();
  sc.outputs.trajectory_csv = true;
  const auto r = run_scenario(sc);
  const auto dir = std::filesystem::temp_directory_path() / "chaostrack-weights-csv";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  write_run_outputs(sc, r, kNoExpectations, dir);
  std::ifstream in(dir / "weights.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t,predictor_index,predictor,component,weight");
  std::map<std::pair<std::size_t, std::string>, std::vector<double>> read;
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    std::stringstream cells(line);
    std::string t, index, name, component, weight;
    std::getline(cells, t, ',');
    std::getline(cells, index, ',');
    std::getline(cells, name, ',');
    std::getline(cells, component, ',');
    std::getline(cells, weight, ',');
    read[{std::stoul(index), component}].push_back(std::stod(weight));
    EXPECT_EQ(name, r.predictors[std::stoul(index)].name);
    ++rows;
  }
  std::size_t expected = 0;
  for (std::size_t p = 0; p < r.predictors.size(); ++p) {
    const auto &run = r.predictors[p];
    for (std::size_t c = 0; c < run.component_labels.size(); ++c) {
      const auto &values = read[{p, run.component_labels[c]}];
      std::size_t i = 0;
      for (std::size_t k = 0; k < r.series.size(); ++k)
        if (run.component_weights_valid[k]) {
          ASSERT_LT(i, values.size());
          EXPECT_EQ(values[i++], run.component_weights(static_cast<Eigen::Index>(k),
                                                       static_cast<Eigen::Index>(c)));
        }
      EXPECT_EQ(i, values.size());
      expected += i;
    }
  }
  EXPECT_EQ(rows, expected);
  EXPECT_GT(rows, 3 * r.series.size());
  std::ifstream metrics(dir / "metrics.json");
  const auto j = nlohmann::json::parse(metrics);
  EXPECT_FALSE(j["predictors"][0].contains("components"));
  EXPECT_EQ(j["predictors"][2]["components"], nlohmann::json::array({"cv", "ct"}));
  std::filesystem::remove_all(dir);
}

// A suite's summary.csv: each run's metrics.csv in the order given, under the
// first one's header, and the expectations given are what metrics.json holds.
TEST(Runner, TheSuiteSummaryJoinsEachRunsMetricsUnderOneHeader) {
  const auto root = std::filesystem::temp_directory_path() / "chaostrack-suite-summary";
  std::filesystem::remove_all(root);
  for (const char *name : {"b", "a"})
    std::filesystem::create_directories(root / name);
  std::ofstream(root / "b" / "metrics.csv") << "scenario,rmse\nb,1\nb,2\n";
  std::ofstream(root / "a" / "metrics.csv") << "scenario,rmse\na,3\n";
  write_suite_summary(root / "summary.csv", {root / "b", root / "a"});
  std::ifstream in(root / "summary.csv");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "scenario,rmse\nb,1\nb,2\na,3\n");

  const auto sc = straight_level(0.0);
  const auto r = run_scenario(sc);
  const auto given = nlohmann::json::array({{{"passed", true}, {"line", 7}}});
  EXPECT_EQ(metrics_json(sc, r, given)["expectations"], given);
  std::filesystem::remove_all(root);
}

// The delivery order of late measurements. Samples 0.2 s apart; sample 4 not measured.
TEST(Delivery, LateMeasurementsReachTheStepAfterTheirArrivalInArrivalOrder) {
  Series s;
  s.axes = {"x"};
  for (int k = 0; k < 10; ++k)
    s.t.push_back(0.2 * k);
  s.measured_valid.assign(10, true);
  s.measured_valid[4] = false;
  // Sample 1 at 0.65 s and 3 at 0.61 s both reach step 4 (0.8 s), 3 first;
  // 6 and 7 tie at 1.5 s (step 8), the one taken first first; 8 arrives after
  // the last step (8, 1.6 s); 5 at exactly its own time is on time.
  s.arrival = {0.0, 0.65, 0.45, 0.61, 0.9, 1.0, 1.5, 1.5, 2.5, 1.8};
  const auto d = delivery(s);
  const std::vector<std::vector<std::size_t>> late = {{}, {}, {}, {2},    {3, 1},
                                                      {}, {}, {}, {6, 7}, {}};
  EXPECT_EQ(d.late, late);
  const std::vector<bool> on_time = {true, false, false, false, false,
                                     true, false, false, false, true};
  EXPECT_EQ(d.on_time, on_time);
  EXPECT_EQ(d.late_samples, 3); // sample 1 at step 4
  EXPECT_EQ(d.undelivered, 0u);
  // Without latency every measured sample is on time and nothing is late.
  s.arrival = s.t;
  const auto in_order = delivery(s);
  for (int k = 0; k < 10; ++k) {
    EXPECT_EQ(in_order.on_time[k], k != 4);
    EXPECT_TRUE(in_order.late[k].empty());
  }
}

// A constant 0.6 s delay on the 0.2 s grid: at step k the newest measurement
// is sample k - 3, so persistence predicts x(k - 3) for x(k + 1), 4 steps of
// 6 m behind: 24 m at every sample it scores (from sample 4). The CV filter,
// re-filtered with each late sample, is still exact on a straight line.
TEST(Runner, AConstantDelayPutsPersistenceFourStepsBehind) {
  auto sc = straight_level(0.0);
  sc.sensor.latency = LatencySpec{0.6, 0.0, "uniform", std::nullopt};
  const auto r = run_scenario(sc);
  ASSERT_TRUE(r.series.late);
  const auto &persistence = r.predictors[0];
  EXPECT_EQ(persistence.next().against_truth.scored, 297u);
  EXPECT_NEAR(persistence.next().against_truth.rmse_3d, 24.0, 1e-9);
  EXPECT_NEAR(persistence.next().against_truth.max_error_3d, 24.0, 1e-9);
  // Samples 0..296: 297 arrives with step 300, after the last (299).
  EXPECT_EQ(persistence.counters.at("late_inserted")[0], 297);
  EXPECT_EQ(persistence.counters.at("late_dropped")[0], 0);
  const auto &cv = r.predictors[1];
  EXPECT_LT(cv.next().against_truth.rmse_3d, 1e-6);
  EXPECT_EQ(cv.counters.at("late_inserted")[0], 297);
}

// A radar 5 km off the track: the converted noise is far from isotropic; a
// CV filter given each measurement's converted covariance is consistent
// (NEES of the next-sample prediction near 3) where one assuming 1 m
// isotropic noise is not.
TEST(Runner, RadarCovarianceKeepsAKalmanFilterConsistent) {
  auto sc = straight_level(0.0);
  RadarSpec radar;
  radar.site = {0, 5000, 0};
  radar.range_sigma = 3;
  radar.azimuth_sigma = 0.2; // deg: 17 m across at 5 km
  radar.elevation_sigma = 0.1;
  radar.covariance = true;
  sc.sensor.radar = radar;
  sc.predictors = {{"cv-kalman", "", {}}};
  sc.predictors[0].parameters.set("process_noise", 0.01);
  sc.predictors[0].parameters.set("measurement_noise", 1.0);
  const auto given = run_scenario(sc);
  ASSERT_TRUE(given.predictors[0].next().consistency);
  const double nees = given.predictors[0].next().consistency->nees;
  EXPECT_GT(nees, 1.5);
  EXPECT_LT(nees, 6.0);
  // Late (0.4-0.6 s, out of order): each late measurement keeps its own
  // covariance through the re-filtering, and the filter stays consistent.
  sc.sensor.latency = LatencySpec{0.4, 0.2, "uniform", std::nullopt};
  const auto late = run_scenario(sc);
  const double late_nees = late.predictors[0].next().consistency->nees;
  EXPECT_GT(late_nees, 1.5);
  EXPECT_LT(late_nees, 6.0);
  sc.sensor.latency.reset();
  sc.sensor.radar->covariance = false;
  const auto assumed = run_scenario(sc);
  EXPECT_GT(assumed.predictors[0].next().consistency->nees, 5 * nees);
  std::cout << "NEES: given " << nees << ", given and late " << late_nees << ", assumed 1 m "
            << assumed.predictors[0].next().consistency->nees << "\n";
}

// calibrate: absent, a predictor without a covariance gets a calibrated
// region scored against the measurement; one with its own keeps it unless
// asked; false gives none. The settings are read, saved and refused as said.
TEST(Calibration, OnWhereAPredictorStatesNoneAndAsAsked) {
  const auto sc = parse_scenario(R"(name: calibrated
source: {type: kinematic, model: cv, process_noise: 0.5, seed: 3}
sampling: {interval: 0.2, samples: 200}
sensor: {gaussian: {sigma: 1.0}}
predictors:
  - {type: persistence}
  - {type: persistence, label: off, calibrate: false}
  - {type: cv-kalman}
  - {type: cv-kalman, label: replaced, calibrate: {coverage: 0.9, window: 50, method: agaci}}
metrics: {horizons: [5]}
outputs: {plots: false, video: false}
)",
                                 "c.yaml");
  EXPECT_EQ(sc.predictors[3].calibrate.mode, chaostrack::predictor::CalibrationSpec::Mode::always);
  EXPECT_EQ(sc.predictors[3].calibrate.coverage, 0.9);
  EXPECT_EQ(sc.predictors[3].calibrate.window, 50);
  EXPECT_EQ(sc.predictors[3].calibrate.method, "agaci");
  EXPECT_EQ(parse_scenario(save_scenario(sc), "again.yaml").predictors, sc.predictors);
  const auto r = run_scenario(sc);
  for (std::size_t h = 0; h < 2; ++h) {
    const auto &calibrated = r.predictors[0].horizons[h], &off = r.predictors[1].horizons[h],
               &own = r.predictors[2].horizons[h], &replaced = r.predictors[3].horizons[h];
    for (const auto *c : {&calibrated, &replaced}) { // calibrated from their 20th error on
      EXPECT_FALSE(c->consistency);
      ASSERT_TRUE(c->calibrated_consistency);
      EXPECT_EQ(c->regions.own, 0u);
      // None until 19 errors at that horizon are known, then every one.
      EXPECT_LE(c->regions.calibrated, c->regions.of);
      EXPECT_GE(c->regions.calibrated, c->regions.of - (19 + c->horizon)) << c->horizon;
    }
    EXPECT_EQ(off.regions.with_region(), 0u);
    ASSERT_TRUE(own.consistency); // the filter's own, trusted throughout
    EXPECT_EQ(own.consistency_against, "the truth");
    EXPECT_EQ(own.regions.own, own.regions.of);
    EXPECT_FALSE(own.calibrated_consistency);
  }
  const auto json = metrics_json(sc, r, kNoExpectations);
  EXPECT_EQ(json["predictors"][3]["calibrate"]["mode"], "always");
  EXPECT_EQ(json["predictors"][0]["calibrate"]["mode"], "automatic");
  EXPECT_EQ(json["predictors"][0]["horizons"][1]["consistency"]["calibrated"]["against"],
            "the measurement (calibrated region)");
  EXPECT_TRUE(json["predictors"][0]["horizons"][1]["consistency"]["nees"].is_null());

  const auto error_of = [](const std::string &calibrate) {
    try {
      parse_scenario("name: c\nsource: {type: kinematic}\npredictors:\n  - {type: persistence, "
                     "calibrate: " +
                         calibrate + "}\n",
                     "c.yaml");
    } catch (const ScenarioError &e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(error_of("{coverage: 1.5}"), "c.yaml:4:47: coverage = 1.5 is out of range (0, 1)");
  EXPECT_EQ(error_of("{window: 3}"), "c.yaml:4:45: window = 3 is out of range [10, 1000000]");
  EXPECT_EQ(error_of("maybe"),
            "c.yaml:4:36: calibrate is true, false or a map {coverage, window, method, gamma}");
  EXPECT_NE(error_of("{gama: 0.1}").find("did you mean 'gamma'"), std::string::npos)
      << error_of("{gama: 0.1}");
}

// ACI at gamma 0.1 goes to the whole space after each miss: those regions
// are counted apart (the whole-space share, flagged above 1 %), covered by
// definition, and kept out of sharpness and the score; counted here from the
// rows' sources and the measurements, independently of the summary.
TEST(Calibration, WholeSpaceRegionsAreCountedApartAndFlagged) {
  const auto sc = parse_scenario(R"(name: whole
source: {type: kinematic, model: cv, process_noise: 0.5, seed: 3}
sampling: {interval: 0.2, samples: 300}
sensor: {gaussian: {sigma: 1.0}}
predictors: [{type: persistence, calibrate: {method: aci, gamma: 0.1}}]
metrics: {horizons: [5]}
outputs: {plots: false, video: false}
)",
                                 "w.yaml");
  const auto r = run_scenario(sc);
  for (const auto &h : r.predictors[0].horizons) {
    SCOPED_TRACE(h.horizon);
    std::size_t whole = 0, whole_measured = 0, finite = 0;
    for (std::size_t k = static_cast<std::size_t>(h.first_scored); k < h.predicted.size(); ++k) {
      if (!h.predicted[k] || !r.series.truth_valid[k] || !h.covariance_valid[k])
        continue;
      const auto source = h.region_source[k];
      if (source == chaostrack::predictor::RegionSource::whole_space) {
        ++whole;
        whole_measured += r.series.measured_valid[k];
      } else if (source == chaostrack::predictor::RegionSource::calibrated) {
        finite += r.series.measured_valid[k];
      }
    }
    const auto &g = h.regions;
    ASSERT_GT(whole, 0u);
    EXPECT_EQ(g.whole_space, whole);
    EXPECT_EQ(g.finite, finite);
    ASSERT_TRUE(h.calibrated_consistency);
    EXPECT_EQ(h.calibrated_consistency->scored, finite);
    EXPECT_EQ(g.scored, finite + whole_measured);
    EXPECT_EQ(g.covered, static_cast<std::size_t>(std::lround(
                             h.calibrated_consistency->coverage_95 * static_cast<double>(finite))) +
                             whole_measured);
    EXPECT_DOUBLE_EQ(g.whole_space_share(), double(whole) / double(g.with_region()));
    EXPECT_TRUE(g.uninformative());
    const auto json = metrics_json(sc, r, kNoExpectations);
    const auto &flags =
        json["predictors"][0]["horizons"][h.horizon == 1 ? 0 : 1]["consistency"]["flags"];
    EXPECT_NE(flags.dump().find("uninformative"), std::string::npos) << flags.dump();
  }
}

TEST(Runner, ReorderingThePredictorsChangesNoMetric) {
  // The shipped paper case, shortened: its seeded predictors (the LSTM,
  // OTP-SSCT's swarm) draw by name, so the list reversed gives every
  // predictor's metrics bit for bit (by place, the two seeded ones swapped
  // their seeds).
  Scenario s = load_scenario(chaostrack::test::shipped_scenarios() / "paper-uav.yaml");
  s.sampling.samples = 70;
  s.outputs = {false, false, false, false};
  // Its seeded predictors (the LSTM, OTP-SSCT) between deterministic ones.
  std::vector<chaostrack::predictor::PredictorSpec> kept;
  for (const auto &p : s.predictors)
    if (p.type == "persistence" || p.type == "lstm" || p.type == "otp-ssct" || p.type == "imm")
      kept.push_back(p);
  ASSERT_EQ(kept.size(), 4u);
  s.predictors = kept;
  Scenario reversed = s;
  std::reverse(reversed.predictors.begin(), reversed.predictors.end());
  const auto a = run_scenario(s), b = run_scenario(reversed);
  ASSERT_EQ(a.predictors.size(), b.predictors.size());
  const std::size_t n = a.predictors.size();
  for (std::size_t i = 0; i < n; ++i) {
    const auto &p = a.predictors[i], &q = b.predictors[n - 1 - i];
    ASSERT_EQ(p.name, q.name);
    EXPECT_EQ(p.parameters.number("seed", -1), q.parameters.number("seed", -1)) << p.name;
    for (std::size_t h = 0; h < p.horizons.size(); ++h)
      EXPECT_EQ(p.horizons[h].against_truth.rmse_3d, q.horizons[h].against_truth.rmse_3d)
          << p.name << " at horizon " << p.horizons[h].horizon;
  }
}

namespace {
// Persistence that abstains on every fifth step: 20 % of the samples.
class AbstainsEveryFifth : public chaostrack::predictor::ScalarPredictor {
public:
  std::optional<double> step(double, std::optional<double> value, double) override {
    if (value)
      last_ = *value;
    if (++steps_ % 5 == 0 || !last_)
      return std::nullopt;
    return last_;
  }

private:
  std::optional<double> last_;
  long steps_ = 0;
};
class CommonSamples : public chaostrack::test::RestoresGlobalRegistry {};
} // namespace

TEST_F(CommonSamples, EveryPredictorIsScoredWhereAllScoredWithItsOwnCountBeside) {
  chaostrack::predictor::register_predictor_type(
      "test-abstains", {}, chaostrack::predictor::ScalarFactory([](const auto &, int) {
        return std::make_unique<AbstainsEveryFifth>();
      }));
  Scenario s = straight_level(0.5);
  s.predictors = {{"persistence", "", {}}, {"test-abstains", "", {}}};
  const auto r = run_scenario(s);
  const auto &persistence = r.predictors[0].next(), &abstains = r.predictors[1].next();
  // By hand: the rows the abstainer scored are the common ones, and
  // persistence's RMSE there is the root mean of its squared errors on them.
  ASSERT_EQ(r.common.size(), r.horizons.size());
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < r.common[0].size(); ++k) {
    const bool both =
        static_cast<int>(k) >= std::max(persistence.first_scored, abstains.first_scored) &&
        r.series.truth_valid[k] && persistence.predicted[k] && abstains.predicted[k];
    ASSERT_EQ(r.common[0][k], both) << "row " << k;
    if (both) {
      sum += (persistence.prediction.row(k) - r.series.truth.row(k)).squaredNorm();
      ++n;
    }
  }
  EXPECT_EQ(r.common_count(0), n);
  EXPECT_EQ(abstains.against_truth.scored, n);
  EXPECT_NEAR(static_cast<double>(n) / static_cast<double>(persistence.against_truth.scored), 0.8,
              0.01);
  ASSERT_TRUE(persistence.on_common.has_value());
  EXPECT_EQ(persistence.on_common->scored, n);
  EXPECT_NEAR(persistence.on_common->rmse_3d, std::sqrt(sum / static_cast<double>(n)), 1e-12);
  EXPECT_NE(persistence.on_common->rmse_3d, persistence.against_truth.rmse_3d);
  // The printed horizon table says it is on the common samples, and how many.
  std::ostringstream printed;
  print_table(printed, r);
  EXPECT_NE(printed.str().find(fmt::format("on the samples every predictor scored ({} of {}", n,
                                           persistence.against_truth.scored)),
            std::string::npos)
      << printed.str();
  // A comparison's table: on the common samples, each predictor's own count
  // and share beside it.
  ComparisonExperiment e;
  e.name = "abstaining";
  e.scenario = s;
  e.runs = 2;
  const auto report = run_comparison_experiment(e, 1);
  EXPECT_EQ(report.rows[0].rmse_3d.mean, persistence.on_common->rmse_3d);
  EXPECT_EQ(report.rows[0].scored, static_cast<double>(persistence.against_truth.scored));
  EXPECT_EQ(report.rows[1].scored, static_cast<double>(n));
  const std::string md = comparison_markdown(report);
  EXPECT_NE(md.find(fmt::format("| persistence | {} (100 %) |", persistence.against_truth.scored)),
            std::string::npos)
      << md;
  EXPECT_NE(md.find(fmt::format("| test-abstains | {} (80 %) |", n)), std::string::npos) << md;
}
