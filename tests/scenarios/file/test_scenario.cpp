// Scenario loading, saving and bad input.
#include "chaostrack/scenarios/file/scenario.hpp"
#include "chaostrack/scenarios/run/runner.hpp"

#include "scenario_error.hpp"
#include "test_paths.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace chaostrack::scenarios;
namespace fs = std::filesystem;

namespace {

fs::path shipped_dir() { return chaostrack::test::shipped_scenarios(); }

std::vector<fs::path> shipped() {
  std::vector<fs::path> files;
  for (const auto &e : fs::directory_iterator(shipped_dir()))
    if (e.path().extension() == ".yaml")
      files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

std::string error_of(const std::string &yaml) { return chaostrack::test::scenario_error_of(yaml); }

const std::string kMinimal = R"(name: t
source:
  type: uav3dof
  maneuvers:
    - {maneuver: level, duration: 10}
)";

TEST(Scenario, EveryShippedScenarioRunsShortenedAndItsResolvedCopyRepeatsIt) {
  const auto files = shipped();
  ASSERT_GE(files.size(), 19u); // paper UAV (3), Lorenz-X, 8 maneuvers x clean and noisy
  for (const auto &f : files) {
    SCOPED_TRACE(f.string());
    const auto sc = load_scenario(f);
    EXPECT_EQ(sc.name, f.stem().string());
    RunOptions o;
    o.max_samples = sc.metrics.options.warmup + 40;
    o.seed = 7; // an override, which the resolved copy must carry too
    const auto r = run_scenario(sc, o);
    EXPECT_EQ(static_cast<int>(r.series.size()), *o.max_samples);
    ASSERT_EQ(r.predictors.size(), sc.predictors.size());
    for (const auto &p : r.predictors) {
      EXPECT_GT(p.next().against_truth.scored, 0u) << p.name;
      EXPECT_TRUE(std::isfinite(p.next().against_truth.rmse_3d));
    }
    // scenario.resolved.yaml, run with no options: the same measurements and
    // the same predictions, bit for bit, and it resolves to itself.
    const auto copy = parse_scenario(save_scenario(r.resolved), "resolved.yaml", "/nowhere");
    const auto again = run_scenario(copy);
    EXPECT_TRUE((again.series.measured.array() == r.series.measured.array()).all());
    EXPECT_EQ(again.series.measured_valid, r.series.measured_valid);
    ASSERT_EQ(again.predictors.size(), r.predictors.size());
    for (std::size_t p = 0; p < r.predictors.size(); ++p) {
      EXPECT_EQ(again.predictors[p].next().predicted, r.predictors[p].next().predicted);
      EXPECT_TRUE((again.predictors[p].next().prediction.array() ==
                   r.predictors[p].next().prediction.array())
                      .all())
          << r.predictors[p].name;
    }
    EXPECT_EQ(save_scenario(again.resolved), save_scenario(r.resolved));
  }
}

TEST(Scenario, DefaultsAreThoseDocumented) {
  const auto sc = parse_scenario(kMinimal, "t.yaml");
  EXPECT_EQ(sc.seed, 1u);
  const auto &u = std::get<UavSource>(sc.source);
  EXPECT_EQ(u.initial, (std::array<double, 6>{0, 0, 1000, 30, 0, 0}));
  EXPECT_EQ(u.integrator.method, "arkode-dormand-prince");
  ASSERT_EQ(sc.predictors.size(), 3u);
  EXPECT_EQ(sc.predictors[0].type, "persistence");
  const auto series = make_series(sc);
  EXPECT_EQ(series.size(), 51u); // 10 s at 0.2 s
  EXPECT_DOUBLE_EQ(series.t[1], 0.2);
}

TEST(Scenario, AllowUnscoredIsReadAndSavedBack) {
  const auto sc = parse_scenario(kMinimal + "allow_unscored: true\n", "s.yaml");
  EXPECT_TRUE(sc.allow_unscored);
  EXPECT_TRUE(parse_scenario(save_scenario(sc), "again.yaml").allow_unscored);
  EXPECT_FALSE(parse_scenario(kMinimal, "s.yaml").allow_unscored);
  EXPECT_EQ(error_of(kMinimal + "allow_unscored: 3\n").substr(0, 9), "s.yaml:6:");
}

TEST(Scenario, SaveLoadRoundTripIsAFixedPointAndRunsTheSame) {
  for (const auto &f : shipped()) {
    SCOPED_TRACE(f.string());
    const auto a = load_scenario(f);
    const std::string saved = save_scenario(a);
    const auto b = parse_scenario(saved, f.string(), f.parent_path());
    EXPECT_EQ(save_scenario(b), saved);
    EXPECT_EQ(b.name, a.name);
    EXPECT_EQ(b.predictors, a.predictors);
    RunOptions o;
    o.max_samples = 40;
    const auto ra = make_series(a, o), rb = make_series(b, o);
    EXPECT_TRUE((ra.measured.array() == rb.measured.array()).all());
    EXPECT_TRUE((ra.truth.array() == rb.truth.array()).all());
  }
}

TEST(Scenario, SameSeedSameBitsAndSeedOverrideChangesTheNoise) {
  const auto sc = load_scenario(shipped_dir() / "turn-30-noisy.yaml");
  RunOptions o;
  o.max_samples = 100;
  const auto a = make_series(sc, o), b = make_series(sc, o);
  EXPECT_TRUE((a.measured.array() == b.measured.array()).all());
  EXPECT_EQ(a.measured_valid, b.measured_valid);
  o.seed = 99;
  const auto c = make_series(sc, o);
  EXPECT_FALSE((a.measured.array() == c.measured.array()).all());
  EXPECT_TRUE((a.truth.array() == c.truth.array()).all()); // the flight is not noise
}

TEST(Scenario, AKinematicTruthLoadsSavesRunsAndFollowsTheSeed) {
  const std::string yaml = R"(name: k
source: {type: kinematic, model: ca, process_noise: 0.5, position: [1, 2, 3],
         velocity: [10, 0, 0], acceleration: [0, 1, 0]}
sampling: {interval: 0.1, samples: 50}
predictors: [{type: ca-kalman, process_noise: 0.5, measurement_noise: 0.01}]
)";
  const auto sc = parse_scenario(yaml, "k.yaml");
  const auto &k = std::get<KinematicSource>(sc.source);
  EXPECT_EQ(k.model, "ca");
  EXPECT_EQ(k.acceleration, (std::array<double, 3>{0, 1, 0}));
  const auto again = parse_scenario(save_scenario(sc), "k.yaml");
  EXPECT_EQ(save_scenario(again), save_scenario(sc));
  const auto a = make_series(sc), b = make_series(again);
  ASSERT_EQ(a.size(), 50u);
  EXPECT_EQ(a.truth.row(0), Eigen::RowVector3d(1, 2, 3));
  EXPECT_TRUE((a.truth.array() == b.truth.array()).all());
  RunOptions other;
  other.seed = 9; // the truth is random: another seed, another truth
  EXPECT_FALSE((make_series(sc, other).truth.array() == a.truth.array()).all());
  const auto r = run_scenario(sc);
  const auto replay = run_scenario(parse_scenario(save_scenario(r.resolved), "r.yaml"));
  EXPECT_TRUE((replay.series.truth.array() == r.series.truth.array()).all());
  EXPECT_LT(r.predictors[0].next().against_truth.rmse_3d, 0.2); // a matched filter on its own model
  EXPECT_EQ(error_of("name: k\nsource: {type: kinematic, model: cv, acceleration: [0, 0, 1]}\n"),
            "s.yaml:2:52: acceleration is a state of the ca model only"); // column of the list
  EXPECT_EQ(error_of("name: k\nsource: {type: kinematic, model: cj}\n"),
            "s.yaml:2:34: model 'cj' is not one of ca, cv (did you mean 'ca'?)");
}

