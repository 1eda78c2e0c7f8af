// Horizons through the run loop: alignment by hand, the consistency of the
// matched Kalman filter on its own model (Bar-Shalom 5.4: Monte Carlo runs),
// the horizons' YAML, and the files they add.
#include "chaostrack/metrics/consistency.hpp"
#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/scenarios/run/run_outputs.hpp"
#include "chaostrack/scenarios/run/runner.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace chaostrack::scenarios;
namespace fs = std::filesystem;

namespace {

std::string error_of(const std::string &yaml) {
  try {
    parse_scenario(yaml, "s.yaml");
  } catch (const ScenarioError &e) {
    return e.what();
  }
  return "(no error)";
}

// CV truth with process noise q, 1 m sensor noise, 0.2 s samples.
Scenario kinematic(double q, const std::string &predictors, int samples = 300) {
  return parse_scenario(R"(name: kin
source: {type: kinematic, model: cv, process_noise: )" +
                            std::to_string(q) +
                            R"(, position: [0, 0, 1000], velocity: [30, 5, 0]}
sampling: {interval: 0.2, samples: )" +
                            std::to_string(samples) + R"(}
sensor: {gaussian: {sigma: 1.0}}
predictors: )" + predictors +
                            R"(
metrics: {warmup: 50, horizons: [5, 25]}
outputs: {plots: false, video: false}
)",
                        "kin.yaml");
}

// Noise-free straight flight at v: persistence h samples ahead is off by v h dt.
TEST(Horizons, PersistenceIsOffBySpeedTimesHorizon) {
  auto sc = parse_scenario(R"(name: line
source: {type: kinematic, model: cv, process_noise: 0, position: [0, 0, 0], velocity: [3, 4, 0]}
sampling: {interval: 0.5, samples: 40}
predictors: [{type: persistence, calibrate: false}]
metrics: {horizons: [2, 7]}
)",
                           "line.yaml");
  const auto r = run_scenario(sc);
  ASSERT_EQ(r.horizons, (std::vector<int>{1, 2, 7}));
  const auto &p = r.predictors[0];
  for (const auto &h : p.horizons) {
    SCOPED_TRACE("h " + std::to_string(h.horizon));
    EXPECT_EQ(h.against_truth.scored, static_cast<std::size_t>(40 - h.horizon));
    EXPECT_NEAR(h.against_truth.rmse_3d, 5.0 * 0.5 * h.horizon, 1e-9);
    for (int k = h.horizon; k < 40; ++k) // made after sample k - h: that sample's value
      EXPECT_EQ(h.prediction.row(k), r.series.truth.row(k - h.horizon)) << "k = " << k;
    EXPECT_FALSE(h.consistency.has_value()); // no covariance of its own, none calibrated
  }
}

// A long horizon scores no forecast issued before the first scored 1-step
// prediction: with warmup 50, the 25-step forecasts count from the one made
// after sample 49 (of sample 74), not from those made after samples 25-48.
TEST(Horizons, ALongHorizonScoresNoForecastIssuedBeforeTheWarmUp) {
  const auto r = run_scenario(kinematic(1.0, "[{type: cv-kalman}]", 120));
  const auto &p = r.predictors[0];
  ASSERT_TRUE(p.next().predicted[50]);
  EXPECT_EQ(p.horizons[0].first_scored, 50);
  EXPECT_EQ(p.horizons[1].first_scored, 54);
  EXPECT_EQ(p.horizons[2].first_scored, 74);
  const auto &h = p.horizons[2];
  ASSERT_TRUE(h.predicted[60]); // predicted, not scored
  double sum = 0;
  for (int k = 74; k < 120; ++k)
    sum += (h.prediction.row(k) - r.series.truth.row(k)).squaredNorm();
  EXPECT_EQ(h.against_truth.scored, 46u);
  EXPECT_NEAR(h.against_truth.rmse_3d, std::sqrt(sum / 46), 1e-12);
  ASSERT_TRUE(h.consistency);
  EXPECT_EQ(h.consistency->scored, 46u);
}

