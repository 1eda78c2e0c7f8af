// Flights varied per run (vary: all): within their stated spreads, a
// different flight for every seed and the same for the same seed, for every
// source kind that varies; refused where nothing would vary.
#include "chaostrack/scenarios/experiments/comparison_experiment.hpp"
#include "chaostrack/scenarios/file/flight_variation.hpp"
#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/scenarios/run/runner.hpp"
#include "chaostrack/scenarios/run/tuning.hpp"
#include "chaostrack/scenarios/sweeps/sweep.hpp"
#include "test_paths.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

using namespace chaostrack::scenarios;

namespace {

Scenario shipped(const std::string &name, int samples) {
  Scenario s = load_scenario(chaostrack::test::shipped_scenarios() / name);
  s.sampling.samples = samples;
  s.sampling.duration.reset();
  s.outputs = {false, false, false, false};
  s.expect.clear();
  return s;
}

Eigen::MatrixXd truth_of(const Scenario &s) {
  Scenario one = s;
  one.predictors = {{"persistence", "", {}}};
  return run_scenario(one).series.truth;
}

} // namespace

TEST(FlightVariation, TenSeedsFlyTenFlightsWithinTheSpreadsAndOneSeedOneFlight) {
  const Scenario paper = shipped("paper-uav.yaml", 100);
  const FlightVariation v;
  std::vector<Eigen::MatrixXd> truths;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const Scenario s = vary_flight(paper, v, seed);
    const auto &u = std::get<UavSource>(s.source), &given = std::get<UavSource>(paper.source);
    for (int a = 0; a < 3; ++a)
      EXPECT_LE(std::abs(u.initial[a] - given.initial[a]), v.position);
    EXPECT_LE(std::abs(u.initial[5] - given.initial[5]), v.heading);
    EXPECT_NE(u.maneuvers[0].values.at("seed"), given.maneuvers[0].values.at("seed"));
    truths.push_back(truth_of(s));
  }
  for (std::size_t i = 0; i < truths.size(); ++i)
    for (std::size_t j = i + 1; j < truths.size(); ++j)
      EXPECT_GT((truths[i] - truths[j]).norm(), 1.0) << "seeds " << i + 1 << " and " << j + 1;
  // The same seed, the same flight, bit for bit; the unvaried flight is none of them.
  EXPECT_EQ(truth_of(vary_flight(paper, v, 3)), truths[2]);
  EXPECT_GT((truth_of(paper) - truths[0]).norm(), 1.0);
  EXPECT_EQ(varied_in_words(paper, v, true),
            "over flights and noise (random maneuvers redrawn, the initial position within "
            "+-100 m, the initial heading within +-10 deg)");
  EXPECT_EQ(varied_in_words(paper, v, false), "over noise on one flight");
  // A kinematic truth is drawn from each run's seed even without vary: all.
  const Scenario kinematic = parse_scenario("name: k\nsource: {type: kinematic}\n", "k.yaml");
  EXPECT_EQ(varied_in_words(kinematic, v, false),
            "over flights and noise (the kinematic truth drawn from each seed)");
}

TEST(FlightVariation, AComparisonThatWouldVaryNothingIsRefusedAtLoad) {
  const auto dir = std::filesystem::temp_directory_path() / "chaostrack_variation";
  std::filesystem::create_directories(dir);
  const std::string scenario =
      (chaostrack::test::shipped_scenarios() / "turn-30.yaml").string(); // no random maneuver
  const auto error_of = [&](const std::string &tail) {
    std::ofstream(dir / "e.yaml") << "experiment: comparison\nscenario: " << scenario << "\n"
                                  << tail;
    try {
      load_comparison_experiment(dir / "e.yaml");
    } catch (const ScenarioError &e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(error_of("vary: all\nvariation: {position: 0, heading: 0, waypoints: 0}\n")
                .find("vary: all varies no flight of this source"),
            std::string::npos);
  EXPECT_NE(
      error_of("variation: {position: 10}\n").find("variation spreads the flights of vary: all"),
      std::string::npos);
  EXPECT_EQ(error_of("vary: all\nvariation: {position: 10}\n"), "(no error)");
}

TEST(FlightVariation, WaypointsMoveWithinTheirBallAndLorenzWithinItsBox) {
  const Scenario race = shipped("waypoint-racetrack-noisy.yaml", 50);
  FlightVariation v;
  v.waypoints = 40;
  const Scenario moved = vary_flight(race, v, 7);
  const auto &a = std::get<UavSource>(race.source).maneuvers,
             &b = std::get<UavSource>(moved.source).maneuvers;
  int points = 0;
  for (std::size_t s = 0; s < a.size(); ++s)
    for (std::size_t p = 0; p < a[s].points.size(); ++p) {
      const double dx = b[s].points[p].at("x") - a[s].points[p].at("x"),
                   dy = b[s].points[p].at("y") - a[s].points[p].at("y"),
                   dz = b[s].points[p].at("z") - a[s].points[p].at("z");
      const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
      EXPECT_LE(d, 40.0);
      EXPECT_GT(d, 0.0);
      ++points;
    }
  EXPECT_GT(points, 3);
  const Scenario lorenz = shipped("paper-lorenz-x.yaml", 50);
  const Scenario shaken = vary_flight(lorenz, v, 2);
  const auto &l = std::get<LorenzSource>(shaken.source);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(std::abs(l.initial[i] - std::get<LorenzSource>(lorenz.source).initial[i]), 1.0);
    EXPECT_NE(l.initial[i], std::get<LorenzSource>(lorenz.source).initial[i]);
  }
}

TEST(FlightVariation, ARecordingIsCutAtASeededStartInItsFirstShare) {
  const Scenario recorded = shipped("recorded-flight.yaml", 30);
  const double first = run_scenario(recorded).series.t.front();
  std::set<double> starts;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const Scenario cut = vary_flight(recorded, {}, seed);
    const double share = *std::get<CsvSource>(cut.source).start_share;
    EXPECT_GE(share, 0.0);
    EXPECT_LT(share, 0.2);
    starts.insert(run_scenario(cut).series.t.front());
    // The cut is written into the scenario and read back.
    const auto saved =
        parse_scenario(save_scenario(cut), "saved.yaml", chaostrack::test::shipped_scenarios());
    EXPECT_EQ(std::get<CsvSource>(saved.source).start_share, share);
  }
  EXPECT_EQ(starts.size(), 4u);
  EXPECT_GT(*starts.begin(), first);
}