TEST(ScenarioErrors, UnknownKeyGetsLineColumnAndSuggestion) {
  EXPECT_EQ(error_of("name: t\nsamplng: 3\n" + kMinimal.substr(8)),
            "s.yaml:2:1: unknown key 'samplng' in the scenario (did you mean 'sampling'?); "
            "expected one of: allow_unscored, description, detections, expect, metrics, name, "
            "outputs, plugins, predictors, sampling, seed, sensor, source, targets, tracker");
  EXPECT_EQ(error_of(kMinimal + "predictors:\n  - {type: cv-kalman, proces_noise: 1}\n"),
            "s.yaml:7:23: predictor 'cv-kalman': unknown parameter 'proces_noise' (did you mean "
            "'process_noise'?); known: measurement_noise, process_noise");
  EXPECT_EQ(error_of(kMinimal + "predictors:\n  - {type: cv-kalmn}\n"),
            "s.yaml:7:12: unknown predictor type 'cv-kalmn' (did you mean 'cv-kalman'?); known: "
            "analog, ca-ekf, ca-kalman, ca-ukf, ct-ekf, ct-ukf, current-statistical, cv-ekf, "
            "cv-kalman, cv-ukf, external, imm, klms, krls, lstm, mixture, ngrc, otp-ssct, "
            "otp-ssct-robust, otp-ssct-wls, persistence, pf, singer, svr");
  EXPECT_NE(error_of(R"(source:
  type: uav3dof
  maneuvers:
    - {maneuver: turn, duration: 10, bnk: 30}
)")
                .find("s.yaml:4:38: unknown key 'bnk' in maneuver 'turn' (did you mean 'bank'?)"),
            std::string::npos);
}