// Horizons leave the next sample's path alone: the one-step predictions of a
// run with horizons are those of a run without, bit for bit.
TEST(Horizons, DoNotChangeTheOneStepPredictions) {
  auto sc = kinematic(1.0, "[{type: cv-kalman}, {type: imm}, {type: otp-ssct}, {type: krls}]", 90);
  const auto with = run_scenario(sc);
  sc.metrics.horizons = {1};
  const auto without = run_scenario(sc);
  ASSERT_EQ(with.predictors.size(), without.predictors.size());
  for (std::size_t p = 0; p < with.predictors.size(); ++p) {
    const auto &a = with.predictors[p].next(), &b = without.predictors[p].next();
    EXPECT_EQ(a.predicted, b.predicted) << with.predictors[p].name;
    EXPECT_TRUE((a.prediction.array() == b.prediction.array()).all()) << with.predictors[p].name;
    EXPECT_EQ(without.predictors[p].horizons.size(), 1u);
  }
}

// The matched CV Kalman filter on its own model is consistent: over 50 seeded
// runs, the average NEES at sample times 50 apart (farther than the filter's
// memory and the longest horizon, so independent) lies inside its 95 %
// chi-square interval at horizons 1, 5 and 25, and about 95 % of the truths
// lie inside the predicted 95 % ellipsoid. With 10 times too little process
// noise the filter is overconfident: its average NEES lies above the interval.
TEST(Horizons, MatchedKalmanIsConsistentAndAnOverconfidentOneIsNot) {
  // Their own covariances as stated (calibrate: false: never corrected).
  const auto sc = kinematic(1.0, R"([{type: cv-kalman, process_noise: 1.0, measurement_noise: 1.0,
             calibrate: false}, {type: cv-kalman, process_noise: 0.1, measurement_noise: 1.0,
             calibrate: false}])");
  const std::vector<int> times = {100, 150, 200, 250, 299};
  constexpr int kRuns = 50;
  // [predictor][horizon]: the sum of NEES at `times`, truths inside, rows scored.
  double sum[2][3] = {}, inside[2][3] = {}, scored[2][3] = {};
  const double radius2 = chaostrack::metrics::ellipsoid_radius_squared(3);
  for (int run = 0; run < kRuns; ++run) {
    RunOptions o;
    o.seed = 1000 + run;
    const auto r = run_scenario(sc, o);
    for (int p = 0; p < 2; ++p)
      for (int i = 0; i < 3; ++i) {
        const auto &h = r.predictors[p].horizons[i];
        const auto nees = chaostrack::metrics::nees_per_sample(
            h.prediction, h.predicted, h.covariance, h.covariance_valid, r.series.truth,
            r.series.truth_valid, 50);
        for (int k : times) {
          ASSERT_FALSE(std::isnan(nees[k])) << "run " << run << " sample " << k;
          sum[p][i] += nees[k];
        }
        for (double q : nees)
          if (!std::isnan(q)) {
            inside[p][i] += q <= radius2;
            ++scored[p][i];
          }
      }
  }
  const auto [lo, hi] = chaostrack::metrics::nees_interval(kRuns * times.size(), 3);
  const char *horizon[] = {"1", "5", "25"};
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(std::string("horizon ") + horizon[i]);
    const double matched = sum[0][i] / (kRuns * times.size());
    const double small = sum[1][i] / (kRuns * times.size());
    EXPECT_GE(matched, lo);
    EXPECT_LE(matched, hi);
    EXPECT_GT(small, hi);
    const double coverage = inside[0][i] / scored[0][i];
    EXPECT_GE(coverage, 0.93);
    EXPECT_LE(coverage, 0.97);
    EXPECT_LT(inside[1][i] / scored[1][i], 0.9);
    RecordProperty(std::string("anees_h") + horizon[i],
                   std::to_string(matched) + " in [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "], q/10: " + std::to_string(small) + ", coverage " +
                       std::to_string(coverage));
  }
}