TEST(FlightVariation, AComparisonOverFlightsGivesDeterministicPredictorsASpread) {
  // The paper's UAV case, vary: all over 10 runs: the Kalman filters, which
  // repeat themselves on one flight, now differ run to run, and the table
  // says what its tests generalise over.
  ComparisonExperiment e;
  e.name = "varied";
  e.scenario = shipped("paper-uav.yaml", 80);
  e.scenario.predictors = {{"cv-kalman", "", {}}, {"persistence", "", {}}};
  e.runs = 10;
  e.vary = "all";
  const auto report = run_comparison_experiment(e, 2);
  EXPECT_GT(report.rows[0].rmse_3d.sd, 0.0);
  EXPECT_GT(report.rows[1].rmse_3d.sd, 0.0);
  EXPECT_EQ(report.varied.rfind("over flights and noise", 0), 0u);
  ASSERT_EQ(report.truths.size(), 10u);
  std::set<std::pair<double, double>> ends;
  for (const auto &t : report.truths)
    ends.insert(t.back());
  EXPECT_EQ(ends.size(), 10u);
  EXPECT_NE(comparison_markdown(report).find("over flights and noise"), std::string::npos);
  // Without it, the runs are one flight: the deterministic ones repeat.
  e.vary = "predictors";
  EXPECT_EQ(run_comparison_experiment(e, 2).rows[0].rmse_3d.sd, 0.0);
}

TEST(FlightVariation, TuneVariesTheFlightPerSeedAndRefusesWhatCannot) {
  TuneSettings t;
  t.predictor = {"cv-kalman", "", {}};
  t.params = {"process_noise"};
  t.budget = 2;
  t.train_seeds = {1, 2};
  t.test_seeds = {3, 4, 5, 6, 7};
  t.vary = "all";
  const Scenario paper = shipped("paper-uav.yaml", 60);
  const auto report = tune(paper, t);
  EXPECT_EQ(report.varied.rfind("over flights and noise", 0), 0u);
  ASSERT_EQ(report.test_rmse_given.size(), 5u);
  EXPECT_NE(report.test_rmse_given[0], report.test_rmse_given[1]); // a flight each
  t.vary = "sometimes";
  EXPECT_THROW(tune(paper, t), std::invalid_argument);
  t.vary = "all";
  t.variation = {0, 0, 0, 0, 0};
  Scenario plain = paper;
  std::get<UavSource>(plain.source).maneuvers[0].kind = "level";
  std::get<UavSource>(plain.source).maneuvers[0].values.clear();
  EXPECT_TRUE(what_varies(plain, t.variation).empty());
}

TEST(FlightVariation, ASweepFliesAFlightPerSeedTheSameAtEveryNoiseSetting) {
  Sweep sweep;
  sweep.scenarios = {shipped("paper-uav.yaml", 60)};
  sweep.predictors = {{{"cv-kalman", "", {}}, {}}};
  const auto initial = [&](double sigma, std::uint64_t seed) {
    SweepCase c;
    c.sigma = sigma;
    c.seed = seed;
    return std::get<UavSource>(case_scenario(sweep, c).source).initial;
  };
  EXPECT_EQ(initial(0.1, 1), initial(0.1, 2)); // vary: noise, the default: one flight
  sweep.vary = "all";
  EXPECT_NE(initial(0.1, 1), initial(0.1, 2));
  EXPECT_EQ(initial(0.1, 1), initial(3.0, 1)); // common random numbers across sigma
}