TEST(ScenarioErrors, WrongTypesAndRanges) {
  EXPECT_EQ(error_of(kMinimal + "sampling: {interval: fast}\n"),
            "s.yaml:6:22: interval: 'fast' is not a time: expected a number and a unit, e.g. "
            "'35 s' (units: s, ms, min, h)");
  EXPECT_EQ(error_of(kMinimal + "sampling: {interval: -0.2}\n"),
            "s.yaml:6:22: interval = -0.2 s is out of range (0, inf]");
  EXPECT_EQ(error_of(kMinimal + "sensor: {dropout: {probability: 1.5}}\n"),
            "s.yaml:6:33: probability = 1.5 is out of range [0, 1)");
  // A burst at its limit is read; one sample more is refused.
  EXPECT_EQ(error_of(kMinimal + "sensor: {dropout: {probability: 0.1, burst: 1000000}}\n"),
            "(no error)");
  EXPECT_EQ(error_of(kMinimal + "sensor: {dropout: {probability: 0.1, burst: 1000001}}\n"),
            "s.yaml:6:45: burst = 1000001 is out of range [1, 1000000]");
  EXPECT_EQ(error_of(kMinimal + "sensor: {gaussian: {sigma: [1, 2]}}\n"),
            "s.yaml:6:28: sigma must be a number or a list of three numbers");
  EXPECT_EQ(error_of(kMinimal + "seed: -3\n"),
            "s.yaml:6:7: seed must be a whole number in [0, 2^64), got '-3'");
  EXPECT_EQ(error_of(kMinimal + "sampling: {interval: .nan}\n"),
            "s.yaml:6:22: interval must be finite, got '.nan'");
  EXPECT_EQ(error_of(kMinimal + "metrics: {against_measurements: maybe}\n"),
            "s.yaml:6:33: against_measurements must be true or false");
  EXPECT_EQ(error_of("name: t\nsource:\n  type: uav3dof\n  initial: {v: 0}\n  maneuvers: "
                     "[{maneuver: level, duration: 1}]\n"),
            "s.yaml:4:16: initial speed v = 0 m/s must be positive");
  EXPECT_EQ(error_of("name: t\nsource:\n  type: uav3dof\n  maneuvers: [{maneuver: level, "
                     "duration: -1}]\n"),
            "s.yaml:4:43: duration = -1 s is out of range (0, 86400]");
  EXPECT_EQ(error_of("name: t\nsource:\n  type: uav3dof\n  maneuvers:\n    - {maneuver: level, "
                     "duration: 50000}\n    - {maneuver: turn, duration: 40000, bank: 30}\n"),
            "s.yaml:6:7: the maneuvers up to here last 90000 s, longer than the longest flight, "
            "86400 s");
  EXPECT_EQ(error_of("name: t\nsource:\n  type: uav3dof\n  maneuvers: [{maneuver: random, "
                     "duration: 3.3e20, seed: 1}]\n"),
            "s.yaml:4:44: duration = 3.3e+20 s is out of range (0, 86400]");
  EXPECT_EQ(error_of("name: t\nsource: {type: lorenz, observe: w}\n"),
            "s.yaml:2:33: observe 'w' is not one of x, xyz, y, z (did you mean 'x'?)");
  EXPECT_EQ(error_of("name: a/b\n" + kMinimal.substr(8)).substr(0, 21), "s.yaml:1:7: name 'a/b");
  EXPECT_EQ(error_of("name: t\nsource: [1, 2\n"),
            "s.yaml:3:1: end of sequence flow not found; "
            "the '[' opened at line 2, column 9 is not closed");
  EXPECT_EQ(error_of(""), "s.yaml: the scenario is empty");
}