// One run's interval counts its samples as N / tau (the NEES series'
// autocorrelation time): the matched filter's mean NEES lies inside it in
// most seeds (with N itself: 4 of 10 at h = 1), the overconfident one's never.
TEST(Horizons, OneRunsIntervalAllowsForErrorsCorrelatedInTime) {
  // Their own covariances as stated (calibrate: false: never corrected).
  const auto sc = kinematic(1.0, R"([{type: cv-kalman, process_noise: 1.0, measurement_noise: 1.0,
             calibrate: false}, {type: cv-kalman, process_noise: 0.1, measurement_noise: 1.0,
             calibrate: false}])");
  constexpr int kRuns = 40;
  int inside[2][3] = {};
  for (int run = 0; run < kRuns; ++run) {
    RunOptions o;
    o.seed = 2000 + run;
    const auto r = run_scenario(sc, o);
    for (int p = 0; p < 2; ++p)
      for (int i = 0; i < 3; ++i) {
        const auto &c = *r.predictors[p].horizons[i].consistency;
        ASSERT_GT(c.autocorrelation_time, i == 0 ? 1.0 : 2.0) << "run " << run << " h " << i;
        EXPECT_NEAR(c.effective_samples, c.scored / c.autocorrelation_time, 1e-9);
        inside[p][i] += c.nees >= c.nees_lower && c.nees <= c.nees_upper;
      }
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_GE(inside[0][i], 33) << "horizon index " << i; // 95 %: 38 expected, sd 1.4
    EXPECT_EQ(inside[1][i], 0) << "horizon index " << i;
  }
}

// The printed consistency table keeps 22 characters of a name, then the horizon.
TEST(Horizons, TheConsistencyTableKeepsTwentyTwoCharactersOfAName) {
  const auto r =
      run_scenario(kinematic(1.0, "[{type: cv-kalman, label: abcdefghijklmnopqrstuvwxyz}]", 80));
  std::ostringstream table;
  print_table(table, r);
  EXPECT_NE(table.str().find("  abcdefghijklmnopqrstuv       1 "), std::string::npos)
      << table.str();
}

TEST(Horizons, SecondsRoundToSamplesAndTheResolvedScenarioListsSamples) {
  auto sc = kinematic(1.0, "[{type: cv-kalman}]", 40);
  sc.metrics.horizons = {1};
  sc.metrics.horizons_s = {1.0, 0.3, 5.0}; // 5, 1.5 -> 2 (ties up), 25 samples of 0.2 s
  const auto r = run_scenario(sc);
  EXPECT_EQ(r.horizons, (std::vector<int>{1, 2, 5, 25}));
  EXPECT_EQ(r.resolved.metrics.horizons, (std::vector<int>{2, 5, 25}));
  EXPECT_TRUE(r.resolved.metrics.horizons_s.empty());
  const auto again = parse_scenario(save_scenario(r.resolved), "again.yaml");
  EXPECT_EQ(again.metrics.horizons, (std::vector<int>{2, 5, 25}));
  const auto seconds = parse_scenario(save_scenario(sc), "s.yaml");
  EXPECT_EQ(seconds.metrics.horizons_s, (std::vector<double>{1.0, 0.3, 5.0}));
  EXPECT_EQ(scored_horizons(sc.metrics, 0.2), r.horizons);
}

TEST(Horizons, BadListsAreRefusedAtTheirLineAndColumn) {
  const std::string head = "name: t\nsource: {type: kinematic}\nmetrics: ";
  EXPECT_EQ(error_of(head + "{horizons: [1, 5], horizons_s: [1]}\n"),
            "s.yaml:3:41: give metrics horizons (samples) or horizons_s (seconds), not both");
  EXPECT_EQ(error_of(head + "{horizons: [0]}\n"),
            "s.yaml:3:22: a horizon must be a whole number of samples in [1, 10000], got 0");
  EXPECT_EQ(error_of(head + "{horizons: [2.5]}\n"),
            "s.yaml:3:22: a horizon must be a whole number, got '2.5'");
  EXPECT_EQ(error_of(head + "{horizons: []}\n"),
            "s.yaml:3:21: metrics horizons needs 1 to 128 entries, got 0");
  EXPECT_EQ(error_of(head + "{horizons_s: [-1]}\n"),
            "s.yaml:3:24: a horizon in seconds must be in (0, 1e7], got -1");
  EXPECT_EQ(error_of(head + "{horizons: 5}\n"), "s.yaml:3:21: metrics horizons must be a list");
  std::string many = "[1";
  for (int h = 2; h <= 129; ++h)
    many += ", " + std::to_string(h);
  EXPECT_EQ(error_of(head + "{horizons: " + many + "]}\n"),
            "s.yaml:3:21: metrics horizons needs 1 to 128 entries, got 129");
}

