// A tracker's run: GOSPA and the track metrics by hand on exact detections,
// the same seed giving the same scans and tracks, its detection file
// tracked again giving the same tracks, and the shipped tracking scenarios
// run shortened.
#include "chaostrack/scenarios/run/tracking_outputs.hpp"
#include "chaostrack/scenarios/run/tracking_run.hpp"

#include "test_paths.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

using namespace chaostrack::scenarios;
namespace fs = std::filesystem;

namespace {

// Two straight flights 2 km apart (beyond every cut-off), detected every scan
// without noise or clutter unless `sensor` says otherwise.
std::string two_flights(const std::string &sensor, int samples = 20) {
  return R"(name: two-flights
targets:
  - id: a
    source: {type: kinematic, process_noise: 0, position: [0, 0, 1000], velocity: [20, 0, 0]}
  - id: b
    source: {type: kinematic, process_noise: 0, position: [0, 2000, 1000], velocity: [0, 15, 0]}
sampling: {interval: 1, samples: )" +
         std::to_string(samples) + R"(}
sensor: )" +
         sensor + R"(
tracker: {association: gnn}
predictors: [{type: cv-kalman, calibrate: false}]
metrics: {horizons: [1, 5]}
)";
}

} // namespace

TEST(TrackingRun, ExactDetectionsCostTwoUnconfirmedScansOfGospa) {
  const auto r = run_tracking(parse_scenario(two_flights("{gaussian: {sigma: 0}}"), "t.yaml"));
  ASSERT_EQ(r.scans.size(), 20u);
  ASSERT_EQ(r.trackers.size(), 1u);
  const auto &t = r.trackers[0];
  // Scans 0 and 1: each target has a tentative track only, so both are
  // missed: d = (2 c^p / alpha)^(1/p) = 50 m; from scan 2 (the third hit)
  // both are held, exactly on a straight line.
  for (std::size_t k = 0; k < 2; ++k)
    EXPECT_NEAR(t.gospa[k].distance, 50.0, 1e-12) << k;
  for (std::size_t k = 2; k < 20; ++k)
    EXPECT_NEAR(t.gospa[k].distance, 0.0, 1e-6) << k;
  EXPECT_NEAR(t.mean_gospa, 100.0 / 20, 1e-6);
  EXPECT_NEAR(t.mean_missed_count, 4.0 / 20, 1e-12);
  for (const auto &m : t.targets) {
    EXPECT_EQ(m.scans_alive, 20);
    EXPECT_EQ(m.scans_held, 18);
    EXPECT_EQ(*m.time_to_confirmed, 2.0);
    EXPECT_EQ(m.breaks, 0);
    EXPECT_EQ(m.id_switches, 0);
    ASSERT_EQ(m.rmse.size(), 2u);
    EXPECT_NEAR(m.rmse[0], 0.0, 1e-6);
    EXPECT_NEAR(m.rmse[1], 0.0, 1e-6);
    EXPECT_EQ(m.scored[0], 17); // held at scans 2..18, truth at k + 1 up to 19
    EXPECT_EQ(m.scored[1], 13); // scans 2..14 for k + 5 <= 19
  }
  EXPECT_EQ(t.tracks_confirmed, 2);
  EXPECT_EQ(t.false_tracks, 0);
}

TEST(TrackingRun, TheSameSeedGivesTheSameScansAndItsDetectionFileTheSameTracks) {
  const std::string sensor = "{gaussian: {sigma: 5}, dropout: {missing_fraction: 0.1}, clutter: "
                             "{rate: 5}}";
  const auto sc = parse_scenario(two_flights(sensor, 40), "t.yaml");
  const auto a = run_tracking(sc), b = run_tracking(sc);
  ASSERT_EQ(a.scans.size(), b.scans.size());
  std::size_t clutter = 0;
  for (std::size_t k = 0; k < a.scans.size(); ++k) {
    ASSERT_EQ(a.scans[k].detections.size(), b.scans[k].detections.size());
    for (std::size_t j = 0; j < a.scans[k].detections.size(); ++j) {
      EXPECT_EQ(a.scans[k].detections[j].position, b.scans[k].detections[j].position);
      clutter += a.scans[k].detections[j].origin == "clutter" ? 1 : 0;
    }
  }
  EXPECT_EQ(clutter, a.false_alarms);
  EXPECT_GT(clutter, 100u); // 5 a scan over 40 scans
  EXPECT_EQ(a.trackers[0].mean_gospa, b.trackers[0].mean_gospa);
  // Its outputs, tracked again from the files (GNN takes no Pd or density).
  const fs::path dir = fs::temp_directory_path() / "chaostrack-tracking-run";
  fs::remove_all(dir);
  write_tracking_outputs(a, dir);
  const auto again = run_tracking(parse_scenario(
      "name: again\ndetections: {file: detections.csv, truths: truths.csv}\ntracker: "
      "{association: gnn}\npredictors: [{type: cv-kalman, calibrate: false}]\nmetrics: "
      "{horizons: [1, 5]}\n",
      "again.yaml", dir));
  ASSERT_EQ(again.scans.size(), a.scans.size());
  EXPECT_EQ(again.trackers[0].mean_gospa, a.trackers[0].mean_gospa);
  EXPECT_EQ(again.trackers[0].tracks_started, a.trackers[0].tracks_started);
  fs::remove_all(dir);
}

TEST(TrackingRun, ARunWithoutADetectionIsRefused) {
  const auto sc =
      parse_scenario(two_flights("{radar: {range_sigma: 1, detection_probability: 0}}"), "t.yaml");
  try {
    run_tracking(sc);
    FAIL() << "no error";
  } catch (const ScenarioError &e) {
    EXPECT_STREQ(e.what(), "two-flights: no scan holds a detection: there is nothing to track");
  }
}

TEST(TrackingRun, EveryShippedTrackingScenarioRunsShortened) {
  for (const auto &e : fs::directory_iterator(chaostrack::test::shipped_scenarios() / "tracking")) {
    if (e.path().extension() != ".yaml")
      continue;
    RunOptions o;
    o.max_samples = 25;
    const auto r = run_tracking(load_scenario(e.path()), o);
    EXPECT_EQ(r.scans.size(), 25u) << e.path();
    for (const auto &t : r.trackers)
      EXPECT_TRUE(std::isfinite(t.mean_gospa)) << e.path() << " " << t.name;
  }
}