TEST(ScenarioErrors, TextThatIsNotUtf8IsRefusedWhereItStops) {
  // yaml-cpp would turn the bytes into U+FFFD, so the scenario saved would
  // not load back the same (the fuzzer found it in a label).
  EXPECT_EQ(error_of("name: t\ndescription: \"caf\xe9\"\n"),
            "s.yaml:2:18: the text is not UTF-8 (byte 0xe9)");
  EXPECT_EQ(error_of("name: t\ndescription: \"\xed\xa0\x80\"\n"), // a surrogate
            "s.yaml:2:15: the text is not UTF-8 (byte 0xed)");
  EXPECT_EQ(error_of("name: t\ndescription: \"\xc0\xaf\"\n"), // overlong '/'
            "s.yaml:2:15: the text is not UTF-8 (byte 0xc0)");
  EXPECT_EQ( // well-formed UTF-8 loads
      error_of(kMinimal + "description: \"caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x9b\xa9\"\n"),
      "(no error)");
}

TEST(ScenarioErrors, MissingFiles) {
  EXPECT_EQ(error_of("name: t\nsource: {type: csv, file: nope.csv}\n"),
            "s.yaml:2:27: track file '" + (chaostrack::test::test_data() / "nope.csv").string() +
                "' does not exist");
  try {
    load_scenario("/nonexistent/scenario.yaml");
    FAIL();
  } catch (const ScenarioError &e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/scenario.yaml: cannot open the scenario file");
  }
}

} // namespace

// Units, goals and what users mean by a dropout.
TEST(ScenarioUnits, StringsWithUnitsReadAsTheDefaultUnitAndRadiansGetAWarning) {
  const auto sc = parse_scenario(R"(name: t
source:
  type: uav3dof
  initial: {z: "1 km", v: "60 kt", psi: "0.5 rad"}
  maneuvers:
    - {maneuver: level, duration: "1.5 min"}
    - {maneuver: turn, bank: 0.61, heading_change: "3.14159265358979323846 rad"}
    - {maneuver: turn, bank: "1 deg", duration: 5}
    - {maneuver: climb, gamma: 30, altitude: "3300 ft"}
sampling: {interval: "200 ms"}
sensor: {gaussian: {sigma: "50 cm"}}
)",
                                 "s.yaml");
  const auto &u = std::get<UavSource>(sc.source);
  EXPECT_EQ(u.initial[2], 1000.0);
  EXPECT_EQ(u.initial[3], 60 * 1852.0 / 3600.0);
  EXPECT_EQ(u.initial[5], 0.5 * 180.0 / 3.14159265358979323846);
  EXPECT_EQ(u.maneuvers[0].duration, 90.0);
  EXPECT_EQ(u.maneuvers[1].duration, 0.0); // the goal ends it
  EXPECT_DOUBLE_EQ(u.maneuvers[1].values.at("heading_change"), 180.0);
  EXPECT_EQ(u.maneuvers[3].values.at("altitude"), 3300 * 0.3048);
  EXPECT_EQ(*sc.sampling.interval, 0.2);
  // A bare 0.61 in a turn: radians meant? "1 deg" says degrees: no warning.
  ASSERT_EQ(sc.warnings.size(), 1u);
  EXPECT_EQ(sc.warnings[0], "s.yaml:7:30: warning: bank 0.61 deg is below 2 deg: did you mean "
                            "degrees? (0.61 rad = 34.95 deg; write '0.61 rad' to mean radians)");
  EXPECT_TRUE(
      parse_scenario(kMinimal + "sensor: {gaussian: {sigma: 0.5}}\n", "s.yaml").warnings.empty());
}