TEST(Horizons, MoreThanSixteenAreScoredEachOnItsOwn) {
  // 40 horizons (a researcher's every-step curve): each scored, persistence
  // on a straight line at 3 m per sample off by exactly 3 h m at horizon h.
  std::string list = "[1";
  for (int h = 2; h <= 40; ++h)
    list += ", " + std::to_string(h);
  const auto sc = parse_scenario(
      "name: t\nsource: {type: kinematic, model: cv, process_noise: 0, position: [0, 0, 0], "
      "velocity: [3, 0, 0]}\nsampling: {interval: 1, samples: 120}\npredictors: [{type: "
      "persistence}]\nmetrics: {warmup: 5, horizons: " +
          list + "]}\noutputs: {plots: false, video: false}\n",
      "s.yaml");
  const auto r = run_scenario(sc);
  ASSERT_EQ(r.horizons.size(), 40u);
  for (const auto &h : r.predictors[0].horizons)
    EXPECT_NEAR(h.against_truth.rmse_3d, 3.0 * h.horizon, 1e-9) << "horizon " << h.horizon;
}

TEST(Horizons, OutputsHoldEveryHorizonInFixedColumns) {
  const auto sc = kinematic(
      1.0, "[{type: persistence, calibrate: false}, {type: cv-kalman, label: kalman}]", 100);
  const auto r = run_scenario(sc);
  const fs::path dir = fs::temp_directory_path() / "chaostrack-horizons-outputs";
  fs::remove_all(dir);
  write_run_outputs(sc, r, nlohmann::json::array(), dir);
  const auto json = nlohmann::json::parse(std::ifstream(dir / "metrics.json"));
  EXPECT_EQ(json["schema"], "chaostrack.metrics/2");
  EXPECT_EQ(json["horizons"], nlohmann::json({1, 5, 25}));
  const auto &kalman = json["predictors"][1];
  ASSERT_EQ(kalman["horizons"].size(), 3u);
  EXPECT_EQ(kalman["horizons"][2]["horizon"], 25);
  EXPECT_NEAR(kalman["horizons"][2]["seconds"].get<double>(), 5.0, 1e-12);
  EXPECT_EQ(kalman["horizons"][2]["against_truth"]["rmse_3d"].get<double>(),
            r.predictors[1].horizons[2].against_truth.rmse_3d);
  EXPECT_EQ(kalman["consistency"]["nees"].get<double>(), r.predictors[1].next().consistency->nees);
  EXPECT_TRUE(json["predictors"][0]["consistency"].is_null());

  std::ifstream csv(dir / "metrics.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_NE(header.find(",horizon,horizon_s,nees,nees_lower,nees_upper,coverage_95,log_density"),
            std::string::npos);
  int rows = 0;
  while (std::getline(csv, line))
    ++rows;
  EXPECT_EQ(rows, 6); // 2 predictors x 3 horizons

  std::ifstream legend(dir / "trajectory_columns.csv");
  std::stringstream all;
  all << legend.rdbuf();
  EXPECT_EQ(all.str(), "column_prefix,predictor,type,horizon\n"
                       "pred0,persistence,persistence,1\npred0_h5,persistence,persistence,5\n"
                       "pred0_h25,persistence,persistence,25\npred1,kalman,cv-kalman,1\n"
                       "pred1_h5,kalman,cv-kalman,5\npred1_h25,kalman,cv-kalman,25\n");
  std::ifstream trajectory(dir / "trajectory.csv");
  std::getline(trajectory, header);
  EXPECT_NE(header.find(",pred0_h25_z,pred1_sd_x,pred1_sd_y,pred1_sd_z,pred1_region,pred1_h5_x"),
            std::string::npos)
      << header;
  fs::remove_all(dir);
}

} // namespace