TEST(ScenarioUnits, WrongUnitsAndMissingGoalsAreLoadErrors) {
  const std::string head = "name: t\nsource:\n  type: uav3dof\n  maneuvers:\n    - ";
  EXPECT_EQ(error_of(head + "{maneuver: turn, bank: \"30 m\", duration: 5}\n"),
            "s.yaml:5:30: bank: '30 m' is a length, expected an angle (units: deg, degree, "
            "degrees, rad)");
  EXPECT_EQ(error_of(head + "{maneuver: turn, bank: 30}\n"),
            "s.yaml:5:7: turn needs a duration (s) or a heading_change or heading");
  EXPECT_EQ(error_of(head + "{maneuver: level, duration: \"2 parsecs\"}\n"),
            "s.yaml:5:35: duration: unknown unit 'parsecs' in '2 parsecs' for a time (units: s, "
            "ms, min, h)");
  EXPECT_EQ(error_of(kMinimal + "sensor: {dropout: {probability: 0.1, missing_fraction: 0.1}}\n"),
            "s.yaml:6:19: give dropout probability (of a burst starting) or missing_fraction (of "
            "the samples), not both");
}

TEST(ScenarioUnits, GoalFlightsEndWhereTheirLastManeuverEnds) {
  const auto sc = parse_scenario(R"(name: t
source:
  type: uav3dof
  maneuvers:
    - {maneuver: turn, bank: 35, heading_change: 360}
    - {maneuver: level, duration: 2}
sensor: {dropout: {missing_fraction: 0.05, burst: 3}}
predictors: [{type: persistence}]
)",
                                 "s.yaml");
  const auto series = make_series(sc);
  // One turn of 2 pi at g tan(35 deg) / 30 rad/s, to the sample, then 2 s.
  const double turn =
      2 * 3.14159265358979323846 * 30 / (9.80665 * std::tan(35 * 3.14159265358979323846 / 180));
  EXPECT_NEAR(series.t.back(), turn + 2.0, 0.2 + 1e-9);
  EXPECT_TRUE(series.warnings.empty());
  // The resolved scenario keeps the goal and the missing fraction.
  const auto saved = parse_scenario(save_scenario(sc), "saved.yaml");
  EXPECT_EQ(std::get<UavSource>(saved.source).maneuvers, std::get<UavSource>(sc.source).maneuvers);
  EXPECT_EQ(saved.sensor.dropout_missing_fraction, 0.05);
}

TEST(ScenarioWaypoints, ASourceOfWaypointsIsAManeuverListOfOneRouteAndRoundTrips) {
  const std::string points = R"(
    - {x: "1 km", y: 0, z: 1000}
    - [1000, 400, 1000]
    - {x: 0, y: 400, z: 1000, v: "70 kt"}
    - {x: 0, y: 0, z: 1000, t: "1.75 min"})";
  const auto by_source = parse_scenario(
      "name: t\nsource:\n  type: waypoints\n  max_bank: 40\n  points:" + points + "\n", "s.yaml");
  const auto by_maneuver = parse_scenario(
      "name: t\nsource:\n  type: uav3dof\n  maneuvers:\n  - maneuver: waypoints\n    max_bank: "
      "40\n    points:" +
          points + "\n",
      "s.yaml");
  const auto &u = std::get<UavSource>(by_source.source);
  EXPECT_EQ(u.maneuvers, std::get<UavSource>(by_maneuver.source).maneuvers);
  ASSERT_EQ(u.maneuvers.size(), 1u);
  ASSERT_EQ(u.maneuvers[0].points.size(), 4u);
  EXPECT_EQ(u.maneuvers[0].points[0].at("x"), 1000.0);
  EXPECT_EQ(u.maneuvers[0].points[1].at("y"), 400.0);
  EXPECT_EQ(u.maneuvers[0].points[2].at("v"), 70 * 1852.0 / 3600.0);
  EXPECT_EQ(u.maneuvers[0].points[3].at("t"), 105.0);
  const auto saved = parse_scenario(save_scenario(by_source), "saved.yaml");
  EXPECT_EQ(std::get<UavSource>(saved.source).maneuvers, u.maneuvers);
  // Flown: the route ends the flight at its last waypoint, reached at its time.
  const auto series = make_series(by_source);
  ASSERT_EQ(series.waypoints.size(), 4u);
  for (const auto &w : series.waypoints)
    EXPECT_TRUE(w.reached) << w.number;
  EXPECT_NEAR(series.t.back(), 105.0, 1.0);
  EXPECT_TRUE(series.warnings.empty()) << series.warnings.at(0);
}

TEST(ScenarioWaypoints, BadWaypointsAreLoadErrorsAtTheirLine) {
  const std::string head = "name: t\nsource:\n  type: waypoints\n";
  const std::string point = head + "  points:\n    - ";
  const std::pair<std::string, std::string> cases[] = {
      {point + "{x: 1, y: 2}\n", "5:7: a waypoint needs x, y and z (m); z is missing"},
      {point + "{x: 1, y: 2, z: 3, v: 30, t: 9}\n",
       "5:7: a waypoint takes a speed v or a time t, not both"},
      {point + "[1, 2]\n", "5:7: a waypoint as a list is [x, y, z] (m), got 2 entries"},
      {point + "{x: \"1 s\", y: 2, z: 3}\n",
       "5:11: x: '1 s' is a time, expected a length (units: m, km, cm, mm, ft, nmi)"},
      {head + "  max_bank: 90\n  points: [[1, 2, 3]]\n",
       "3:3: waypoints: max_bank 90 deg must be in (0, 85] deg"},
      {head, "3:3: source (waypoints) needs points, e.g. [{x: 500, y: 0, z: 1000}]"}};
  for (const auto &[yaml, message] : cases)
    EXPECT_EQ(error_of(yaml), "s.yaml:" + message) << yaml;
  EXPECT_NE(error_of(point + "{x: 1, y: 2, z: 3, speed: 9}\n").find("speed"), std::string::npos);
}

TEST(ScenarioErrors, DuplicateKeysAreErrorsNamingBothLines) {
  EXPECT_EQ(error_of("name: t\nseed: 1\nseed: 2\n"),
            "s.yaml:3:1: duplicate key 'seed' (first at line 2, column 1): keys must be unique in "
            "a map");
  EXPECT_EQ(error_of(kMinimal + "sensor: {gaussian: {sigma: 1, sigma: 2}}\n"),
            "s.yaml:6:31: duplicate key 'sigma' (first at line 6, column 21): keys must be unique "
            "in a map");
  // In a list's maps too, and however deep.
  EXPECT_NE(error_of("name: t\nsource:\n  type: uav3dof\n  maneuvers:\n    - {maneuver: level, "
                     "duration: 5, duration: 6}\n")
                .find("s.yaml:5:38: duplicate key 'duration' (first at line 5, column 25)"),
            std::string::npos);
  // Aliases that expand a small text into a huge tree are refused, not walked.
  std::string bomb = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i < 9; ++i) {
    const std::string prev = "*a" + std::to_string(i - 1);
    bomb += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [" + prev;
    for (int k = 1; k < 10; ++k)
      bomb += ", " + prev;
    bomb += "]\n";
  }
  EXPECT_NE(error_of(bomb).find("more than 1000000 nodes"), std::string::npos);
}

TEST(ScenarioErrors, LengthsBeyondTheLargestAreRefused) {
  EXPECT_EQ(error_of("name: t\nsource:\n  type: uav3dof\n  initial: {x: 1e300}\n"),
            "s.yaml:4:16: x = 1e+300 m is beyond +-1e+09 m, the largest length a scenario takes");
  EXPECT_EQ(error_of(kMinimal + "sensor: {gaussian: {sigma: \"2e6 km\"}}\n").substr(0, 40),
            "s.yaml:6:28: sigma = 2e+09 m is beyond +");
}

TEST(ScenarioErrors, SyntaxErrorsSayWhereABracketOpenedAndThatTabsCannotIndent) {
  EXPECT_EQ(error_of("name: t\nsource: {type: lorenz, sigma: 10\nsampling: {interval: 0.02}\n"),
            "s.yaml:3:9: end of map flow not found; the '{' opened at line 2, column 9 is not "
            "closed");
  const std::string tab = error_of("name: t\nsource:\n\ttype: lorenz\n");
  EXPECT_NE(tab.find("; line 3 indents with a tab: YAML does not allow tabs for indentation"),
            std::string::npos)
      << tab;
}

// The radar and latency keys load in their units, save, reload to
// the same scenario and resolve their seeds; bad values name the key.
TEST(ScenarioSensors, RadarAndLatencyLoadInTheirUnitsAndRoundTrip) {
  const auto s = parse_scenario(kMinimal + R"(sensor:
  radar: {site: [1, 2, 3], range_sigma: 5 m, azimuth_sigma: 0.1 deg, elevation_sigma: 0.002 rad,
          range_rate_sigma: 0.5, detection_probability: 0.8, max_range: 20 km,
          boresight: 45 deg, half_width: 60 deg, min_elevation: 0, covariance: true}
  latency: {delay: 300 ms, jitter: 0.2, distribution: exponential}
)",
                                "s.yaml");
  ASSERT_TRUE(s.sensor.radar && s.sensor.latency);
  const auto &r = *s.sensor.radar;
  EXPECT_EQ(r.site, (std::array<double, 3>{1, 2, 3}));
  EXPECT_DOUBLE_EQ(r.range_sigma, 5);
  EXPECT_DOUBLE_EQ(r.azimuth_sigma, 0.1);
  EXPECT_NEAR(r.elevation_sigma, 0.002 * 180 / M_PI, 1e-12); // rad, read in degrees
  EXPECT_DOUBLE_EQ(*r.range_rate_sigma, 0.5);
  EXPECT_DOUBLE_EQ(r.detection_probability, 0.8);
  EXPECT_DOUBLE_EQ(*r.max_range, 20000);
  EXPECT_DOUBLE_EQ(r.boresight, 45);
  EXPECT_TRUE(r.covariance);
  EXPECT_DOUBLE_EQ(s.sensor.latency->delay, 0.3);
  EXPECT_EQ(s.sensor.latency->distribution, "exponential");
  // The model: radians, and its seeds from the scenario's.
  const auto m = sensor_model(s, 0.2, std::nullopt);
  EXPECT_NEAR(m.radar->azimuth_sigma, 0.1 * M_PI / 180, 1e-15);
  EXPECT_NEAR(m.radar->boresight_azimuth, M_PI / 4, 1e-15);
  EXPECT_EQ(m.latency->distribution, chaostrack::sim::LatencyModel::Jitter::exponential);
  const auto resolved = resolve_seeds(s);
  ASSERT_TRUE(resolved.sensor.radar->seed && resolved.sensor.radar->detection_seed &&
              resolved.sensor.latency->seed);
  EXPECT_NE(*resolved.sensor.radar->seed, *resolved.sensor.radar->detection_seed);
  const auto again = parse_scenario(save_scenario(resolved), "again.yaml");
  EXPECT_EQ(save_scenario(again), save_scenario(resolved));
  // Without either key a scenario saves as before: no radar or latency written.
  EXPECT_EQ(save_scenario(parse_scenario(kMinimal, "m.yaml")).find("radar"), std::string::npos);
}

TEST(ScenarioSensors, BadRadarAndLatencyValuesNameTheKey) {
  EXPECT_EQ(error_of(kMinimal + "sensor: {radar: {detection_probability: 2}}\n"),
            "s.yaml:6:41: detection_probability = 2 is out of range [0, 1]");
  EXPECT_EQ(error_of(kMinimal + "sensor: {radar: {azimuth_sigma: 2 m}}\n").substr(0, 42),
            "s.yaml:6:33: azimuth_sigma: '2 m' is a len");
  EXPECT_EQ(error_of(kMinimal + "sensor: {radar: {min_elevation: 10, max_elevation: 5}}\n"),
            "s.yaml:6:17: radar min_elevation 10 deg must be below max_elevation 5 deg");
  EXPECT_EQ(error_of(kMinimal + "sensor: {gaussian: {sigma: 1}, radar: {range_sigma: 5}}\n")
                .substr(0, 50),
            "s.yaml:6:39: a radar's noise is polar (range_sigma");
  EXPECT_EQ(error_of(kMinimal + "sensor: {radar: {rnage_sigma: 5}}\n").substr(0, 60),
            "s.yaml:6:18: unknown key 'rnage_sigma' in radar (did you mea");
  EXPECT_EQ(error_of(kMinimal + "sensor: {latency: {delay: -1}}\n"),
            "s.yaml:6:27: delay = -1 s is out of range [0, 86400]");
  EXPECT_EQ(error_of(kMinimal + "sensor: {latency: {distribution: gamma}}\n").substr(0, 60),
            "s.yaml:6:34: distribution 'gamma' is not one of exponential,");
}
